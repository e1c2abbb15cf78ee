"""Subcommand ``classify``: train and test the genetic-algorithm classifier system.

``train`` evolves one population per message order (the 1989 report's first system),
``test`` classifies other images with a run record, ``lcs`` trains the full classifier
system; :data:`DESCRIPTION` is the help text.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from host.classifiers import checks
from host.cli._help import CLASSIFY_CLASSES, CLASSIFY_CROWDING_POOLS, CLASSIFY_SOURCES
from host.errors import UserError


def _classes() -> dict[str, Callable[..., Any]]:
    """The built-in image classes (``CLASSES``), imported on first use."""
    from host.classifiers import point_classes as pc

    return {
        "triangles": pc.triangles,
        "vertical-horizontal": pc.vertical_horizontal,
        "a-or-b": pc.a_or_b,
        "conjunction": pc.conjunction_of_orders,
    }


def __getattr__(name: str) -> Any:
    """``CLASSES``: name -> image generator of :mod:`host.classifiers.point_classes`."""
    if name == "CLASSES":
        return _classes()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def progress_bar(label: str, enabled: bool = True) -> Callable[[int, int], None]:
    """A tqdm progress bar on stderr as a ``progress(done, total)`` callback.

    Examples
    --------
    >>> bar = progress_bar("demo", enabled=False)
    >>> bar(1, 2) is None
    True
    """
    state: dict[str, Any] = {}

    def update(done: int, total: int) -> None:
        if not enabled or total <= 0:
            return
        bar = state.get("bar")
        if bar is None or bar.total != total:
            if bar is not None:
                bar.close()
            from tqdm import tqdm

            bar = state["bar"] = tqdm(total=total, desc=label, file=sys.stderr,
                                      mininterval=0.5, leave=True)
        bar.update(done - bar.n)
        if done >= total:
            bar.close()
            state.pop("bar")

    return update


def read_messages_file(path: str) -> list[list[str]]:
    """Images of messages from a messages file (module docstring).

    Examples
    --------
    >>> read_messages_file("no-such-file.txt")
    Traceback (most recent call last):
    host.errors.UserError: no-such-file.txt: no such file
    """
    from host.classifiers import ga as clf

    p = Path(path)
    if not p.exists():
        raise UserError(f"{path}: no such file")
    images: list[list[str]] = []
    current: list[str] = []
    blank_seen = False
    lines = p.read_text().splitlines()
    for n, raw in enumerate(lines, start=1):
        line = raw.strip()
        if line.startswith("#"):
            continue
        if not line:
            blank_seen = True
            if current:
                images.append(current)
                current = []
            continue
        try:
            clf.message_matrix([line])
        except UserError as exc:
            raise UserError(f"{path}:{n}: {exc}") from None
        current.append(line)
    if current:
        images.append(current)
    if not images:
        raise UserError(f"{path}: holds no message")
    if not blank_seen:
        images = [[m] for img in images for m in img]
    return images


def _images_from_args(args, *, seed_offset: int = 0):
    """(image messages, labels, criteria or None, description)."""
    from host.classifiers import ga as clf
    from host.classifiers import point_classes as pc

    if args.messages:
        images = read_messages_file(args.messages)
        labels = [int(img[0][-1]) for img in images]
        return images, labels, None, {"messages_file": args.messages}
    if args.classes == "seed":
        images = [[m] for m in clf.SEED_ORDER1_MESSAGES]
        return images, [int(m[-1]) for m in clf.SEED_ORDER1_MESSAGES], None, {
            "classes": "seed", "note": "the 1989 report's six printed order-1 messages"}
    classes = _classes()
    gen = classes.get(args.classes)
    if gen is None:
        raise UserError(f"--classes {args.classes!r}: use one of seed, {', '.join(classes)}")
    images_per_class = checks.integer("--images", args.images, 1, checks.MAX_IMAGES_PER_CLASS)
    image_seed = checks.integer("--image-seed", args.image_seed + seed_offset, 0)
    data = gen(images_per_class, seed=image_seed)
    source = pc.resolve_source(args.source)
    bar = progress_bar("pebble_pond", enabled=not args.quiet)
    images = pc.messages_for_images(data, source=source, progress=bar)
    return images, data.labels.tolist(), data.criteria, {
        "classes": args.classes, "images_per_class": args.images,
        "image_seed": args.image_seed + seed_offset, "source": source, "shape": list(data.shape)}


def _species_for_order(images, criteria, order: int, target_class):
    """Species of one order: the messages of the images of each criterion (one class)."""
    if criteria is None:
        return None
    idx = [k for k, m in enumerate(images) if len(m) >= order]
    by: dict[str, list[int]] = {}
    for place, k in enumerate(idx):
        by.setdefault(criteria[k], []).append(place)
    out = {}
    for name, pos in by.items():
        classes = {int(images[idx[p]][order - 1][-1]) for p in pos}
        if len(classes) != 1:
            continue
        if target_class is not None and classes != {target_class}:
            continue
        if name == "none":
            continue
        out[name] = pos
    return out or None





def _ga_options(args, tc) -> dict[str, Any]:
    """The genetic algorithm's keyword arguments from the command line."""
    return dict(population=args.population, generations=args.generations,
                crowding=args.crowding, crowding_factor=args.crowding_factor,
                dont_care_rate=args.dont_care_rate, mutation_rate=args.mutation_rate,
                crossover_rate=args.crossover_rate, target_class=tc, covering=args.covering,
                crowding_pool=args.crowding_pool,
                shift=None if args.shift == "none" else
                (args.shift if args.shift in ("floor", "min") else float(args.shift)),
                record_every=args.record_every)


