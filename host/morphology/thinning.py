"""Thinning and skeletonisation programs: 3x3 neighbourhood functions as BDDs of luts."""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

from host.morphology.source import TT_MUX, Source, at, copy_pass

_NEIGHBOUR = {0: "a", -1: "left", 1: "right"}

# --- 3x3 neighbourhood functions: thinning ---------------------------------------------
#: bit b of scikit-image's neighbour code (mask [[8, 4, 2], [16, 0, 1], [32, 64, 128]])
#: -> (dy, dx) of that neighbour
THIN_BITS = {0: (0, 1), 1: (-1, 1), 2: (-1, 0), 3: (-1, -1), 4: (0, -1), 5: (1, -1),
             6: (1, 0), 7: (1, 1)}


@dataclass(frozen=True)
class _Node:
    bit: int
    lo: object  # _Node or 0/1
    hi: object


def build_bdd(table, order: tuple[int, ...]):
    """A reduced ordered BDD of a 256-entry table over neighbour bits, tested top-down in
    ``order``; returns (root, nodes in creation order). Terminals are the ints 0 and 1."""
    unique: dict[tuple, _Node] = {}

    def make(level: int, fixed: int):
        if level == len(order):
            return int(bool(table[fixed]))
        b = order[level]
        lo = make(level + 1, fixed)
        hi = make(level + 1, fixed | (1 << b))
        if lo is hi or (isinstance(lo, int) and lo == hi):
            return lo
        key = (b, id(lo) if isinstance(lo, _Node) else lo, id(hi) if isinstance(hi, _Node) else hi)
        if key not in unique:
            unique[key] = _Node(b, lo, hi)
        return unique[key]

    root = make(0, 0)
    return root, list(unique.values())


def best_row_order(table, bits=THIN_BITS) -> tuple[int, ...]:
    """The variable order, grouped by neighbour row, with the smallest BDD."""
    import itertools

    groups = {}
    for b, (dy, _) in bits.items():
        groups.setdefault(dy, []).append(b)
    best = None
    for gorder in itertools.permutations(sorted(groups)):
        for parts in itertools.product(*[itertools.permutations(groups[g]) for g in gorder]):
            order = tuple(b for p in parts for b in p)
            size = len(build_bdd(table, order)[1])
            if best is None or size < best[0]:
                best = (size, order)
    return best[1]


def neighbourhood_pass(src: Source, table, inp: str, out: str, changed: str, scratch: str,
                       bits=THIN_BITS, order: tuple[int, ...] | None = None) -> None:
    """One parallel sub-iteration: out = inp and not table[neighbour code of inp].

    The table becomes a BDD whose variables are grouped by neighbour row; A holds the row
    of the node being computed (loaded when the row changes), so every BDD node is one lut
    (``var ? hi : lo``) reading its variable off the neighbour links (left, a, right). Node
    values live in B, C, D and spill to the scratch row. The variable order and the order
    in which nodes are computed are chosen for the shortest row body. The removed pixels
    are ORed into the ``changed`` row.
    """
    evaluation = "levels"
    if order is None:
        order, evaluation = _best_schedule_order(tuple(bool(v) for v in table),
                                                 tuple(sorted(bits.items())))
    body, slots = _schedule(table, order, inp, out, changed, scratch, bits, evaluation)
    src.row_loop([body])
    src.scratch_rows = max(getattr(src, "scratch_rows", 0), slots)


@functools.lru_cache(maxsize=16)
def _best_schedule_order(table: tuple, bits_items: tuple) -> tuple[tuple[int, ...], str]:
    """The row-grouped variable order and node evaluation order whose scheduled row body
    is shortest."""
    bits = dict(bits_items)
    groups: dict[int, list[int]] = {}
    for b, (dy, _) in bits.items():
        groups.setdefault(dy, []).append(b)
    best = None
    for gorder in itertools.permutations(sorted(groups)):
        for parts in itertools.product(*[itertools.permutations(groups[g]) for g in gorder]):
            order = tuple(b for p in parts for b in p)
            for evaluation in ("levels", "dfs", "dfs-hi"):
                body, _ = _schedule(table, order, "P", "Q", "C", "S", bits, evaluation)
                if best is None or len(body) < best[0]:
                    best = (len(body), order, evaluation)
    return best[1], best[2]


