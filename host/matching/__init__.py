"""Minimum representation matching of attributed feature sets, and the features it matches.

:mod:`host.matching.mrm` is the public API (``match``, ``match_all``, ``recognize``,
``FeatureSet``, ``Transform``, ...), built on :mod:`~host.matching.featureset`,
:mod:`~host.matching.transform`, :mod:`~host.matching.cost`, :mod:`~host.matching.bounds`,
:mod:`~host.matching.search` and :mod:`~host.matching.results`;
:mod:`host.matching.features` turns grey-level images into feature sets (skeleton graphs
computed on the emulated array, edge features).
"""