def _train(args) -> int:
    import numpy as np

    from host import files as hio
    from host.classifiers import ga as clf
    from host.classifiers import point_classes as pc
    from host.plots import fitness_picture

    checks.integer("--seed", args.seed, 0)
    images, labels, criteria, data = _images_from_args(args)
    n_orders = max(len(m) for m in images)
    if args.order == "all":
        orders = list(range(1, n_orders + 1))
    else:
        try:
            orders = [int(args.order)]
        except ValueError:
            raise UserError(f"--order {args.order!r}: use a message order (1, 2, ...) or "
                            "all") from None
        if orders[0] < 1:
            raise UserError(f"--order {args.order}: message orders start at 1")
    if max(orders) > n_orders:
        raise UserError(f"--order {args.order}: the images have at most {n_orders} messages")
    tc = None if args.target_class == "none" else int(args.target_class)
    if args.shift not in ("floor", "min", "none"):
        try:
            shift = float(args.shift)
        except ValueError:
            raise UserError(f"--shift {args.shift!r}: use floor, min, none or a number") from None
        checks.real("--shift", shift)
    ga = _ga_options(args, tc)
    bar = progress_bar("classify train", enabled=not args.quiet)
    total = len(orders) * args.generations
    runs = []
    t0 = time.perf_counter()
    for n, order in enumerate(orders):
        msgs, _ = pc.messages_of_order(images, order)
        species = _species_for_order(images, criteria, order, tc)
        def step(g: int, gens: int, n: int = n) -> None:
            bar(n * gens + g, total)

        runs.append(clf.evolve(msgs, seed=args.seed * 1000 + order - 1, species=species,
                               progress=step, **ga))
    wall = time.perf_counter() - t0
    weights = []
    for order, evo in zip(orders, runs):
        msgs, _ = pc.messages_of_order(images, order)
        weights.append(max(0.0, 2.0 * evo.accuracy(msgs) - 1.0))
    default = 1 if np.mean(labels) > 0.5 else 0
    # orders not trained get an empty place so that order k stays at index k - 1
    model = clf.OrderedEvolution(runs, default, weights)
    image_for_model = [[m[o - 1] for o in orders if len(m) >= o] for m in images]
    train_acc = model.accuracy(image_for_model, labels)
    summary = {
        "command": "classify train", "data": data, "orders": orders, "ga": ga,
        "seed": args.seed, "wall_s": wall, "training_accuracy": train_acc,
        "best": [{"order": o, "classifier": e.best, "fields": clf.describe(e.best),
                  "fitness": e.best_fitness,
                  "discriminating_fields": clf.discriminating_fields(
                      e.best, pc.messages_of_order(images, o)[0]),
                  "weight": w,
                  "species_at_end": {k: int(v[-1]) for k, v in e.history.species.items()}}
                 for o, e, w in zip(orders, runs, weights)],
    }
    if args.out:
        hio.atomic_write_json(args.out, {**summary, "model": model.to_dict()})
    if args.plot:
        fitness_picture(model, args.plot)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        for b in summary["best"]:
            print(f"order {b['order']}: best {b['fields']}  fitness {b['fitness']:.2f}  "
                  f"discriminates on {','.join(b['discriminating_fields']) or '-'}")
        print(f"training accuracy {train_acc:.4f} ({len(images)} images, {wall:.1f} s)")
    return 0


