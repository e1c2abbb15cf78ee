"""All Hypothesis strategies of the suite, with their size limits named in one place.

Each area keeps its strategies in its own section below.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from ais5000 import random_programs as _rp

# --- size limits ----------------------------------------------------------------------
MIN_PES = 8
MAX_PES = 1024
MAX_ROWS = 48


# --- machine and images (foundation) ---------------------------------------------------
@st.composite
def machine_sizes(draw, min_pes: int = MIN_PES, max_pes: int = MAX_PES) -> int:
    """A PE count: a multiple of 8 from min_pes to max_pes, biased to small machines."""
    return draw(st.sampled_from([p for p in (8, 16, 24, 64, 72, 128, 200, 256, 512, 1024)
                                 if min_pes <= p <= max_pes]))


@st.composite
def binary_images(draw, max_rows: int = MAX_ROWS, max_cols: int = 1024, min_rows: int = 1,
                  min_cols: int = 1):
    rows = draw(st.integers(min_rows, max_rows))
    cols = draw(st.integers(min_cols, max_cols))
    density = draw(st.sampled_from([0.1, 0.5, 0.9]))
    seed = draw(st.integers(0, 2**32 - 1))
    return np.random.default_rng(seed).random((rows, cols)) < density


@st.composite
def grey_images(draw, max_rows: int = MAX_ROWS, max_cols: int = 1024, min_rows: int = 1,
                min_cols: int = 1):
    rows = draw(st.integers(min_rows, max_rows))
    cols = draw(st.integers(min_cols, max_cols))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    img = rng.integers(0, 256, (rows, cols), dtype=np.uint8)
    # sometimes push values to the extremes, where saturation bugs live
    if draw(st.booleans()):
        img[rng.random((rows, cols)) < 0.2] = 255
        img[rng.random((rows, cols)) < 0.2] = 0
    return img


class _HypothesisPick(_rp.Pick):
    """The program generator's choices drawn from Hypothesis (so failures shrink)."""

    def __init__(self, draw):
        super().__init__()
        self._draw = draw

    def integer(self, lo: int, hi: int) -> int:
        return self._draw(st.integers(lo, hi))


build_machine_program = _rp.build_machine_program


@st.composite
def machine_programs(draw, mem_bits: int = 32, max_body: int = 24):
    """Random programs over the whole instruction table (:func:`build_machine_program`)."""
    return build_machine_program(_HypothesisPick(draw), mem_bits, max_body)


def seeded_machine_programs(seed: int, count: int, mem_bits: int = 32):
    """``count`` programs of :func:`build_machine_program` from a seeded RNG."""
    return _rp.seeded_programs(seed, count, mem_bits)


# --- asm ----------------------------------------------------------------------------------
# Assembly programs generated from the instruction table (so a new instruction is covered
# as soon as it is in the table), and sources for fuzzing the assembler.
from ais5000 import isa as _isa  # noqa: E402

MAX_ASM_INSTRUCTIONS = 40
MAX_ASM_PLANES = 4
MAX_ASM_PLANE_ROWS = 64
MAX_ASM_MUTATIONS = 4

_ASM_FIELDS = {f.name: f for fields in _isa.FORMATS.values() for f in fields}
_ASM_PE_SOURCES = [name for name, code in _isa.SOURCE_CODES.items()
                   if code != _isa.SRC_MEM and not name.isdigit()]


_ASM_CASES = st.sampled_from(("lower", "upper", "title"))


@st.composite
def _asm_cased(draw, word: str) -> str:
    """``word`` in lower, upper or title case (mnemonics and registers ignore case)."""
    how = draw(_ASM_CASES)
    return word.lower() if how == "lower" else word.upper() if how == "upper" else word.title()


def _asm_number_text(value: int, style: str) -> str:
    sign, mag = ("-", -value) if value < 0 else ("", value)
    if style == "hex":
        return f"{sign}0x{mag:x}"
    if style == "bin":
        return f"{sign}0b{mag:b}"
    return str(value)


