"""
Train and inspect a classifier
==============================

The 1989 report's triangle classes: three points, the apex above the right half of the
base (class 1) or the left half (class 0), translated and resized at random. Each image's
Pebble_Pond messages are encoded as 42-bit strings, and the genetic algorithm evolves
one population of classifiers per message order (one species per class). The picture
shows the best and mean fitness over generations; the title holds the accuracy on the
training images and on held-out images drawn with another seed.

Run: ``python docs/examples/plot_classifier.py OUTDIR``
"""

from __future__ import annotations

import sys
from pathlib import Path

from host.classifiers import ga
from host.classifiers import point_classes as pc
from host.plots import pyplot, save_figure

IMAGES_PER_CLASS = 50
GENERATIONS = 500
TRAIN_SEED, TEST_SEED = 0, 1


def train(images: pc.ImageClasses, messages: list[list[str]]) -> ga.OrderedEvolution:
    """One population per message order, each class's messages a species."""
    runs = []
    orders = range(1, max(len(m) for m in messages) + 1)
    for order in orders:
        msgs, index = pc.messages_of_order(messages, order)
        species: dict[str, list[int]] = {}
        for pos, k in enumerate(index):
            species.setdefault(images.criteria[k], []).append(pos)
        runs.append(ga.evolve(msgs, seed=order - 1, species=species, population=200,
                              generations=GENERATIONS))
    weights = [max(0.0, 2.0 * e.accuracy(pc.messages_of_order(messages, o)[0]) - 1.0)
               for o, e in zip(orders, runs)]
    return ga.OrderedEvolution(runs, 1, weights)


def main(out: Path) -> dict:
    """Train, test, draw, print and return the key numbers."""
    train_images = pc.triangles(IMAGES_PER_CLASS, seed=TRAIN_SEED)
    test_images = pc.triangles(IMAGES_PER_CLASS, seed=TEST_SEED)
    train_msgs = pc.messages_for_images(train_images, source="reference")
    test_msgs = pc.messages_for_images(test_images, source="reference")
    model = train(train_images, train_msgs)
    numbers = {"training_images": len(train_images), "test_images": len(test_images),
               "training_accuracy": model.accuracy(train_msgs, train_images.labels),
               "test_accuracy": model.accuracy(test_msgs, test_images.labels)}
    for k, evo in enumerate(model.orders, 1):
        numbers[f"order_{k}_best"] = evo.best
        numbers[f"order_{k}_fields"] = ",".join(
            ga.discriminating_fields(evo.best, pc.messages_of_order(train_msgs, k)[0])) or "-"
    plt = pyplot()
    fig, axes = plt.subplots(1, len(model.orders), figsize=(5 * len(model.orders), 4.2),
                             squeeze=False)
    for k, (ax, evo) in enumerate(zip(axes[0], model.orders), 1):
        h = evo.history
        ax.plot(h.generation, h.best, color="#0072b2", label="best")
        ax.plot(h.generation, h.mean, color="#e69f00", ls="--", label="mean")
        ax.set_title(f"order {k}: discriminates on {numbers[f'order_{k}_fields']}",
                     fontsize=10)
        ax.set_xlabel("generation")
        ax.set_ylabel("fitness")
        ax.legend(fontsize=8)
    fig.suptitle(f"GA classifier on the triangle classes: training accuracy "
                 f"{numbers['training_accuracy']:.2f}, held-out {numbers['test_accuracy']:.2f} "
                 f"({len(test_images)} images, seed {TEST_SEED})")
    fig.tight_layout()
    save_figure(fig, out / "classifier.png")
    for name, value in numbers.items():
        print(f"{name} = {value}")
    return numbers


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "."))