def _schedule(table, order, inp, out, changed, scratch, bits, evaluation="levels"):
    """The row body of one sub-iteration for a variable order: (instructions, scratch rows).

    ``evaluation`` "levels" computes the nodes deepest variable first (one load of A per
    neighbour row); "dfs" in depth-first post-order (fewer live values, more loads of A).
    """
    root, nodes = build_bdd(table, order)
    level = {b: i for i, b in enumerate(order)}
    index = {id(n): i for i, n in enumerate(nodes)}
    # parents per node (uses); the root is used once by the final andn
    uses: dict[int, int] = {}
    for n in nodes:
        for ch in (n.lo, n.hi):
            if isinstance(ch, _Node):
                uses[id(ch)] = uses.get(id(ch), 0) + 1
    if isinstance(root, _Node):
        uses[id(root)] = uses.get(id(root), 0) + 1
    # evaluation order: deepest variable first, so children come before parents
    if evaluation == "levels":
        todo = sorted(nodes, key=lambda n: -level[n.bit])
    else:
        todo, seen = [], set()

        def visit(n) -> None:
            if not isinstance(n, _Node) or id(n) in seen:
                return
            seen.add(id(n))
            first, second = (n.hi, n.lo) if evaluation == "dfs-hi" else (n.lo, n.hi)
            visit(first)
            visit(second)
            todo.append(n)

        visit(root)
    body: list[str] = []
    loc: dict[int, tuple[str, object]] = {}
    free_regs = ["b", "c", "d"]
    free_slots: list[int] = []
    slots_used = [0]
    next_use: dict[int, int] = {}
    for i, n in enumerate(todo):
        for ch in (n.lo, n.hi):
            if isinstance(ch, _Node):
                next_use[id(ch)] = max(next_use.get(id(ch), -1), i)

    def operand(ch) -> str:
        if not isinstance(ch, _Node):
            return str(ch)
        kind, where = loc[id(ch)]
        return where if kind == "reg" else f"[{scratch} + {where}]"

    def spill(avoid: set) -> None:
        # the register value needed latest goes to the scratch row
        # ties go to the node created first (never to id(), which varies from run to run)
        cands = [(next_use.get(k, 1 << 30), -index[k], k) for k, (kind, w) in loc.items()
                 if kind == "reg" and k not in avoid]
        _, _, victim = max(cands)
        reg = loc[victim][1]
        slot = free_slots.pop() if free_slots else slots_used[0]
        if slot == slots_used[0]:
            slots_used[0] += 1
        body.append(f"st   [{scratch} + {slot}], {reg}")
        loc[victim] = ("mem", slot)
        free_regs.append(reg)

    current_row = None
    for n in todo:
        dy, dx = bits[n.bit]
        if dy != current_row:
            body.append(f"ld   a, {at(inp, dy)}")
            current_row = dy
        children = {id(c) for c in (n.lo, n.hi) if isinstance(c, _Node)}
        mem_children = [c for c in (n.lo, n.hi) if isinstance(c, _Node) and loc[id(c)][0] == "mem"]
        if len(mem_children) == 2:
            if not free_regs:
                spill(children)
            reg = free_regs.pop()
            c = mem_children[0]
            body.append(f"ld   {reg}, {operand(c)}")
            free_slots.append(loc[id(c)][1])
            loc[id(c)] = ("reg", reg)
        hi, lo = operand(n.hi), operand(n.lo)
        # a child whose last use this is may give its register to the result (the lut
        # reads its operands before it writes); freed scratch slots are reused only after
        dying = [c for c in (n.lo, n.hi) if isinstance(c, _Node) and uses[id(c)] == 1
                 and loc[id(c)][0] == "reg"]
        if free_regs:
            dst = free_regs.pop()
        elif dying:
            dst = loc[id(dying[0])][1]
            loc[id(dying[0])] = ("dst", dst)
        else:
            spill(children)
            dst = free_regs.pop()
        var = _NEIGHBOUR[dx]
        body.append(f"lut  {dst}, {TT_MUX:#04x}, {var}, {hi}, {lo}")
        for c in (n.lo, n.hi):
            if isinstance(c, _Node):
                uses[id(c)] -= 1
                if uses[id(c)] == 0:
                    kind, where = loc.pop(id(c))
                    if kind == "reg":
                        free_regs.append(where)
                    elif kind == "mem":
                        free_slots.append(where)
        loc[id(n)] = ("reg", dst)
    # out = inp and not root; removed = inp xor out, ORed into the changed row
    if isinstance(root, _Node):
        r = operand(root)
        if loc[id(root)][0] == "mem":
            body.append(f"ld   b, {r}")
            r = "b"
        body.append(f"andn c, {at(inp)}, {r}")
    else:
        body.append(f"{'ld ' if root == 0 else 'and'}  c, {at(inp)}" + (", 0" if root else ""))
    body += [f"st   {at(out)}, c", f"xor  d, c, {at(inp)}", f"or   d, d, [{changed}]",
             f"st   [{changed}], d"]
    return body, slots_used[0]