_ASM_LEAF_FORMS = st.sampled_from(("dec", "hex", "bin"))
_ASM_FORMS = st.sampled_from(("dec", "hex", "bin", "sum", "diff", "prod", "inv", "or", "shift"))


@st.composite
def asm_expressions(draw, value: int, depth: int = 2) -> str:
    """Text of an integer expression that folds to ``value`` (compound parts in parens)."""
    form = draw(_ASM_FORMS if depth else _ASM_LEAF_FORMS)
    if form in ("dec", "hex", "bin"):
        return _asm_number_text(value, form)
    sub = lambda v: draw(asm_expressions(v, depth - 1))  # noqa: E731
    if form == "sum":
        k = draw(st.integers(-50, 50))
        return f"({sub(value - k)}) + ({sub(k)})"
    if form == "diff":
        k = draw(st.integers(-50, 50))
        return f"({sub(value + k)}) - ({sub(k)})"
    if form == "prod" and value % 3 == 0:
        return f"({sub(value // 3)}) * 3"
    if form == "inv":
        return f"~({sub(~value)})"
    if form == "or" and value >= 0:
        low = value & 0xF
        return f"({sub(value - low)}) | {low}"
    if form == "shift" and value >= 0 and value % 4 == 0:
        return f"({sub(value // 4)}) << 2"
    return str(value)


def _asm_field_values(name: str):
    f = _ASM_FIELDS[name]
    return st.one_of(st.integers(max(f.min, -20), min(f.max, 40)), st.integers(f.min, f.max))


@st.composite
def asm_memory_operands(draw, planes: dict[str, int]) -> str:
    """``[address]``, ``[address + rN]``, ``[rN + address]`` or ``[rN]`` text."""
    index = draw(st.none() | st.integers(0, _isa.CONTROLLER_REGISTERS - 1))
    base = draw(_asm_field_values("base"))
    use_plane = planes and draw(st.booleans())
    if use_plane:
        name = draw(st.sampled_from(sorted(planes)))
        offset = base - planes[name]
        base_text = f"{name} + ({draw(asm_expressions(offset))})"
    else:
        base_text = draw(asm_expressions(base))
    if index is None:
        return f"[{base_text}]"
    reg = draw(_asm_cased(f"r{index}"))
    if base == 0 and not use_plane and draw(st.booleans()):
        return f"[{reg}]"
    if draw(st.booleans()):
        return f"[({base_text}) + {reg}]"
    return f"[{reg} + ({base_text})]"


@st.composite
def asm_operands(draw, kind: str, field: str, *, planes: dict[str, int], labels: list[str],
                 memory_allowed: bool) -> tuple[str, bool]:
    """Text for one operand of ``kind``; returns (text, whether it is a memory operand)."""
    if kind == "preg":
        return draw(_asm_cased(draw(st.sampled_from(_isa.PE_REGISTERS)))), False
    if kind == "psrc":
        choices = ["name", "const"] + (["mem"] if memory_allowed else [])
        pick = draw(st.sampled_from(choices))
        if pick == "mem":
            return draw(asm_memory_operands(planes)), True
        if pick == "const":
            return draw(asm_expressions(draw(st.integers(0, 1)), depth=1)), False
        return draw(_asm_cased(draw(st.sampled_from(_ASM_PE_SOURCES)))), False
    if kind == "mem":
        return draw(asm_memory_operands(planes)), True
    if kind == "xmem":
        text = draw(asm_memory_operands(planes))
        reg = draw(_asm_cased(draw(st.sampled_from(_isa.PE_REGISTERS))))
        return f"[({text[1:-1]}) + {reg}]", True
    if kind == "tt":
        return draw(asm_expressions(draw(st.integers(0, 255)))), False
    if kind == "bit":
        return draw(asm_expressions(draw(st.integers(0, 1)), depth=1)), False
    if kind == "creg":
        return draw(_asm_cased(f"r{draw(st.integers(0, _isa.CONTROLLER_REGISTERS - 1))}")), False
    if kind == "imm":
        return draw(asm_expressions(draw(_asm_field_values(field)))), False
    if kind == "reg_or_imm":
        if draw(st.booleans()):
            return f"r{draw(st.integers(0, _isa.CONTROLLER_REGISTERS - 1))}", False
        return draw(asm_expressions(draw(_asm_field_values("imm")))), False
    if kind == "label":
        if labels and draw(st.booleans()):
            return draw(st.sampled_from(labels)), False
        return draw(asm_expressions(draw(_asm_field_values(field)))), False
    raise AssertionError(f"strategies.py has no generator for operand kind {kind!r}")


