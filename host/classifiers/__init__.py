"""The classifier system of the 1989 report and its genetic algorithm.

:mod:`host.classifiers.ga` holds the report's classifier fitness and genetic algorithm,
:mod:`host.classifiers.lcs` the learning classifier system built on it (message list,
bids, the bucket brigade), :mod:`host.classifiers.point_classes` the image classes whose
Pebble_Pond messages they learn from.
"""