def _test(args) -> int:
    import numpy as np

    from host.classifiers.records import load_record

    model, orders, record_data = load_record(args.run)
    record = {"data": record_data}
    if not args.messages and not args.classes:
        data = record.get("data", {})
        if "classes" not in data:
            raise UserError("give --messages FILE or --classes NAME to test on")
        args.classes = data["classes"]
        args.images = args.images or data.get("images_per_class", 50)
    if args.images is not None:
        checks.integer("--images", args.images, 1, checks.MAX_IMAGES_PER_CLASS)
    args.images = args.images or 50
    if args.image_seed is None:
        # held-out images: the next seed after the training images'
        args.image_seed = int(record.get("data", {}).get("image_seed", 0)) + 1
    images, labels, _, data = _images_from_args(args, seed_offset=0)
    image_for_model = [[m[o - 1] for o in orders if len(m) >= o] for m in images]
    pred = model.classify_images(image_for_model)
    acc = float((pred == np.asarray(labels)).mean())
    out = {"command": "classify test", "run": args.run, "data": data, "images": len(images),
           "accuracy": acc, "correct": int((pred == np.asarray(labels)).sum())}
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"accuracy {acc:.4f} ({out['correct']} of {len(images)} images)")
    return 0


def _lcs(args) -> int:
    from host import files as hio
    from host.classifiers.lcs import (
        BucketBrigadeConfig,
        ClassifierSystem,
        LCSConfig,
        train_with_restarts,
    )

    checks.integer("--episodes", args.episodes, 1, checks.MAX_GENERATIONS)
    checks.integer("--restart-every", args.restart_every, 1, args.episodes)
    checks.integer("--seed", args.seed, 0)
    checks.integer("--population", args.population, 4, checks.MAX_POPULATION)
    images, labels, _, data = _images_from_args(args)
    held_args = argparse.Namespace(**vars(args))
    held_args.image_seed = args.image_seed + 1
    if args.messages:
        held, held_labels = images, labels
        held_data = data
    else:
        held, held_labels, _, held_data = _images_from_args(held_args)
    bar = progress_bar("classify lcs", enabled=not args.quiet)
    t0 = time.perf_counter()
    extra: dict[str, Any] = {}
    if args.system == "bucket-brigade":
        res = train_with_restarts(images, episodes=args.episodes,
                                  restart_every=args.restart_every,
                                  config=BucketBrigadeConfig(population=args.population),
                                  seed=args.seed, progress=bar)
        cs: Any = res.system
        extra = {"systems_tried": res.seeds, "chains": cs.chains(held, top=5)}
    else:
        cs = ClassifierSystem(LCSConfig(population=args.population), seed=args.seed)
        cs.train(images, episodes=args.episodes, progress=bar)
        extra = {"chain": cs.chain()}
    wall = time.perf_counter() - t0
    out = {"command": "classify lcs", "system": args.system, "data": data,
           "held_out": held_data, "config": cs.params(), "seed": args.seed, "wall_s": wall,
           "episodes": args.episodes, "training_accuracy": cs.accuracy(images, labels),
           "held_out_accuracy": cs.accuracy(held, held_labels), **extra}
    if args.out:
        hio.atomic_write_json(args.out, out)
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"training accuracy {out['training_accuracy']:.4f}, held-out "
              f"{out['held_out_accuracy']:.4f} ({wall:.1f} s)")
        for line in out.get("chain", []):
            print(f"  {line}")
        for ch in out.get("chains", [])[:3]:
            print(f"  {ch['poster']}  =>  {ch['decider']}  ({ch['images']} images)")
    return 0


DESCRIPTION = """\
Train and test the 1989 report's genetic-algorithm classifier system.

'ais5000 classify train' evolves one population of classifiers per message order on
training images (a built-in image class or a messages file) and writes a JSON record of
the run (--out) and a PNG of fitness over generations per species (--plot).
'ais5000 classify test RUN.json' classifies other images with a record.
'ais5000 classify lcs' trains the full classifier system (chains across message order).

A messages file holds one 42-character message of 0 and 1 per line, the class bit last,
in arrival order; a blank line ends an image; '#' starts a comment line.  A file without
blank lines is one message per image.
"""


def _add_data_args(p, *, default_classes):
    g = p.add_argument_group("data")
    g.add_argument("--messages", metavar="FILE",
                   help="a messages file (see 'ais5000 classify --help'; default: "
                        "the --classes images)")
    g.add_argument("--classes", default=default_classes,
                   help="built-in images: seed, " + ", ".join(CLASSIFY_CLASSES) +
                        (f" (default {default_classes})" if default_classes
                         else " (default: the record's)"))
    g.add_argument("--images", type=int, default=None if default_classes is None else 50,
                   help="images per class, 1.." + str(checks.MAX_IMAGES_PER_CLASS) +
                        (" (default %(default)s)" if default_classes else
                         " (default: the record's, else 50)"))
    g.add_argument("--image-seed", type=int, default=0,
                   help="seed of the image generator " +
                        ("(default %(default)s)" if default_classes else
                         "(default: the record's plus 1, held-out images)"))
    g.add_argument("--source", default="auto", choices=CLASSIFY_SOURCES,
                   help="Pebble_Pond messages from the emulated array (array), the NumPy "
                        "reference (reference; the same messages, about 100 times faster) "
                        "or the array when available (auto, default)")
    p.add_argument("--json", action="store_true", help="print the result as JSON "
                   "(default: text)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar "
                   "(default: a progress bar on stderr)")