@st.composite
def asm_programs(draw, max_instructions: int = MAX_ASM_INSTRUCTIONS) -> str:
    """A valid source: planes, labels and instructions drawn from the instruction table."""
    lines: list[str] = []
    planes: dict[str, int] = {}
    next_free = 0
    for k in range(draw(st.integers(0, MAX_ASM_PLANES))):
        rows = draw(st.integers(1, MAX_ASM_PLANE_ROWS))
        bits = draw(st.sampled_from([1, 1, 2, 8]))
        planes[f"P{k}"] = next_free + 1
        next_free += bits * (rows + 2)
        lines.append(f".plane P{k}, {rows}" + (f", {bits}" if bits > 1 else ""))
        if draw(st.booleans()):
            lines.append(f".{draw(st.sampled_from(['input', 'output']))} P{k}")
    count = draw(st.integers(1, max_instructions))
    label_at = sorted(set(draw(st.lists(st.integers(0, count), max_size=6))))
    labels = [f"lab{i}" for i in range(len(label_at))]
    for pc in range(count + 1):
        for name, at in zip(labels, label_at):
            if at == pc:
                lines.append(f"{name}:")
        if pc == count:
            break
        spec = draw(st.sampled_from(_isa.INSTRUCTIONS))
        operands: list[str] = []
        has_memory = False
        for kind, field in zip(spec.operand_kinds, spec.operand_fields):
            text, is_memory = draw(asm_operands(kind, field, planes=planes, labels=labels,
                                                memory_allowed=not has_memory))
            has_memory = has_memory or is_memory
            operands.append(text)
        mnemonic = draw(_asm_cased(spec.mnemonic))
        comment = draw(st.sampled_from(["", "   ; a comment", ";"]))
        lines.append(f"        {mnemonic} {', '.join(operands)}{comment}".rstrip())
    return "\n".join(lines) + draw(st.sampled_from(["", "\n"]))


_ASM_FUZZ_NAMES = ([i.mnemonic for i in _isa.INSTRUCTIONS] + list(_isa.PE_REGISTERS)
                   + ["left", "right", "r0", "r1", "r15", "r16", "row", "SRC", "ROWS", "M", "p",
                      "x.y", "_", "."])


def asm_grammar_sources():
    """Sources drawn from asm/grammar.lark (hypothesis.extra.lark), tokens spaced apart."""
    from hypothesis.extra.lark import from_lark

    import asm.parser

    names = st.one_of(st.sampled_from(_ASM_FUZZ_NAMES),
                      st.from_regex(r"[A-Za-z_.][A-Za-z0-9_.]{0,6}", fullmatch=True))
    numbers = st.one_of(st.integers(0, 300).map(str), st.integers(0, 2**30).map(hex),
                        st.integers(0, 64).map(bin), st.sampled_from(["0", "1", "255"]))
    return from_lark(asm.parser.grammar(), explicit={
        "NAME": names.map(lambda s: f" {s} "),
        "NUMBER": numbers.map(lambda s: f" {s} "),
        "WS": st.just(" "),
        "COMMENT": st.sampled_from(["; note", ";"]),
        "STRING": st.sampled_from(['"missing.inc"', '""', '"."']),
    })


_ASM_MUTATION_ALPHABET = "[](),:;.+-*/%<>&|~\"\n \t0123456789abcxrR_."


