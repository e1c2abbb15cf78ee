"""The classifier systems of the 1989 report and beyond.

:mod:`host.classifiers.ga` is the report's classifier fitness and genetic algorithm (built
from :mod:`~host.classifiers.messages`, :mod:`~host.classifiers.fitness`,
:mod:`~host.classifiers.evolution` and :mod:`~host.classifiers.ordered`, all re-exported
there); :mod:`host.classifiers.lcs` the full classifier system over message streams (the
default :class:`~host.classifiers.lcs.ClassifierSystem` from
:mod:`~host.classifiers.chains`, and Holland's bucket brigade); :mod:`host.classifiers.xcs`
Wilson's XCS for the field's benchmarks; :mod:`host.classifiers.point_classes` the image
classes whose Pebble_Pond messages they learn from; :mod:`host.classifiers.records` and
:mod:`host.classifiers.checks` the checking of run records and parameters.

The report's next steps: :mod:`~host.classifiers.temporal` (rules comparing message order
with the step of generation), :mod:`~host.classifiers.hierarchy` (a second-level population
over the per-order outputs), :mod:`~host.classifiers.triggering` (classifiers activated by
Pebble_Pond's triggers), :mod:`~host.classifiers.monitor` (derived, higher-level message
forms), with their image classes in :mod:`~host.classifiers.next_tasks`; the chain
system's joint poster screen is :mod:`~host.classifiers.poster_search`.
"""
