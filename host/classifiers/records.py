"""Reading a run record of ``ais5000 classify train --out`` back, trusting nothing in it.

Every field that :func:`load_record` uses is checked, and a bad one is one
:class:`~host.errors.UserError` naming the file and the field: a binary or non-JSON file,
a record without a model, orders that are not positive integers, an empty population, a
class that is not 0 or 1, counts given as strings or fractions, negative seeds, sizes
beyond :data:`host.classifiers.checks.MAX_IMAGES_PER_CLASS`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from host.classifiers import checks
from host.classifiers.evolution import Evolution
from host.classifiers.ordered import OrderedEvolution
from host.errors import UserError

#: Most message orders a record may hold.
MAX_ORDERS = 64


def _field(d: Any, key: str, where: str) -> Any:
    if not isinstance(d, dict) or key not in d:
        raise UserError(f"{where}: no field {key!r}")
    return d[key]


def _evolution(d: Any, where: str) -> Evolution:
    if not isinstance(d, dict):
        raise UserError(f"{where}: is a {type(d).__name__}, not an object")
    pop = _field(d, "population", where)
    if not isinstance(pop, list) or not pop:
        raise UserError(f"{where}.population: empty or not a list: a run has classifiers")
    for k, member in enumerate(pop):
        if (not isinstance(member, list) or len(member) != 2
                or not isinstance(member[0], str)):
            raise UserError(f"{where}.population[{k}]: not a [classifier, fitness] pair")
        checks.real(f"population[{k}] fitness", member[1], where=where)
    checks.class_bit("default_class", d.get("default_class", 0), where=where)
    inc = d.get("incorrect", [])
    if not isinstance(inc, list) or (inc and len(inc) != len(pop)):
        raise UserError(f"{where}.incorrect: not a list of one count per classifier")
    for k, v in enumerate(inc):
        checks.integer(f"incorrect[{k}]", v, 0, where=where)
    checks.real("best_fitness", _field(d, "best_fitness", where), where=where)
    if not isinstance(_field(d, "best", where), str):
        raise UserError(f"{where}.best: not a classifier string")
    if not isinstance(_field(d, "history", where), dict):
        raise UserError(f"{where}.history: not an object")
    try:
        return Evolution.from_dict(d)
    except UserError as exc:
        raise UserError(f"{where}: {exc}") from None


def _data(data: Any, path: str) -> dict:
    where = f"{path}: data"
    if not isinstance(data, dict):
        raise UserError(f"{where}: not an object")
    if "images_per_class" in data:
        checks.integer("images_per_class", data["images_per_class"], 1,
                       checks.MAX_IMAGES_PER_CLASS, where=where)
    if "image_seed" in data:
        checks.integer("image_seed", data["image_seed"], 0, where=where)
    if "classes" in data and not isinstance(data["classes"], str):
        raise UserError(f"{where}: classes {data['classes']!r} is not a name")
    return data


def load_record(path: str) -> tuple[OrderedEvolution, list[int], dict]:
    """The model, its orders and its data description from a run record.

    Parameters
    ----------
    path : str

    Returns
    -------
    (OrderedEvolution, list of int, dict)

    Raises
    ------
    UserError
        A missing, binary or malformed file, or any bad field (named, with the file).

    Examples
    --------
    >>> load_record("no-such-record.json")
    Traceback (most recent call last):
    host.errors.UserError: no-such-record.json: no such file
    """
    p = Path(path)
    if not p.is_file():
        raise UserError(f"{path}: no such file")
    raw = p.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise UserError(f"{path}: not a text file (binary?): not a run record") from None
    try:
        record = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserError(f"{path}: not JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(record, dict) or "model" not in record or "orders" not in record:
        raise UserError(f"{path}: not a record written by 'ais5000 classify train --out'")
    orders = record["orders"]
    if not isinstance(orders, list) or not orders or len(orders) > MAX_ORDERS:
        raise UserError(f"{path}: orders {orders!r} is not a list of 1..{MAX_ORDERS} orders")
    orders = [checks.integer(f"orders[{k}]", o, 1, MAX_ORDERS, where=path)
              for k, o in enumerate(orders)]
    model = record["model"]
    runs = _field(model, "orders", f"{path}: model")
    if not isinstance(runs, list) or len(runs) != len(orders):
        held = len(runs) if isinstance(runs, list) else "no"
        raise UserError(f"{path}: model.orders holds {held} populations for "
                        f"{len(orders)} orders")
    evos = [_evolution(e, f"{path}: model.orders[{k}]") for k, e in enumerate(runs)]
    default = checks.class_bit("default_class", _field(model, "default_class", f"{path}: model"),
                               where=f"{path}: model")
    weights = model.get("weights", [])
    if not isinstance(weights, list) or (weights and len(weights) != len(orders)):
        raise UserError(f"{path}: model.weights is not one number per order")
    w = [checks.real(f"weights[{k}]", v, 0.0, 1.0, where=f"{path}: model")
         for k, v in enumerate(weights)]
    data = _data(record.get("data", {}), path)
    return OrderedEvolution(evos, int(default or 0), w), orders, data
