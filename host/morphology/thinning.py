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

    groups: dict[int, list] = {}
    for b, (dy, _) in bits.items():
        groups.setdefault(dy, []).append(b)
    best = None
    for gorder in itertools.permutations(sorted(groups)):
        for parts in itertools.product(*[itertools.permutations(groups[g]) for g in gorder]):
            order = tuple(b for p in parts for b in p)
            size = len(build_bdd(table, order)[1])
            if best is None or size < best[0]:
                best = (size, order)
    assert best is not None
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
    setattr(src, "scratch_rows", max(getattr(src, "scratch_rows", 0), slots))  # noqa: B010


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
    assert best is not None
    return best[1], best[2]


def _uses(root, nodes) -> dict[int, int]:
    """Parents per node (uses); the root is used once more by the final andn."""
    uses: dict[int, int] = {}
    for n in nodes:
        for ch in (n.lo, n.hi):
            if isinstance(ch, _Node):
                uses[id(ch)] = uses.get(id(ch), 0) + 1
    if isinstance(root, _Node):
        uses[id(root)] = uses.get(id(root), 0) + 1
    return uses


def _evaluation_order(root, nodes, level: dict, evaluation: str) -> list:
    """Children before parents: deepest variable first ("levels") or depth-first
    post-order ("dfs" low child first, "dfs-hi" high child first)."""
    if evaluation == "levels":
        return sorted(nodes, key=lambda n: -level[n.bit])
    todo: list = []
    seen: set = set()

    def visit(n) -> None:
        if not isinstance(n, _Node) or id(n) in seen:
            return
        seen.add(id(n))
        first, second = (n.hi, n.lo) if evaluation == "dfs-hi" else (n.lo, n.hi)
        visit(first)
        visit(second)
        todo.append(n)

    visit(root)
    return todo


class _Allocator:
    """Registers b, c, d and scratch-row slots for the BDD nodes' values of one row body.

    ``loc`` maps a node to ("reg", register), ("mem", slot) or ("dst", register: a dying
    child's register taken by its parent's result).
    """

    def __init__(self, body: list[str], scratch: str, next_use: dict, index: dict) -> None:
        self.body, self.scratch = body, scratch
        self.next_use, self.index = next_use, index
        self.loc: dict[int, tuple[str, object]] = {}
        self.free_regs = ["b", "c", "d"]
        self.free_slots: list[int] = []
        self.slots_used = 0

    def operand(self, ch) -> str:
        if not isinstance(ch, _Node):
            return str(ch)
        kind, where = self.loc[id(ch)]
        return str(where) if kind == "reg" else f"[{self.scratch} + {where}]"

    def spill(self, avoid: set) -> None:
        """The register value needed latest goes to the scratch row; ties go to the node
        created first (never to id(), which varies from run to run)."""
        cands = [(self.next_use.get(k, 1 << 30), -self.index[k], k)
                 for k, (kind, _) in self.loc.items() if kind == "reg" and k not in avoid]
        _, _, victim = max(cands)
        reg = self.loc[victim][1]
        slot = self.free_slots.pop() if self.free_slots else self.slots_used
        if slot == self.slots_used:
            self.slots_used += 1
        self.body.append(f"st   [{self.scratch} + {slot}], {reg}")
        self.loc[victim] = ("mem", slot)
        self.free_regs.append(str(reg))

    def reload_one(self, n, children: set) -> None:
        """With both children in the scratch row, bring the first back to a register."""
        mem = [c for c in (n.lo, n.hi) if isinstance(c, _Node) and self.loc[id(c)][0] == "mem"]
        if len(mem) < 2:
            return
        if not self.free_regs:
            self.spill(children)
        reg = self.free_regs.pop()
        c = mem[0]
        self.body.append(f"ld   {reg}, {self.operand(c)}")
        self.free_slots.append(self.loc[id(c)][1])  # type: ignore[arg-type]
        self.loc[id(c)] = ("reg", reg)

    def result_register(self, n, children: set, uses: dict) -> str:
        """A register for n's value: a free one, a dying child's (the lut reads its
        operands before it writes; freed scratch slots are reused only after), or a
        spilled one."""
        dying = [c for c in (n.lo, n.hi) if isinstance(c, _Node) and uses[id(c)] == 1
                 and self.loc[id(c)][0] == "reg"]
        if self.free_regs:
            return self.free_regs.pop()
        if dying:
            dst = str(self.loc[id(dying[0])][1])
            self.loc[id(dying[0])] = ("dst", dst)
            return dst
        self.spill(children)
        return self.free_regs.pop()

    def release_children(self, n, uses: dict) -> None:
        for c in (n.lo, n.hi):
            if isinstance(c, _Node):
                uses[id(c)] -= 1
                if uses[id(c)] == 0:
                    kind, where = self.loc.pop(id(c))
                    if kind == "reg":
                        self.free_regs.append(str(where))
                    elif kind == "mem":
                        self.free_slots.append(where)  # type: ignore[arg-type]


def _schedule(table, order, inp, out, changed, scratch, bits, evaluation="levels"):
    """The row body of one sub-iteration for a variable order: (instructions, scratch rows).

    ``evaluation`` "levels" computes the nodes deepest variable first (one load of A per
    neighbour row); "dfs" in depth-first post-order (fewer live values, more loads of A).
    """
    root, nodes = build_bdd(table, order)
    level = {b: i for i, b in enumerate(order)}
    index = {id(n): i for i, n in enumerate(nodes)}
    uses = _uses(root, nodes)
    todo = _evaluation_order(root, nodes, level, evaluation)
    next_use: dict[int, int] = {}
    for i, n in enumerate(todo):
        for ch in (n.lo, n.hi):
            if isinstance(ch, _Node):
                next_use[id(ch)] = max(next_use.get(id(ch), -1), i)
    body: list[str] = []
    alloc = _Allocator(body, scratch, next_use, index)
    current_row = None
    for n in todo:
        dy, dx = bits[n.bit]
        if dy != current_row:
            body.append(f"ld   a, {at(inp, dy)}")
            current_row = dy
        children = {id(c) for c in (n.lo, n.hi) if isinstance(c, _Node)}
        alloc.reload_one(n, children)
        hi, lo = alloc.operand(n.hi), alloc.operand(n.lo)
        dst = alloc.result_register(n, children, uses)
        body.append(f"lut  {dst}, {TT_MUX:#04x}, {_NEIGHBOUR[dx]}, {hi}, {lo}")
        alloc.release_children(n, uses)
        alloc.loc[id(n)] = ("reg", dst)
    # out = inp and not root; removed = inp xor out, ORed into the changed row
    if isinstance(root, _Node):
        r = alloc.operand(root)
        if alloc.loc[id(root)][0] == "mem":
            body.append(f"ld   b, {r}")
            r = "b"
        body.append(f"andn c, {at(inp)}, {r}")
    else:
        body.append(f"{'ld ' if root == 0 else 'and'}  c, {at(inp)}" + (", 0" if root else ""))
    body += [f"st   {at(out)}, c", f"xor  d, c, {at(inp)}", f"or   d, d, [{changed}]",
             f"st   [{changed}], d"]
    return body, alloc.slots_used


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