@st.composite
def asm_mutated_sources(draw) -> str:
    """A valid program with a few random edits: deletions, insertions, duplicated lines."""
    text = draw(asm_programs(max_instructions=12))
    for _ in range(draw(st.integers(1, MAX_ASM_MUTATIONS))):
        how = draw(st.sampled_from(["delete", "insert", "duplicate", "directive"]))
        at = draw(st.integers(0, len(text)))
        if how == "delete":
            text = text[:at] + text[at + draw(st.integers(1, 6)):]
        elif how == "insert":
            text = text[:at] + draw(st.text(_ASM_MUTATION_ALPHABET, min_size=1, max_size=6)) \
                + text[at:]
        elif how == "duplicate":
            lines = text.split("\n")
            k = draw(st.integers(0, len(lines) - 1))
            lines.insert(k, lines[k])
            text = "\n".join(lines)
        else:
            snippet = draw(st.sampled_from([
                ".equ X, 3", ".param ROWS", ".param ROWS, 2", ".plane Q, ROWS", ".input Q",
                ".rept 2", ".endr", ".macro M p", ".endm", "M 1", "M", ".include \"nope.inc\"",
                ".word 0x1f00000000000000", ".rept 3, I\n ld a, [I]\n.endr"]))
            text = text[:at] + "\n" + snippet + "\n" + text[at:]
    return text


# --- morphology -------------------------------------------------------------------------
#: named footprints the property tests draw from (small ones: the tests run many examples)
MORPH_SPECS = ("square:1", "square:3", "square:5", "rectangle:3,5", "rectangle:5,1",
               "diamond:1", "diamond:2", "cross:3", "cross:5", "octagon:1,1", "disk:1",
               "disk:2", "line:5,0", "line:5,90", "line:5,45", "line:7,135", "line:7,30")
MORPH_MAX_FOOTPRINT = 7


