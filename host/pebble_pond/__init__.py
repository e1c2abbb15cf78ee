"""Pebble_Pond: wavefront messages from point sources, on the array and by brute force.

Circular (digital) waves spread from every source, one dilation per step, and pass through
each other; when the waves of two sources first meet, a :class:`Message` reports it.
Conventions: ``design/pebble_pond.md`` and ``docs/pebble_pond.md``.

- :func:`reference_messages` computes the messages straight from the definitions;
- :func:`encode` / :func:`decode` give the seed's 42-bit message strings;
- :func:`run` computes them on the emulated AIS-5000.
"""

from host.pebble_pond.array import PondResult, max_sources, memory_needed, program_for, run
from host.pebble_pond.encoding import FIELDS, MESSAGE_BITS, decode, encode, field_range
from host.pebble_pond.products import (
                        CocircularityEvent,
                        cocircularity_events,
                        compare_with_euclidean,
                        euclidean_gabriel_graph,
                        gabriel_graph,
                        graph_agreement,
                        meeting_histogram,
                        nearest_neighbours,
                        voronoi_labels,
)
from host.pebble_pond.reference import (
                        METRICS,
                        Message,
                        arrival_order,
                        as_points,
                        meeting_step,
                        reference_messages,
                        schedule,
                        tau,
                        theta_degrees,
)

__all__ = [
                        "FIELDS",
                        "MESSAGE_BITS",
                        "METRICS",
                        "CocircularityEvent",
                        "Message",
                        "PondResult",
                        "arrival_order",
                        "as_points",
                        "cocircularity_events",
                        "compare_with_euclidean",
                        "decode",
                        "encode",
                        "euclidean_gabriel_graph",
                        "field_range",
                        "gabriel_graph",
                        "graph_agreement",
                        "max_sources",
                        "meeting_histogram",
                        "meeting_step",
                        "memory_needed",
                        "nearest_neighbours",
                        "program_for",
                        "reference_messages",
                        "run",
                        "schedule",
                        "tau",
                        "theta_degrees",
                        "voronoi_labels",
]