def thin_program(tables) -> Source:
    """Thinning by parallel sub-iterations (one table each), repeated until an iteration
    removes nothing (the global OR of the changed row). SRC in, DST out."""
    src = Source("thinning by parallel 3x3 sub-iterations until nothing changes")
    src.input("SRC")
    src.output("DST")
    src.plane("TMP")
    src.decls.append(".plane CHANGED, 1")
    copy_pass(src, "SRC", "DST")
    top = src.label("thin_top")
    src.code.append(f"{top}:")
    src.emit("st   [CHANGED], 0")
    planes = ["DST", "TMP"]
    for k, table in enumerate(tables):
        neighbourhood_pass(src, table, planes[k % 2], planes[(k + 1) % 2], "CHANGED", "SCRATCH")
    if len(tables) % 2:
        copy_pass(src, "TMP", "DST")
    src.emit("ld   a, [CHANGED]", "gor", f"bf   {top}")
    src.decls.append(f".plane SCRATCH, {max(1, getattr(src, 'scratch_rows', 1))}")
    return src


#: scikit-image's skeletonize (Zhang and Suen's two sub-iterations, as implemented in its
#: compiled ``_fast_skeletonize``) as a table over the neighbour code of :data:`THIN_BITS`:
#: bit 0 set = the pixel is removed in the first sub-iteration, bit 1 = in the second.
#: scikit-image does not expose its table; this one was measured from it: a pixel that
#: survives to the final skeleton cannot have been removed by the first sub-iteration of the
#: first iteration (which sees the original codes), and likewise for the second
#: sub-iteration after the first is applied; over 3000 random images every code was seen.
#: tests/test_morphology_skeleton.py checks the table against scikit-image itself.
SKELETONIZE_TABLE = (
    0, 0, 0, 1, 0, 3, 1, 1, 0, 0, 0, 0, 1, 1, 3, 3, 0, 0, 0, 0, 3, 0, 1, 0, 0, 0, 0, 0,
    1, 0, 3, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, 1, 0, 1, 0,
    3, 0, 0, 0, 3, 0, 3, 1, 0, 3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0,
    0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 2, 2, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    2, 0, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0, 1, 0, 1, 0, 0, 2, 0, 3, 0, 2, 0, 3, 0, 0, 0, 0,
    0, 0, 0, 3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 3,
    0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 2, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    3, 3, 0, 3, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 3, 2, 0, 2, 0, 0, 0, 0, 3, 2, 0, 0,
    1, 0, 0, 0,
)


def skeletonize_tables() -> list[list[bool]]:
    """The two sub-iterations' deletion tables of :data:`SKELETONIZE_TABLE`."""
    return [[bool(v & 1) for v in SKELETONIZE_TABLE], [bool(v & 2) for v in SKELETONIZE_TABLE]]