@st.composite
def footprint_arrays(draw, max_size: int = MORPH_MAX_FOOTPRINT):
    """A random footprint: odd height and width up to max_size, at least one pixel set."""
    h = draw(st.integers(0, max_size // 2)) * 2 + 1
    w = draw(st.integers(0, max_size // 2)) * 2 + 1
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    arr = rng.random((h, w)) < draw(st.sampled_from([0.3, 0.6, 1.0]))
    if not arr.any():
        arr[h // 2, w // 2] = True
    return arr


def footprints(max_size: int = MORPH_MAX_FOOTPRINT):
    """A named footprint spec or a random footprint array."""
    return st.one_of(st.sampled_from(MORPH_SPECS), footprint_arrays(max_size))


@st.composite
def margined_binary_images(draw, margin: int, max_rows: int = 24, max_cols: int = 64):
    """A binary image whose outer ``margin`` rows and columns are 0 (so border rules do
    not matter for laws such as extensivity of the closing)."""
    img = draw(binary_images(max_rows=max_rows, max_cols=max_cols))
    out = np.zeros((img.shape[0] + 2 * margin, img.shape[1] + 2 * margin), bool)
    out[margin:margin + img.shape[0], margin:margin + img.shape[1]] = img
    return out


#: small footprints for the grey (8-bit) properties, whose passes cost 43 cycles a row each
GREY_SPECS = ("square:3", "cross:3", "line:3,45", "line:3,135", "rectangle:1,3",
              "rectangle:3,1", "diamond:2", "disk:1")


def grey_footprints():
    """A small named footprint or a random footprint of at most 3 x 3."""
    return st.one_of(st.sampled_from(GREY_SPECS), footprint_arrays(max_size=3))


@st.composite
def grey_image_pairs(draw, max_rows: int = 12, max_cols: int = 1024):
    """Two 8-bit images of the same shape."""
    x = draw(grey_images(max_rows=max_rows, max_cols=max_cols))
    y = draw(grey_images(min_rows=x.shape[0], max_rows=x.shape[0], min_cols=x.shape[1],
                         max_cols=x.shape[1]))
    return x, y


@st.composite
def hit_or_miss_footprints(draw, max_size: int = 5):
    """(hit, miss): a footprint and None (SciPy's complement), its complement, or a random
    footprint disjoint from it (None when that is empty)."""
    from host.morphology.footprints import as_footprint

    hit = draw(footprints(max_size=max_size))
    hit_arr = as_footprint(hit).array
    kind = draw(st.sampled_from(["default", "complement", "disjoint"]))
    if kind == "default":
        return hit, None
    if kind == "complement":
        return hit, (~hit_arr if (~hit_arr).any() else None)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    miss = (rng.random(hit_arr.shape) < 0.3) & ~hit_arr
    return hit, (miss if miss.any() else None)


@st.composite
def machine_and_binary_image(draw, max_rows: int = 20, max_pes: int = 1024):
    """(pes, image) with the image no wider than the machine."""
    pes = draw(machine_sizes(max_pes=max_pes))
    return pes, draw(binary_images(max_rows=max_rows, max_cols=pes))



# --- pebble_pond ------------------------------------------------------------------------
#: Size limits of the Pebble_Pond strategies.
POND_MAX_ROWS = 40
POND_MAX_COLS = 72
POND_MAX_POINTS = 12
POND_METRICS = ("octagonal", "octagonal-cross-first", "chessboard", "city-block")


def pond_metrics():
    """One of the four wave schedules."""
    return st.sampled_from(POND_METRICS)


@st.composite
def pond_point_sets(draw, max_rows: int = POND_MAX_ROWS, max_cols: int = POND_MAX_COLS,
                    min_points: int = 0, max_points: int = POND_MAX_POINTS):
    """(points, shape): distinct (x, y) sources in a random image shape, often on the border.

    Returns an (n, 2) int64 array in random (not line-scan) order and (rows, cols).
    """
    rows = draw(st.integers(1, max_rows))
    cols = draw(st.integers(min(max_cols, max(1, -(-min_points // rows))), max_cols))
    n = draw(st.integers(min(min_points, rows * cols), min(max_points, rows * cols)))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    flat = rng.choice(rows * cols, size=n, replace=False)
    xy = np.stack([flat % cols, flat // cols], axis=1).astype(np.int64)
    if n and draw(st.booleans()):
        # push some sources onto the border, where clipping bugs live
        k = rng.integers(0, n, size=max(1, n // 3))
        side = rng.integers(0, 4, size=len(k))
        for idx, s_ in zip(k, side):
            if s_ == 0:
                xy[idx, 0] = 0
            elif s_ == 1:
                xy[idx, 0] = cols - 1
            elif s_ == 2:
                xy[idx, 1] = 0
            else:
                xy[idx, 1] = rows - 1
        _, first = np.unique(xy[:, 1] * cols + xy[:, 0], return_index=True)
        if len(first) >= min_points:
            xy = xy[np.sort(first)]
        else:
            xy = np.stack([flat % cols, flat // cols], axis=1).astype(np.int64)
    return xy, (rows, cols)


@st.composite
def pond_machines(draw, cols: int) -> int:
    """A PE count for a ``cols``-wide image: exactly the width (rounded up to 8), a little
    wider, or much wider (waves then spread into PEs past the image)."""
    fit = max(8, -(-cols // 8) * 8)
    return draw(st.sampled_from(sorted({fit, fit + 8, max(fit, 128)})))


def pond_horizons():
    """No horizon (every pair meets), or a short one."""
    return st.one_of(st.none(), st.integers(1, 12))


# --- mrm ----------------------------------------------------------------------------------
MRM_MAX_MODEL = 6        # naive matching is O(M^2 N^2) assignments: keep instances small
MRM_MAX_DATA = 9


@st.composite
def mrm_instances(draw, max_model: int = MRM_MAX_MODEL, max_data: int = MRM_MAX_DATA,
                  attributes: bool = False, kinds: bool = False):
    """(model, data): a model, and data holding a noisy similar copy of part of it plus
    clutter; positions on a coarse grid now and then so that ties and near-ties occur."""
    from host.matching.mrm import Attribute, FeatureSet, Transform

    m = draw(st.integers(2, max_model))
    n = draw(st.integers(2, max_data))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    coarse = draw(st.booleans())
    model_xy = rng.uniform(0, 60, (m, 2))
    if coarse:
        model_xy = np.round(model_xy / 5) * 5
    model_xy = np.unique(model_xy, axis=0)
    while len(model_xy) < 2:
        model_xy = np.unique(np.vstack([model_xy, rng.uniform(0, 60, (2, 2))]), axis=0)
    m = len(model_xy)
    T = Transform(rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(-np.pi, np.pi),
                  float(np.exp(rng.uniform(np.log(0.5), np.log(2)))))
    keep = rng.permutation(m)[:min(m, n, int(rng.integers(0, m + 1)))]
    real = T.inverse().apply(model_xy[keep]) + rng.normal(0, draw(st.sampled_from([0, 0.3, 2])),
                                                          (len(keep), 2))
    clutter = rng.uniform(-40, 100, (n - len(keep), 2))
    data_xy = np.vstack([real, clutter])
    mk = dk = None
    if kinds:
        labels = np.array(["vertex", "segment"])
        mk = labels[rng.integers(0, 2, m)].tolist()
        dk = [mk[i] for i in keep] + labels[rng.integers(0, 2, n - len(keep))].tolist()
    ma = da = info = None
    if attributes:
        info = [Attribute("length", "length", 0.5), Attribute("slope", "slope", 4.0),
                Attribute("count", "plain", 1.0), Attribute("e0", "angle", 5.0, "enter"),
                Attribute("e1", "angle", 5.0, "enter")]
        ma = np.column_stack([rng.uniform(1, 20, m), rng.uniform(0, np.pi, m),
                              rng.integers(1, 4, m).astype(float),
                              rng.uniform(0, 2 * np.pi, (m, 2))])
        ma[rng.random(m) < 0.2, 0] = np.nan
        ma[rng.random(m) < 0.3, 4] = np.nan
        ma[0, 0] = 5.0
        da = np.column_stack([rng.uniform(1, 20, n), rng.uniform(0, np.pi, n),
                              rng.integers(1, 4, n).astype(float),
                              rng.uniform(0, 2 * np.pi, (n, 2))])
        da[rng.random(n) < 0.3, 3] = np.nan
        da[:len(keep)] = ma[keep]
        da[:len(keep), 0] /= T.s
        da[:len(keep), 1] = np.mod(da[:len(keep), 1] - T.theta, np.pi)
        da[:len(keep), 3:] = np.mod(da[:len(keep), 3:] - T.theta, 2 * np.pi)
        if np.isnan(da[:, 3:]).all():
            da[0, 3] = 1.0
        da[rng.random(n) < 0.2, 1] = np.nan
        da[0, 1] = 1.0
        if np.isnan(da[:, 0]).all():
            da[0, 0] = 3.0
    model = FeatureSet(model_xy, attributes=ma, kinds=mk, attribute_info=info)
    if len(np.unique(data_xy, axis=0)) < n:      # coincident points are rejected: nudge
        data_xy = data_xy + rng.normal(0, 1e-3, data_xy.shape)
    data = FeatureSet(data_xy, attributes=da, kinds=dk, attribute_info=info)
    return model, data


# --- classifier ---------------------------------------------------------------------------
CLASSIFIER_LENGTH = 42
MAX_TRAINING_MESSAGES = 40


@st.composite
def classifier_messages(draw, min_size: int = 1, max_size: int = MAX_TRAINING_MESSAGES,
                        both_classes: bool = False):
    """42-bit message strings (class bit last); with ``both_classes`` both classes occur."""
    n = draw(st.integers(max(min_size, 2 if both_classes else 1), max_size))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    bits = (rng.random((n, CLASSIFIER_LENGTH)) < draw(st.sampled_from([0.2, 0.5]))).astype(int)
    if both_classes:
        bits[0, -1], bits[1, -1] = 0, 1
    return ["".join(map(str, row)) for row in bits]


@st.composite
def classifier_strings(draw, dont_care: float | None = None):
    """Classifier strings over 0 1 #, the class position 0 or 1; often very general, so
    that they match some messages."""
    p = dont_care if dont_care is not None else draw(st.sampled_from([0.3, 0.8, 0.95, 1.0]))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    cond = np.where(rng.random(CLASSIFIER_LENGTH - 1) < p, "#",
                    np.where(rng.random(CLASSIFIER_LENGTH - 1) < 0.5, "0", "1"))
    return "".join(cond) + draw(st.sampled_from("01"))