def _add_ga_args(t) -> None:
    g = t.add_argument_group("genetic algorithm")
    g.add_argument("--order", default="all",
                   help="message order to learn (1, 2, ...) or all (default %(default)s)")
    g.add_argument("--population", type=int, default=200,
                   help="classifiers per order (default %(default)s)")
    g.add_argument("--generations", type=int, default=500,
                   help="steady-state generations (default %(default)s)")
    g.add_argument("--crowding", action="store_true",
                   help="crowding replacement (keeps species; hurts a single species: see "
                        "docs/classifier.md; default off)")
    g.add_argument("--crowding-factor", type=int, default=4,
                   help="crowding pool size (default %(default)s)")
    g.add_argument("--crowding-pool", default="all", choices=CLASSIFY_CROWDING_POOLS,
                   help="crowd among all members (the 1989 report's) or, for an accurate "
                        "offspring, among accurate members only (default %(default)s)")
    g.add_argument("--dont-care-rate", type=float, default=0.6,
                   help="probability of # in the random initial population "
                        "(default %(default)s)")
    g.add_argument("--mutation-rate", type=float, default=0.01,
                   help="per-position mutation probability (default %(default)s)")
    g.add_argument("--crossover-rate", type=float, default=0.8,
                   help="probability that a pair of parents is crossed (default %(default)s)")
    g.add_argument("--target-class", default="none", choices=("none", "0", "1"),
                   help="learn only this class's classifiers (default %(default)s)")
    g.add_argument("--covering", type=int, default=0,
                   help="offspring per generation made by covering (beyond the 1989 "
                        "report; default %(default)s)")
    g.add_argument("--shift", default="floor",
                   help="fitness shift for roulette: floor, min, none or a number "
                        "(default %(default)s)")
    g.add_argument("--seed", type=int, default=0, help="GA seed (default %(default)s)")
    g.add_argument("--record-every", type=int, default=1,
                   help="record the history every this many generations (default "
                        "%(default)s)")


def register(sub) -> None:
    """Add the ``classify`` subcommand and its ``train``, ``test`` and ``lcs`` forms."""
    p = sub.add_parser("classify", help="train and test the GA classifier system",
                       description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    sp = p.add_subparsers(dest="classify_command", metavar="train|test|lcs")
    sp.required = True
    t = sp.add_parser("train", help="evolve classifiers on training images",
                      description="Evolve one population of classifiers per message order.")
    _add_data_args(t, default_classes="triangles")
    _add_ga_args(t)
    t.add_argument("--out", "-o", metavar="RUN.json", help="write the JSON record of the run "
                   "(default: not written)")
    t.add_argument("--plot", metavar="PNG", help="write fitness over generations per "
                   "species (default: no picture)")
    t.set_defaults(func=_train)
    lc = sp.add_parser("lcs", help="the full classifier system (message list, chains "
                       "across message order) on images of several messages",
                       description="Train the full classifier system and report held-out "
                                   "accuracy and the learned chain.")
    _add_data_args(lc, default_classes="conjunction")
    lc.add_argument("--system", default="chain", choices=("chain", "bucket-brigade"),
                    help="the default classifier system (chain: posters tried with "
                         "patience, XCS deciders) or Holland's bucket brigade with restarts "
                         "(default %(default)s)")
    lc.add_argument("--episodes", type=int, default=10000,
                    help="training episodes in all (default %(default)s)")
    lc.add_argument("--restart-every", type=int, default=5000,
                    help="bucket-brigade: check the training accuracy (and restart an "
                         "unpromising system) every this many episodes (default %(default)s)")
    lc.add_argument("--population", type=int, default=800,
                    help="classifiers (default %(default)s)")
    lc.add_argument("--seed", type=int, default=0, help="seed (default %(default)s)")
    lc.add_argument("--out", "-o", metavar="RUN.json", help="write the JSON record "
                    "(default: not written)")
    lc.set_defaults(func=_lcs, images=100)
    s = sp.add_parser("test", help="classify images with a trained run",
                      description="Classify images with the populations of a JSON run record.")
    s.add_argument("run", metavar="RUN.json", help="a run record from 'classify train -o'")
    _add_data_args(s, default_classes=None)
    s.set_defaults(func=_test, image_seed=None)
