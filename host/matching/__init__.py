"""Minimum representation matching of attributed feature sets, and the features it matches.

:mod:`host.matching.mrm` holds the feature sets, the representation size and the searches;
:mod:`host.matching.features` turns grey-level images into feature sets (skeleton graphs
computed on the emulated array, edge features).
"""
