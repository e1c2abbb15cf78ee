"""Lower bounds for the exact search: candidate two-on-two transforms, the 1989 report's
lookup arrays (section 4.4, item 1) turned into lower bounds, and the numba kernel that
bounds the representation size of every candidate of one model pair.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from host.errors import UserError
from host.matching.cost import _Problem
from host.matching.kernels import (
    _attribute_bound,
    _bound_kernel,
    _candidate_bound,
    _heap_offer,
    _list_kernel,
    _nearest_kernel,
    _scan_kernel,
)

# the kernels' old home: tests and older code import them from here
_KERNELS = (_attribute_bound, _bound_kernel, _candidate_bound, _heap_offer, _list_kernel,
            _nearest_kernel, _scan_kernel)


class _Candidates:
    """The two-on-two transforms, by model pair: z = (x_j - x_i)/(u_b - u_a), t = x_i - z u_a.

    Model pairs are unordered (i < j), data pairs ordered (a != b), kinds must agree
    (kind(i) = kind(a), kind(j) = kind(b)); optional bounds on scale, rotation and
    translation restrict the set (the paper's section 4.4, item 2).
    """

    def __init__(self, p: _Problem, scale: Any = None, rotation: Any = None,
                 translation: Any = None) -> None:
        self.p = p
        M, N = p.M, p.N
        ii, jj = np.triu_indices(M, 1)
        aa, bb = np.nonzero(~np.eye(N, dtype=bool))
        self.ii, self.jj = ii, jj
        self.aa, self.bb = aa, bb
        self.du = p.dz[bb] - p.dz[aa]                     # data pair vectors (Q,)
        # model pairs longest first: their transforms are the least sensitive to noise
        dm = p.mz[jj] - p.mz[ii]
        self.pair_order = np.argsort(-np.abs(dm), kind="stable")
        self.dm = dm
        self.scale = _check_range(scale, "scale", positive=True)
        self.rotation = _check_range(rotation, "rotation")
        if translation is not None:
            try:
                (a, b), (c, d) = translation
            except (TypeError, ValueError):
                raise UserError("translation bounds must be ((tu_min, tu_max), "
                                "(tv_min, tv_max))") from None
            self.translation: tuple[Any, Any] | None = (
                _check_range((a, b), "translation tu"), _check_range((c, d), "translation tv"))
        else:
            self.translation = None
        # data pairs by kinds, also as one table sorted by kind pair (for the scan kernel)
        self.n_kinds = int(max(p.mkind.max(), p.dkind.max())) + 1
        key = p.dkind[aa] * self.n_kinds + p.dkind[bb]
        by_key = np.argsort(key, kind="stable")
        self.dp_ptr = np.searchsorted(key[by_key], np.arange(self.n_kinds ** 2 + 1))
        self.dp_a, self.dp_b = aa[by_key], bb[by_key]
        self.kind_pairs: dict[tuple[int, int], np.ndarray] = {}
        for q in range(self.n_kinds ** 2):
            if self.dp_ptr[q + 1] > self.dp_ptr[q]:
                self.kind_pairs[divmod(q, self.n_kinds)] = by_key[self.dp_ptr[q]:
                                                                  self.dp_ptr[q + 1]]

    def for_model_pair(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(data pair indices, z, t) of the candidates for model pair k (restricted)."""
        p = self.p
        i, j = self.ii[k], self.jj[k]
        sel = self.kind_pairs.get((int(p.mkind[i]), int(p.mkind[j])))
        if sel is None or len(sel) == 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0, complex), np.zeros(0, complex)
        z = self.dm[k] / self.du[sel]
        keep = np.ones(len(sel), dtype=bool)
        if self.scale is not None:
            s = np.abs(z)
            keep &= (s >= self.scale[0]) & (s <= self.scale[1])
        if self.rotation is not None:
            lo, hi = self.rotation
            th = np.angle(z)
            keep &= np.mod(th - lo, 2 * np.pi) <= (hi - lo) + 1e-12
        t = p.mz[i] - z * p.dz[self.aa[sel]]
        if self.translation is not None:
            (a, b), (c, d) = self.translation
            keep &= (t.real >= a) & (t.real <= b) & (t.imag >= c) & (t.imag <= d)
        return sel[keep], z[keep], t[keep]

    def every(self, block: int = 1 << 20) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                  np.ndarray]:
        """(model pairs, data pair indices, z, t) of every candidate, restrictions applied,
        in the order of :meth:`for_model_pair` over k = 0, 1, ... (vectorised over blocks
        of model pairs of the same kinds, with the same arithmetic)."""
        p, nk = self.p, self.n_kinds
        key_m = p.mkind[self.ii] * nk + p.mkind[self.jj]
        parts: list[tuple] = []
        for key in np.unique(key_m):
            sel = self.kind_pairs.get(divmod(int(key), nk))
            if sel is None or len(sel) == 0:
                continue
            ks_all = np.flatnonzero(key_m == key)
            if self.scale is not None:
                parts.extend(self._scale_window(ks_all, sel, block))
                continue
            step = max(1, block // len(sel))
            for c0 in range(0, len(ks_all), step):
                ks = ks_all[c0:c0 + step]
                z = self.dm[ks][:, None] / self.du[sel][None, :]
                t = p.mz[self.ii[ks]][:, None] - z * p.dz[self.aa[sel]][None, :]
                r, c = np.nonzero(self._keep(z, t))
                parts.append((ks[r], c, sel[c], z[r, c], t[r, c]))
        if not parts:
            return (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, complex),
                    np.zeros(0, complex))
        ks, pos, sel, z, t = (np.concatenate([q[w] for q in parts]) for w in range(5))
        order = np.lexsort((pos, ks))
        return ks[order], sel[order], z[order], t[order]

    def _scale_window(self, ks_all: np.ndarray, sel: np.ndarray, block: int) -> list[tuple]:
        """:meth:`every` for one kind pair under a scale bound: per model pair only the
        data pairs whose length puts the scale within the bound (found by binary search,
        with a margin), then the exact test of :meth:`_keep`."""
        assert self.scale is not None
        p = self.p
        lo, hi = self.scale
        by_len = np.argsort(np.abs(self.du[sel]), kind="stable")
        lengths = np.abs(self.du[sel])[by_len]
        dm = np.abs(self.dm[ks_all])
        first = np.searchsorted(lengths, dm / hi * (1 - 1e-9), side="left")
        last = np.searchsorted(lengths, dm / lo * (1 + 1e-9), side="right")
        counts = np.maximum(last - first, 0)
        parts = []
        ends = np.cumsum(counts)
        c0 = 0
        while c0 < len(ks_all):
            c1 = int(np.searchsorted(ends, (ends[c0 - 1] if c0 else 0) + block, "right"))
            c1 = max(c1, c0 + 1)
            cnt = counts[c0:c1]
            rows = np.repeat(ks_all[c0:c1], cnt)
            start = np.repeat(np.cumsum(cnt) - cnt, cnt)
            pos = by_len[np.repeat(first[c0:c1], cnt) + np.arange(int(cnt.sum())) - start]
            z = self.dm[rows] / self.du[sel[pos]]
            t = p.mz[self.ii[rows]] - z * p.dz[self.aa[sel[pos]]]
            keep = self._keep(z, t)
            parts.append((rows[keep], pos[keep], sel[pos[keep]], z[keep], t[keep]))
            c0 = c1
        return parts

    def _keep(self, z: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Which candidates (z, t) lie within the bounds on T (as :meth:`for_model_pair`)."""
        keep = np.ones(z.shape, dtype=bool)
        if self.scale is not None:
            s = np.abs(z)
            keep &= (s >= self.scale[0]) & (s <= self.scale[1])
        if self.rotation is not None:
            lo, hi = self.rotation
            keep &= np.mod(np.angle(z) - lo, 2 * np.pi) <= (hi - lo) + 1e-12
        if self.translation is not None:
            (a, b), (c, d) = self.translation
            keep &= (t.real >= a) & (t.real <= b) & (t.imag >= c) & (t.imag <= d)
        return keep

    @property
    def restricted(self) -> bool:
        """Whether bounds on scale, rotation or translation restrict the candidates."""
        return not (self.scale is None and self.rotation is None and self.translation is None)

    def count(self) -> int:
        """The number of candidates (restrictions applied)."""
        return int(sum(len(self.for_model_pair(k)[0]) for k in range(len(self.ii))))

    def count_hint(self) -> int:
        """The number of candidates before restrictions on T (kinds only)."""
        key = self.p.mkind[self.ii] * self.n_kinds + self.p.mkind[self.jj]
        return int((self.dp_ptr[key + 1] - self.dp_ptr[key]).sum())


def _check_range(r: Any, name: str, positive: bool = False) -> tuple[float, float] | None:
    if r is None:
        return None
    try:
        lo, hi = (float(r[0]), float(r[1]))
    except (TypeError, ValueError, IndexError):
        raise UserError(f"{name} bounds must be (low, high), got {r!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise UserError(f"{name} bounds must be finite with low <= high, got {r!r}")
    if positive and lo <= 0:
        raise UserError(f"{name} bounds must be > 0 (a zero scale maps everything to a "
                        f"point), got {r!r}")
    return (lo, hi)



# ----------------------------------------------------------------------------------------
# The lookup of lower bounds (the paper's precomputed arrays, section 4.4 item 1)
# ----------------------------------------------------------------------------------------
ATTRIBUTE_BINS = 8          # data features are split into classes by a key attribute
MAX_PLAIN_CLASSES = 8
#: Below this many model-data pairs the class split costs more lookups than it saves
#: (measured: polygons of bench/fig7.py, M = 20, N = 43, run 2.6 times slower with it; camera
#: edge features, M = 43, N = 49, over 30 times faster).
CLASS_SPLIT_MIN_PAIRS = 1500


def _class_key(p: _Problem, kind: int) -> tuple[list[int], str, float] | None:
    """The attribute that splits this kind's data features into classes for the bound:
    a turning attribute (slope, an angle, or a set of entering angles: the set's first
    angle) binned into ATTRIBUTE_BINS, else a plain attribute with few values, else none.
    Returns (column or group columns, role, weight) or None."""
    info, w = p.model.attribute_info, p.weights
    dsel = p.dkind == kind
    B = p.data.attributes[dsel]
    for c, a in enumerate(info):
        if a.group is None and a.role in ("slope", "angle") and w[c] > 0 \
                and not np.isnan(B[:, c]).all():
            return [c], a.role, float(w[c])
    for cols, wg in p.groups:
        if not np.isnan(B[:, cols[0]]).all():
            return list(cols), "group", float(wg)
    for c, a in enumerate(info):
        if a.group is None and a.role == "plain" and w[c] > 0:
            vals = np.unique(B[:, c][~np.isnan(B[:, c])])
            if 0 < len(vals) <= MAX_PLAIN_CLASSES:
                return [c], "plain", float(w[c])
    return None



def _lookup_classes(p: _Problem, split: bool) -> list[tuple]:
    """The data features' classes: (data indices, kind, key role, value or bin, key)."""
    classes: list[tuple] = []
    for kind in np.unique(p.dkind):
        idx = np.flatnonzero(p.dkind == kind)
        key = _class_key(p, int(kind)) if p.has_attributes and split else None
        if key is None:
            classes.append((idx, int(kind), None, None, None))
            continue
        cols, role, _ = key
        vals = p.data.attributes[idx, cols[0]]
        unknown = idx[np.isnan(vals)]
        if len(unknown):
            classes.append((unknown, int(kind), None, None, None))
        known, v = idx[~np.isnan(vals)], vals[~np.isnan(vals)]
        if role == "plain":
            for value in np.unique(v):
                classes.append((known[v == value], int(kind), "plain", float(value), key))
        else:
            period = np.pi if role == "slope" else 2 * np.pi
            width = period / ATTRIBUTE_BINS
            b = np.minimum((np.mod(v, period) / width).astype(int), ATTRIBUTE_BINS - 1)
            for k in np.unique(b):
                classes.append((known[b == k], int(kind), role,
                                (k * width, (k + 1) * width, period), key))
    return classes


def _entry(A: np.ndarray, m: int, role: Any, val: Any, key: Any) -> tuple:
    """(fixed cost, bin low, bin high, period, weight, model angles) of model feature m
    against one class."""
    fixed, lo_, hi_, per, wk = 0.0, 0.0, 0.0, 0.0, 0.0
    ang = [np.nan] * 4
    if role == "plain":
        a = A[m, key[0][0]]
        if not np.isnan(a):
            fixed = math.log2(key[2] * abs(a - val) + 1.0)
    elif role is not None:
        vals = A[m, key[0]]
        vals = vals[~np.isnan(vals)][:4]
        if len(vals):
            lo_, hi_, per = val
            # a set's error is half the sum both ways: at least half of the first data
            # angle's distance to the nearest model angle
            wk = key[2] * (0.5 if role == "group" else 1.0)
            ang[:len(vals)] = vals.tolist()
    return fixed, lo_, hi_, per, wk, ang


#: Classes of at most this many features get their distance grid by brute force (numba),
#: larger ones from a k-d tree.
BRUTE_FORCE_POINTS = 400


class _NearestLookup:
    """The paper's precomputed lookup arrays (section 4.4, item 1), as lower bounds.

    The data features are split into classes: by kind, and within a kind by a key
    attribute (:func:`_class_key`).  Per class, a grid over the data's bounding box holds a
    lower bound on the distance from any point of a cell to the class's nearest feature:
    max(0, d(centre) - h/sqrt(2)).  A point outside the box at distance e from it is at
    least max(e, g - e) from every feature, where g is the value of the cell its projection
    onto the box falls in (triangle inequality).

    For every model feature, ``entries`` lists the classes it may pair with, each with a
    lower bound on the attribute cost for any data feature of the class: exact for a plain
    key (one value per class), and for a turning key the distance from the model's turned
    attribute to the class's bin, computed per candidate in the kernel.
    """

    def __init__(self, p: _Problem, cells: int = 160, total_cells: int = 150_000,
                 split: bool = True) -> None:
        classes = _lookup_classes(p, split)
        self.n_classes = len(classes)
        # the kinds as classes of their own: the prefilter of a split lookup
        n_kinds = int(max(p.mkind.max(), p.dkind.max())) + 1
        kinds = [(np.flatnonzero(p.dkind == k),) for k in range(n_kinds)]
        self.prefilter = len(classes) > len(np.unique(p.dkind))
        grid = self._build_grid(p.data.xy, classes + kinds if self.prefilter else classes,
                                cells, total_cells)
        self.kgrid = grid[len(classes):] if self.prefilter else grid[:1]
        self.grid = grid[:len(classes)]
        self._build_entries(p, classes)

    def _build_grid(self, xy: np.ndarray, classes: list, cells: int,
                    total_cells: int) -> np.ndarray:
        """Per class, a lower bound on the distance from each cell to its nearest feature;
        sets the cell geometry."""
        from scipy.spatial import cKDTree

        # finer grids for few classes, coarser for many: the lookup stays cheap to build
        cells = int(max(48, min(cells, math.sqrt(total_cells / len(classes)))))
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        span = max(float((hi - lo).max()), 1e-9)
        h = span / cells
        nx = math.floor((hi[0] - lo[0]) / h) + 1
        ny = math.floor((hi[1] - lo[1]) / h) + 1
        self.x0, self.y0, self.x1, self.y1, self.h = lo[0], lo[1], hi[0], hi[1], h
        self.nx, self.ny = nx, ny
        gx = lo[0] + (np.arange(nx) + 0.5) * h
        gy = lo[1] + (np.arange(ny) + 0.5) * h
        centres = np.stack(np.meshgrid(gx, gy), axis=-1).reshape(-1, 2)
        grid = np.full((len(classes), ny, nx), np.inf)
        for c, (idx, *_rest) in enumerate(classes):
            if len(idx) == 0:
                continue            # a kind only the model has: infinitely far
            if len(idx) <= BRUTE_FORCE_POINTS:
                d = np.empty((ny, nx))
                _nearest_kernel(np.ascontiguousarray(xy[idx, 0]),
                                np.ascontiguousarray(xy[idx, 1]), gx, gy, d)
            else:
                d = cKDTree(xy[idx]).query(centres)[0].reshape(ny, nx)
            grid[c] = np.maximum(0.0, d - h * math.sqrt(0.5) * (1 + 1e-9) - 1e-12)
        return grid

    def _build_entries(self, p: _Problem, classes: list) -> None:
        """Per model feature, its entries: (class, fixed cost, turning bin, model angles)."""
        ptr, rows, e_class = [0], [], []
        for m in range(p.M):
            for c, (_, kind, role, val, key) in enumerate(classes):
                if kind == p.mkind[m]:
                    e_class.append(c)
                    rows.append(_entry(p.model.attributes, m, role, val, key))
            ptr.append(len(e_class))
        self.ptr = np.array(ptr, dtype=np.int64)
        self.e_class = np.array(e_class, dtype=np.int64)
        cols: list[Any] = list(zip(*rows)) if rows else [[]] * 6
        self.e_fixed, self.e_lo, self.e_hi, self.e_period, self.e_w = (
            np.array(cols[q], dtype=float) for q in range(5))
        self.e_ang = np.array(cols[5], dtype=float).reshape(-1, 4)


class _Bounder:
    """The lookup and the per-model-pair constants for :func:`_bound_kernel`."""

    TABLE_SIZE = 4096

    def __init__(self, p: _Problem, cands: _Candidates,
                 class_bound: bool | None = None) -> None:
        self.p, self.cands = p, cands
        if class_bound is None:
            class_bound = p.M * p.N >= CLASS_SPLIT_MIN_PAIRS
        self.lookup = _NearestLookup(p, split=bool(class_bound))
        present = np.isin(p.mkind, p.dkind)
        self.maxsav = np.where(present, max(0.0, p.s_a - p.pair_constant), 0.0)
        # model features far from the centroid first: they move most under a wrong T
        r = np.abs(p.mz - p.mz.mean())
        self.order = np.argsort(-r, kind="stable").astype(np.int64)
        self.dx = np.ascontiguousarray(p.data.xy[:, 0])
        self.dy = np.ascontiguousarray(p.data.xy[:, 1])
        step = p.d_cap / self.TABLE_SIZE
        self.inv_step = 1.0 / step
        self.table = p.position_cost(np.arange(self.TABLE_SIZE) * step) * (1 - 1e-12)
        self.mzx = np.ascontiguousarray(p.model.xy[:, 0])
        self.mzy = np.ascontiguousarray(p.model.xy[:, 1])
        self._pairs: tuple[np.ndarray, np.ndarray] | None = None
        #: Visit features far from each model pair first (else far from the centroid).
        self.pair_order = True

    def bounds(self, k: int, sel: np.ndarray, budget: float,
               order: np.ndarray | None = None) -> np.ndarray:
        """Bounds for the candidates ``sel`` (data pair indices) of model pair k."""
        p, L, c = self.p, self.lookup, self.cands
        out = np.empty(len(sel))
        if len(sel) == 0:
            return out
        i, j = c.ii[k], c.jj[k]
        base_vec = p.mz[j] - p.mz[i]
        r = (p.mz - p.mz[i]) / base_vec
        kernel: Any = _bound_kernel          # numba's Dispatcher stub takes no arguments
        kernel(c.aa[sel], c.bb[sel], self.dx, self.dy,
                      np.ascontiguousarray(r.real), np.ascontiguousarray(r.imag),
                      float(abs(base_vec)), float(np.angle(base_vec)),
                      self.order if order is None else order, self.maxsav, p.mkind,
                      L.prefilter, L.kgrid, *self._lookup_args(), float(budget), out)
        return out

    def bounds_list(self, ks: np.ndarray, sel: np.ndarray, budget: float,
                    order: np.ndarray | None = None, best_k: int = 0) -> np.ndarray:
        """Bounds for the candidates (model pair ks[q], data pair index sel[q]); with
        ``best_k`` only the ``best_k`` smallest are sure to be full (see
        :func:`_list_kernel`)."""
        c = self.cands
        return self.bounds_ab(ks, c.aa[sel], c.bb[sel], budget, order, best_k)

    def bounds_ab(self, ks: np.ndarray, a: np.ndarray, b: np.ndarray, budget: float,
                  order: np.ndarray | None = None, best_k: int = 0) -> np.ndarray:
        """Bounds for the candidates (model pair ks[q], data features a[q] -> i, b[q] -> j);
        each stops once it exceeds ``budget`` (still a valid bound)."""
        p, L, c = self.p, self.lookup, self.cands
        out = np.empty(len(ks))
        if len(ks) == 0:
            return out
        kernel: Any = _list_kernel
        kernel(np.ascontiguousarray(ks), np.ascontiguousarray(a), np.ascontiguousarray(b),
               c.ii, c.jj, self.mzx, self.mzy, self.dx, self.dy,
               self.order if order is None else order, self.maxsav, p.mkind, L.prefilter,
               L.kgrid, *self._lookup_args(), float(budget), out, int(best_k))
        return out

    def _lookup_args(self) -> tuple:
        p, L = self.p, self.lookup
        return (L.ptr, L.e_class, L.e_fixed, L.e_lo, L.e_hi, L.e_period, L.e_w, L.e_ang,
                L.grid, L.x0, L.y0, L.x1, L.y1, L.h, L.nx, L.ny, self.table, self.inv_step,
                p.s_a, p.pair_constant, p.no_match_bits)

    def scan(self, start: int, stop: int, budget: float, capacity: int = 1 << 16
             ) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
        """Bound every candidate of model pairs ``start:stop`` of the search order (no
        restrictions on T); returns (next pair, pair positions, data a, data b, bounds,
        candidates met) of those whose bound does not exceed ``budget``."""
        p, L, c = self.p, self.lookup, self.cands
        if self._pairs is None:
            self._pairs = (np.ascontiguousarray(c.ii[c.pair_order]),
                           np.ascontiguousarray(c.jj[c.pair_order]))
        out_k = np.empty(capacity, dtype=np.int64)
        out_a = np.empty(capacity, dtype=np.int64)
        out_b = np.empty(capacity, dtype=np.int64)
        out_lb = np.empty(capacity)
        kernel: Any = _scan_kernel
        nxt, kept, met = kernel(
            start, stop, self._pairs[0], self._pairs[1], self.mzx, self.mzy, p.mkind,
            c.n_kinds, c.dp_ptr, c.dp_a, c.dp_b, self.dx, self.dy, self.order,
            self.pair_order, self.maxsav,
            L.prefilter, L.kgrid, *self._lookup_args(), float(budget),
            out_k, out_a, out_b, out_lb)
        return (int(nxt), out_k[:kept], out_a[:kept], out_b[:kept], out_lb[:kept], int(met))
