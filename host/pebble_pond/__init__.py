"""Pebble_Pond: wavefront messages from point sources, on the array and by brute force.

Circular (digital) waves spread from every source, one dilation per step, and pass through
each other; when the waves of two sources first meet, a :class:`Message` reports it.
Conventions: ``docs/pebble_pond.md``.

- :func:`reference_messages` computes the messages straight from the definitions;
- :func:`encode` / :func:`decode` give the 1989 report's 42-bit message strings, or any
  :class:`MessageFormat`;
- :func:`run` computes them on the emulated AIS-5000; :func:`run_many` many images of one
  shape at once, packed side by side across the PEs (:mod:`host.pebble_pond.packing`);
- the products: :func:`gabriel_graph`, :func:`higher_order_voronoi` (VT(k)),
  :func:`covariance_histogram`, :func:`collinear_sets`, :func:`coconvex_sets`,
  :func:`crossing_clusters`, :func:`triggers`.
"""

from host.pebble_pond.array import PondResult, max_sources, memory_needed, program_for, run
from host.pebble_pond.encoding import FIELDS, MESSAGE_BITS, decode, encode, field_range
from host.pebble_pond.formats import REPORT_FORMAT, MessageFormat
from host.pebble_pond.packing import run_many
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
                        cover_step,
                        last_meeting_step,
                        meeting_step,
                        reference_messages,
                        schedule,
                        tau,
                        theta_degrees,
)
from host.pebble_pond.statistics import Trigger, collinear_sets, covariance_histogram, triggers
from host.pebble_pond.structures import (
                        CrossingCluster,
                        Enclosure,
                        arrival_closed_form,
                        arrival_from_frames,
                        coconvex_sets,
                        crossing_clusters,
                        higher_order_voronoi,
)

__all__ = [
                        "FIELDS",
                        "MESSAGE_BITS",
                        "METRICS",
                        "REPORT_FORMAT",
                        "CocircularityEvent",
                        "CrossingCluster",
                        "Enclosure",
                        "Message",
                        "MessageFormat",
                        "PondResult",
                        "Trigger",
                        "arrival_closed_form",
                        "arrival_from_frames",
                        "arrival_order",
                        "as_points",
                        "cocircularity_events",
                        "coconvex_sets",
                        "collinear_sets",
                        "compare_with_euclidean",
                        "covariance_histogram",
                        "cover_step",
                        "crossing_clusters",
                        "decode",
                        "encode",
                        "euclidean_gabriel_graph",
                        "field_range",
                        "gabriel_graph",
                        "graph_agreement",
                        "higher_order_voronoi",
                        "last_meeting_step",
                        "max_sources",
                        "meeting_histogram",
                        "meeting_step",
                        "memory_needed",
                        "nearest_neighbours",
                        "program_for",
                        "reference_messages",
                        "run",
                        "run_many",
                        "schedule",
                        "tau",
                        "theta_degrees",
                        "triggers",
                        "voronoi_labels",
]
