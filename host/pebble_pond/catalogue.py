"""The products ``ais5000 pond --products`` computes: names, what each needs, its JSON form,
its text summary and its picture."""

from __future__ import annotations

import os
import re
from typing import Any

from host.errors import UserError

#: Product name -> one-line description (``vtK`` stands for vt1, vt2, ...).
PRODUCTS = {
    "gabriel": "GG(k): the edges whose midpoint at most k other waves covered (messages)",
    "vtK": "VT(K), the order-K Voronoi tessellation: the K first waves per pixel (wave planes)",
    "covariance": "co-variance histogram in (r = meeting step, theta) and in r (messages)",
    "collinear": "near collinear sets of sources (messages' t and theta)",
    "coconvex": "co-convex sets: rings of sources whose waves enclose an empty region "
                "(wave planes)",
    "crossings": "wave crossings clustered into near co-circular groups (wave planes)",
    "triggers": "meeting spikes and lattice regularity as trigger strings (messages)",
}
#: Products read off the wave planes (they need ``run(..., arrival=True)``).
WAVE_PRODUCTS = ("vt", "coconvex", "crossings")


def parse_products(text: str) -> list[str]:
    """``"gabriel,vt2,triggers"`` -> the list, checked.

    >>> parse_products("vt2, triggers")
    ['vt2', 'triggers']
    """
    out = []
    for name in (p.strip().lower() for p in text.split(",") if p.strip()):
        m = re.fullmatch(r"vt(\d+)", name)
        if m:
            if not 1 <= int(m.group(1)) <= 16:
                raise UserError(f"--products {name}: the order of VT(k) must be 1..16")
        elif name not in PRODUCTS:
            raise UserError(f"--products: unknown product {name!r}; choose from "
                            f"{', '.join(PRODUCTS)} (vtK as vt1, vt2, ...)")
        if name not in out:
            out.append(name)
    if not out:
        raise UserError("--products: name at least one product")
    return out


def needs_waves(names, *, labels: bool = False) -> bool:
    """True when a product of ``names`` is read off the wave planes (with ``labels``, a run
    of the label algorithm: VT(k) then comes from its lists).

    >>> needs_waves(["gabriel"]), needs_waves(["vt2"]), needs_waves(["vt2"], labels=True)
    (False, True, False)
    """
    waves = ("coconvex", "crossings") if labels else WAVE_PRODUCTS
    return any(n.startswith(waves) for n in names)


def voronoi_sets(result: Any, order: int):
    """VT(order) of a PondResult: from the label lists when it has them, else from its
    arrival array (:func:`host.pebble_pond.higher_order_voronoi`)."""
    from host.pebble_pond.structures import higher_order_voronoi

    if result.labels is not None:
        return result.labels.voronoi(order)
    return higher_order_voronoi(result.arrival, order, cut=result.stats.get("frames"))


