"""Subcommand ``classify``: train and test the genetic-algorithm classifier system.

``ais5000 classify train`` evolves one population per message order (the seed's first
system) on training images, from a built-in image class or a messages file, and writes a
JSON record of the run (``--out``) and a PNG of fitness over generations per species
(``--plot``).  ``ais5000 classify test RUN.json`` classifies other images with it.

A messages file holds one 42-character message of ``0``/``1`` per line, the class bit
last, in arrival order; a blank line ends an image; ``#`` starts a comment line.  A file
without blank lines is one message per image.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from host import files as hio
from host.classifiers import ga as clf
from host.classifiers import point_classes as pc
from host.errors import UserError
from host.plots import fitness_picture

CLASSES = {
    "triangles": pc.triangles,
    "vertical-horizontal": pc.vertical_horizontal,
    "a-or-b": pc.a_or_b,
    "conjunction": pc.conjunction_of_orders,
}


class ProgressBar:
    """A one-line progress bar on stderr, redrawn every 1 % (every 10 % when not a terminal)."""

    def __init__(self, label: str, stream=None, enabled: bool = True):
        self.label = label
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.last = -1
        self.t0 = time.perf_counter()
        self.shown_at = 0.0

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled or total <= 0:
            return
        pct = int(100 * done / total)
        if not getattr(self.stream, "isatty", lambda: False)():
            pct -= pct % 10   # a log, not a terminal: every 10 %
        now = time.perf_counter()
        if pct == self.last and done != total:
            return
        self.last, self.shown_at = pct, now
        width = 30
        fill = int(width * done / total)
        bar = "#" * fill + "." * (width - fill)
        self.stream.write(f"\r{self.label} [{bar}] {done}/{total} {now - self.t0:5.1f} s")
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()


def read_messages_file(path: str) -> list[list[str]]:
    """Images of messages from a messages file (module docstring)."""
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
    if args.messages:
        images = read_messages_file(args.messages)
        labels = [int(img[0][-1]) for img in images]
        return images, labels, None, {"messages_file": args.messages}
    if args.classes == "seed":
        images = [[m] for m in clf.SEED_ORDER1_MESSAGES]
        return images, [int(m[-1]) for m in clf.SEED_ORDER1_MESSAGES], None, {
            "classes": "seed", "note": "the seed's six printed order-1 messages"}
    gen = CLASSES.get(args.classes)
    if gen is None:
        raise UserError(f"--classes {args.classes!r}: use one of seed, {', '.join(CLASSES)}")
    data = gen(args.images, seed=args.image_seed + seed_offset)
    source = pc.resolve_source(args.source)
    bar = ProgressBar("pebble_pond", enabled=not args.quiet)
    images = pc.messages_for_images(data, source=source, progress=bar)
    return images, data.labels.tolist(), data.criteria, {
        "classes": args.classes, "images_per_class": args.images,
        "image_seed": args.image_seed + seed_offset, "source": source, "shape": list(data.shape)}


def _species_for_order(images, criteria, order: int, target_class):
    """Species of one order: the messages of the images of each criterion (one class)."""
    if criteria is None:
        return None
    idx = [k for k, m in enumerate(images) if len(m) >= order]
    by = {}
    for pos, k in enumerate(idx):
        by.setdefault(criteria[k], []).append(pos)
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





def _train(args) -> int:
    images, labels, criteria, data = _images_from_args(args)
    n_orders = max(len(m) for m in images)
    orders = list(range(1, n_orders + 1)) if args.order == "all" else [int(args.order)]
    if max(orders) > n_orders:
        raise UserError(f"--order {args.order}: the images have at most {n_orders} messages")
    tc = None if args.target_class == "none" else int(args.target_class)
    if args.shift not in ("floor", "min", "none"):
        try:
            float(args.shift)
        except ValueError:
            raise UserError(f"--shift {args.shift!r}: use floor, min, none or a number") from None
    ga = dict(population=args.population, generations=args.generations,
              crowding=args.crowding, crowding_factor=args.crowding_factor,
              dont_care_rate=args.dont_care_rate, mutation_rate=args.mutation_rate,
              crossover_rate=args.crossover_rate, target_class=tc, covering=args.covering,
              shift=None if args.shift == "none" else
              (args.shift if args.shift in ("floor", "min") else float(args.shift)),
              record_every=args.record_every)
    bar = ProgressBar("classify train", enabled=not args.quiet)
    total = len(orders) * args.generations
    runs = []
    t0 = time.perf_counter()
    for n, order in enumerate(orders):
        msgs, _ = pc.messages_of_order(images, order)
        species = _species_for_order(images, criteria, order, tc)
        runs.append(clf.evolve(msgs, seed=args.seed * 1000 + order - 1, species=species,
                               progress=lambda g, G, n=n: bar(n * G + g, total), **ga))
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
    p = Path(args.run)
    if not p.exists():
        raise UserError(f"{args.run}: no such file")
    try:
        record = json.loads(p.read_text())
    except json.JSONDecodeError as exc:
        raise UserError(f"{args.run}: not JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(record, dict) or "model" not in record or "orders" not in record:
        raise UserError(f"{args.run}: not a record written by 'ais5000 classify train --out'")
    model = clf.OrderedEvolution.from_dict(record["model"])
    orders = [int(o) for o in record["orders"]]
    if not args.messages and not args.classes:
        data = record.get("data", {})
        if "classes" not in data:
            raise UserError("give --messages FILE or --classes NAME to test on")
        args.classes = data["classes"]
        args.images = args.images or data.get("images_per_class", 50)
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
    from host.classifiers.lcs import LCSConfig, train_with_restarts

    images, labels, _, data = _images_from_args(args)
    held_args = argparse.Namespace(**vars(args))
    held_args.image_seed = args.image_seed + 1
    if args.messages:
        held, held_labels = images, labels
        held_data = data
    else:
        held, held_labels, _, held_data = _images_from_args(held_args)
    cfg = LCSConfig(population=args.population)
    bar = ProgressBar("classify lcs", enabled=not args.quiet)
    t0 = time.perf_counter()
    res = train_with_restarts(images, episodes=args.episodes,
                              restart_every=args.restart_every, config=cfg, seed=args.seed,
                              progress=bar)
    wall = time.perf_counter() - t0
    cs = res.system
    out = {"command": "classify lcs", "data": data, "held_out": held_data,
           "config": cs.params(), "seed": args.seed, "wall_s": wall,
           "episodes": res.episodes, "systems_tried": res.seeds,
           "training_accuracy": cs.accuracy(images, labels),
           "held_out_accuracy": cs.accuracy(held, held_labels),
           "chains": cs.chains(held, top=5)}
    if args.out:
        hio.atomic_write_json(args.out, out)
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"training accuracy {out['training_accuracy']:.4f}, held-out "
              f"{out['held_out_accuracy']:.4f} ({len(res.seeds)} system(s), {wall:.1f} s)")
        for ch in out["chains"][:3]:
            print(f"  {ch['poster']}  =>  {ch['decider']}  ({ch['images']} images)")
    return 0


def _add_data_args(p, *, default_classes):
    g = p.add_argument_group("data")
    g.add_argument("--messages", metavar="FILE", help="a messages file (see 'classify --help')")
    g.add_argument("--classes", default=default_classes,
                   help="built-in images: seed, " + ", ".join(CLASSES) +
                        (f" (default {default_classes})" if default_classes else ""))
    g.add_argument("--images", type=int, default=None if default_classes is None else 50,
                   help="images per class (default 50)")
    g.add_argument("--image-seed", type=int, default=0, help="seed of the image generator")
    g.add_argument("--source", default="auto", choices=pc.SOURCES,
                   help="Pebble_Pond messages from the emulated array (array), the NumPy "
                        "reference (reference; the same messages, about 100 times faster) "
                        "or the array when available (auto, default)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")


def register(sub) -> None:
    p = sub.add_parser("classify", help="train and test the GA classifier system",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sp = p.add_subparsers(dest="classify_command", metavar="train|test|lcs")
    sp.required = True
    t = sp.add_parser("train", help="evolve classifiers on training images",
                      description="Evolve one population of classifiers per message order.")
    _add_data_args(t, default_classes="triangles")
    g = t.add_argument_group("genetic algorithm")
    g.add_argument("--order", default="all", help="message order to learn, or all (default)")
    g.add_argument("--population", type=int, default=200)
    g.add_argument("--generations", type=int, default=500)
    g.add_argument("--crowding", action="store_true", help="crowding replacement (speciation)")
    g.add_argument("--crowding-factor", type=int, default=4)
    g.add_argument("--dont-care-rate", type=float, default=0.6,
                   help="probability of # in the random initial population (default 0.6)")
    g.add_argument("--mutation-rate", type=float, default=0.01)
    g.add_argument("--crossover-rate", type=float, default=0.8)
    g.add_argument("--target-class", default="none", choices=("none", "0", "1"),
                   help="learn only this class's classifiers (default none)")
    g.add_argument("--covering", type=int, default=0,
                   help="offspring per generation made by covering (beyond the seed)")
    g.add_argument("--shift", default="floor",
                   help="fitness shift for roulette: floor (default), min, none or a number")
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--record-every", type=int, default=1)
    t.add_argument("--out", "-o", metavar="RUN.json", help="write the JSON record of the run")
    t.add_argument("--plot", metavar="PNG", help="write fitness over generations per species")
    t.set_defaults(func=_train)
    lc = sp.add_parser("lcs", help="the full classifier system (message list, bucket "
                       "brigade) on images of several messages",
                       description="Train host.lcs's classifier system (with restarts) and "
                                   "report held-out accuracy and the learned chains.")
    _add_data_args(lc, default_classes="conjunction")
    lc.add_argument("--episodes", type=int, default=40000)
    lc.add_argument("--restart-every", type=int, default=5000)
    lc.add_argument("--population", type=int, default=400)
    lc.add_argument("--seed", type=int, default=0)
    lc.add_argument("--out", "-o", metavar="RUN.json", help="write the JSON record")
    lc.set_defaults(func=_lcs, images=100)
    s = sp.add_parser("test", help="classify images with a trained run",
                      description="Classify images with the populations of a JSON run record.")
    s.add_argument("run", metavar="RUN.json")
    _add_data_args(s, default_classes=None)
    s.set_defaults(func=_test, image_seed=None)
