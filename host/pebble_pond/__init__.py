"""Pebble_Pond: wavefront messages from point sources, on the array and by brute force.

Circular (digital) waves spread from every source, one dilation per step, and pass through
each other; when the waves of two sources first meet, a :class:`Message` reports it.
Conventions: ``design/pebble_pond.md`` and ``docs/pebble_pond.md``.

- :func:`reference_messages` computes the messages straight from the definitions;
- :func:`encode` / :func:`decode` give the seed's 42-bit message strings;
- :func:`run` computes them on the emulated AIS-5000.
"""

from .encoding import FIELDS, MESSAGE_BITS, decode, encode, field_range
from .reference import (METRICS, Message, arrival_order, as_points, meeting_step,
                        reference_messages, schedule, tau, theta_degrees)
from .array import PondResult, max_sources, memory_needed, program_for, run
from .products import (CocircularityEvent, cocircularity_events, compare_with_euclidean,
                       euclidean_gabriel_graph, gabriel_graph, graph_agreement,
                       meeting_histogram, nearest_neighbours, voronoi_labels)

__all__ = [
    "CocircularityEvent", "PondResult", "cocircularity_events", "compare_with_euclidean",
    "euclidean_gabriel_graph", "gabriel_graph", "graph_agreement", "max_sources",
    "meeting_histogram", "memory_needed", "nearest_neighbours", "program_for", "run",
    "voronoi_labels",
    "FIELDS", "MESSAGE_BITS", "METRICS", "Message", "arrival_order", "as_points", "decode",
    "encode", "field_range", "meeting_step", "reference_messages", "schedule", "tau",
    "theta_degrees",
]