def compute(name: str, result: Any, *, k: int = 0) -> tuple[Any, str]:
    """Compute product ``name`` of a PondResult: (JSON-able value, one text line).

    Parameters
    ----------
    name : str
        A name from :func:`parse_products`.
    result : PondResult
        With ``.arrival`` for the wave-plane products.
    k : int
        The order of GG(k) (and of the GG(k) edges the collinear sets follow).

    Returns
    -------
    (object, str)

    Examples
    --------
    >>> from host.pebble_pond import run
    >>> r = run([(0, 0), (4, 0), (8, 0)], (1, 9), pes=16)
    >>> compute("collinear", r)[1]
    '# collinear sets: 1: 0-1-2'
    """
    from host.pebble_pond.products import gabriel_graph
    from host.pebble_pond.statistics import collinear_sets, covariance_histogram, triggers
    from host.pebble_pond.structures import (
        coconvex_sets,
        crossing_clusters,
        voronoi_regions,
    )

    msgs = result.messages
    cut = result.stats.get("frames")
    if name == "gabriel":
        gg = sorted(gabriel_graph(msgs, k))
        return ({"k": k, "edges": [list(e) for e in gg]},
                f"# GG({k}): {len(gg)} edges: " + " ".join(f"{i}-{j}" for i, j in gg))
    if name.startswith("vt"):
        order = int(name[2:])
        sets = voronoi_sets(result, order)
        idx, names = voronoi_regions(sets)
        return ({"k": order, "regions": [list(s) for s in names], "labels": idx.tolist()},
                f"# VT({order}): {len(names)} regions")
    if name == "covariance":
        h2, h1 = covariance_histogram(msgs)
        return ({"theta_bins": h2.shape[1], "r_theta": h2.tolist(), "r": h1.tolist()},
                f"# co-variance: {int(h1.sum())} pairs over steps 1..{len(h1) - 1}, "
                f"{h2.shape[1]} theta bins")
    if name == "collinear":
        lines = collinear_sets(msgs, k=max(k, 1))
        return ([list(s) for s in lines], f"# collinear sets: {len(lines)}"
                + (": " + " ".join("-".join(map(str, s)) for s in lines) if lines else ""))
    if name == "coconvex":
        enc = coconvex_sets(result.arrival, cut=cut)
        return ([e.as_dict() for e in enc], f"# co-convex sets: {len(enc)}"
                + "".join(f"\n#   t={e.t} at ({e.x}, {e.y}): {'-'.join(map(str, e.sources))}"
                          for e in enc[:20]))
    if name == "crossings":
        cl = crossing_clusters(result.arrival, cut=cut)
        return ([c.as_dict() for c in cl], f"# crossing clusters (3+ sources): {len(cl)}"
                + "".join(f"\n#   t={c.t} at ({c.x}, {c.y}): {'-'.join(map(str, c.sources))}"
                          for c in cl[:20]))
    if name == "triggers":
        trig = triggers(msgs)
        return ([str(g) for g in trig], "\n".join(f"# {g}" for g in trig) or "# no triggers")
    raise UserError(f"unknown product {name!r}")


def picture(name: str, result: Any, value: Any, path: str | os.PathLike) -> None:
    """Draw product ``name`` (its value from :func:`compute`) to ``path``.

    Parameters
    ----------
    name : str
    result : PondResult
    value : the first item :func:`compute` returned
    path : str or os.PathLike

    Examples
    --------
    >>> import os, tempfile
    >>> from host.pebble_pond import run
    >>> r = run([(1, 1), (5, 2), (3, 6)], (8, 8), pes=8)
    >>> out = os.path.join(tempfile.mkdtemp(), "t.png")
    >>> picture("triggers", r, compute("triggers", r)[0], out); os.path.getsize(out) > 0
    True
    """
    import numpy as np

    from host.pebble_pond import plots
    from host.pebble_pond.statistics import triggers
    from host.pebble_pond.structures import CrossingCluster, Enclosure
    from host.plots import gabriel_picture

    if name == "gabriel":
        gabriel_picture(path, result, [tuple(e) for e in value["edges"]], value["k"])
    elif name.startswith("vt"):
        plots.voronoi_picture(path, result, voronoi_sets(result, value["k"]))
    elif name == "covariance":
        plots.covariance_picture(path, np.array(value["r_theta"]), np.array(value["r"]),
                                 result.metric)
    elif name == "collinear":
        plots.sets_picture(path, result, value, "collinear")
    elif name == "coconvex":
        plots.events_picture(path, result, [Enclosure(e["t"], e["x"], e["y"], e["pixels"],
                                                      tuple(e["sources"])) for e in value],
                             "co-convex sets (enclosures)")
    elif name == "crossings":
        plots.events_picture(path, result, [CrossingCluster(
            c["t"], c["x"], c["y"], c["pixels"], tuple(c["sources"])) for c in value],
            "wave crossing clusters")
    elif name == "triggers":
        from host.pebble_pond.products import meeting_histogram

        plots.triggers_picture(path, meeting_histogram(result.messages),
                               triggers(result.messages), result.metric)
