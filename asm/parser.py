"""Parse source lines with asm/grammar.lark into positioned nodes.

The LALR parser runs with an inline transformer (no intermediate parse tree), so parsing
is one pass over the tokens.  Lark's exceptions are turned into :class:`AsmError` here
with a sentence saying what was expected.
"""

from __future__ import annotations

import threading
from importlib import resources
from typing import Any, cast

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from . import nodes as n
from .errors import AsmError

GRAMMAR_TEXT = resources.files(__package__).joinpath("grammar.lark").read_text(encoding="utf-8")

_DIRECTIVE_TERMINALS = ("EQU", "PARAM", "PLANE", "INPUT", "OUTPUT", "INCLUDE", "MACRO",
                        "ENDM", "REPT", "ENDR", "WORD")
_OPERATOR_TERMINALS = ("PLUS", "MINUS", "STAR", "SLASH", "PERCENT", "LSHIFT", "RSHIFT",
                       "AMPERSAND", "VBAR")
_EXPRESSION_START = {"NUMBER", "NAME", "LPAR", "MINUS", "PLUS", "TILDE"}
_PUNCTUATION = {"COMMA": "','", "COLON": "':'", "RSQB": "']'", "RPAR": "')'",
                "LSQB": "'['", "LPAR": "'('", "STRING": "a quoted file name"}


#: Longest number literal accepted (leading zeros included).
MAX_LITERAL_LENGTH = 256
#: Constants are 64-bit signed: every literal and every value computed from them.
INT_MIN, INT_MAX = -(1 << 63), (1 << 63) - 1


class _LiteralError(Exception):
    """A number literal the parser refuses (too long, out of range); turned into AsmError."""

    def __init__(self, message: str, token: Token) -> None:
        super().__init__(message)
        self.message = message
        self.token = token


def _number(tok: Token) -> int:
    text = tok.value
    if len(text) > MAX_LITERAL_LENGTH:
        raise _LiteralError(f"number literal too long ({len(text)} characters; at most "
                            f"{MAX_LITERAL_LENGTH})", tok)
    low = text.lower()
    if low.startswith(("0x", "0b")):
        value = int(low, 0)
    else:
        value = int(low, 10)
    if value > INT_MAX:
        raise _LiteralError(f"value out of range (64-bit): the literal {text} is above "
                            f"{INT_MAX}", tok)
    return value


def _position(token: Token) -> tuple[int, int]:
    """A token's (line, column); lark leaves them None only for tokens it made up."""
    return token.line or 1, token.column or 1


def _binary_rule(op: str) -> Any:
    """The transformer rule for a binary operator ``op``."""
    def build(self: Any, children: list) -> n.Binary:
        left, right = children[0], children[-1]
        return n.Binary(op=op, left=left, right=right, **self._pos(left))
    return build


def _unary_rule(op: str) -> Any:
    """The transformer rule for a unary operator ``op``."""
    def build(self: Any, children: list) -> n.Unary:
        (operand,) = children
        return n.Unary(op=op, operand=operand, **self._pos(operand))
    return build


class _Builder(Transformer):
    """Builds nodes from tokens; ``lines`` is the chunk being parsed (set per parse)."""

    def __init__(self) -> None:
        super().__init__()
        self.lines: list[n.SourceLine] = []

    def _at(self, token: Token) -> dict:
        line, column = _position(token)
        origin = self.lines[line - 1]
        return {"origin": origin, "column": origin.original_column(column), "index": line - 1}

    @staticmethod
    def _pos(node: n.Node) -> dict:
        return {"origin": node.origin, "column": node.column, "index": node.index}

    # --- expressions ---
    def number(self, children):
        (tok,) = children
        return n.Number(value=_number(tok), **self._at(tok))

    def name(self, children):
        (tok,) = children
        return n.Name(name=tok.value, **self._at(tok))

    or_ = _binary_rule("|")
    and_ = _binary_rule("&")
    shl = _binary_rule("<<")
    shr = _binary_rule(">>")
    add = _binary_rule("+")
    sub = _binary_rule("-")
    mul = _binary_rule("*")
    div = _binary_rule("/")
    mod = _binary_rule("%")
    neg = _unary_rule("-")
    pos = _unary_rule("+")
    inv = _unary_rule("~")

    def memory(self, children):
        bracket, expr = children
        return n.Memory(expr=expr, **self._at(bracket))

    # --- statements ---
    def label(self, children):
        (tok,) = children
        return n.Label(name=tok.value, **self._at(tok))

    def instruction(self, children):
        tok = children[0]
        return n.Instruction(mnemonic=tok.value, operands=list(children[1:]),
                             rest=tok.end_column - 1, **self._at(tok))

    def _name(self, tok: Token) -> n.Name:
        return n.Name(name=tok.value, **self._at(tok))

    def equ(self, children):
        kw, name, value = children
        return n.Equ(name=self._name(name), value=value, **self._at(kw))

    def param(self, children):
        kw, name, *default = children
        return n.Param(name=self._name(name), default=default[0] if default else None,
                       **self._at(kw))

    def plane(self, children):
        kw, name, rows, *bits = children
        return n.PlaneDecl(name=self._name(name), rows=rows, bits=bits[0] if bits else None,
                           **self._at(kw))

    def input(self, children):
        kw, name = children
        return n.Mark(kind="input", name=self._name(name), **self._at(kw))

    def output(self, children):
        kw, name = children
        return n.Mark(kind="output", name=self._name(name), **self._at(kw))

    def include(self, children):
        kw, path = children
        return n.Include(path=path.value[1:-1], **self._at(kw))

    def macro(self, children):
        kw, name, *params = children
        return n.MacroStart(name=self._name(name), params=[self._name(p) for p in params],
                            **self._at(kw))

    def endm(self, children):
        return n.MacroEnd(**self._at(children[0]))

    def rept(self, children):
        kw, count, *counter = children
        return n.Rept(count=count, counter=self._name(counter[0]) if counter else None,
                      **self._at(kw))

    def endr(self, children):
        return n.ReptEnd(**self._at(children[0]))

    def word(self, children):
        kw, value = children
        return n.Word(value=value, **self._at(kw))

    def line(self, children):
        label = statement = None
        for child in children:
            if isinstance(child, n.Label):
                label = child
            else:
                statement = child
        if label is None and statement is None:
            return None
        first = label if label is not None else statement
        return n.Line(index=first.index, label=label, statement=statement)

    def start(self, children):
        return [c for c in children if c is not None]


_lock = threading.Lock()
_builder = _Builder()
_parser: Lark | None = None


def _get_parser() -> Lark:
    global _parser
    if _parser is None:
        _parser = Lark(GRAMMAR_TEXT, parser="lalr", lexer="contextual", transformer=_builder,
                       maybe_placeholders=False)
    return _parser


def grammar(*, strict: bool = False) -> Lark:
    """A fresh Lark parser for the grammar that builds a plain parse tree.

    For tools and tests (``strict=True`` also checks for LALR conflicts and terminal
    collisions; it needs the ``interegular`` package).
    """
    return Lark(GRAMMAR_TEXT, parser="lalr", lexer="contextual", strict=strict)


def parse_lines(lines: list[n.SourceLine]) -> list[n.Line]:
    """Parse a chunk of source lines into :class:`nodes.Line` records (empty lines dropped).

    Raises
    ------
    AsmError
        On a syntax error, placed at the offending line and column.
    """
    text = "\n".join(line.text for line in lines)
    with _lock:
        parser = _get_parser()
        _builder.lines = lines
        try:
            result = parser.parse(text)
        except UnexpectedInput as exc:
            raise _syntax_error(exc, lines, text) from None
        except _LiteralError as exc:
            tok_line, tok_column = _position(exc.token)
            origin = lines[tok_line - 1]
            raise AsmError(exc.message, file=origin.file, line=origin.line,
                           column=origin.original_column(tok_column),
                           source_line=origin.shown, context=origin.context) from None
        except RecursionError:
            first = lines[0] if lines else n.SourceLine("", "<source>", 1)
            raise AsmError("expression nested too deeply", file=first.file, line=first.line,
                           column=1, source_line=first.shown, context=first.context) from None
        finally:
            _builder.lines = []
    return cast(list[n.Line], result)


# --- syntax errors ----------------------------------------------------------------------


def _describe_expected(expected: set[str]) -> str:
    phrases: list[str] = []
    if "LSQB" in expected:
        phrases.append("an operand")
    elif expected & _EXPRESSION_START == {"NAME"}:
        phrases.append("a name")
    elif expected & {"NUMBER", "LPAR"}:
        phrases.append("an expression")
    if any(t in expected for t in _DIRECTIVE_TERMINALS) and "NAME" in expected:
        phrases = ["an instruction", "a directive", "a label"]
    for term, phrase in _PUNCTUATION.items():
        if term in expected and term not in ("LSQB", "LPAR"):
            phrases.append(phrase)
    if any(t in expected for t in _OPERATOR_TERMINALS) and "NUMBER" not in expected:
        phrases.append("an operator")
    if "_NL" in expected or "$END" in expected:
        phrases.append("end of line")
    if not phrases:
        phrases = sorted(expected)
    if len(phrases) == 1:
        return phrases[0]
    return ", ".join(phrases[:-1]) + " or " + phrases[-1]


def _describe_token(tok: Token) -> str:
    if tok.type == "_NL":
        return "end of line"
    if tok.type == "$END":
        return "end of line"
    if tok.type == "STRING":
        return f"string {tok.value}"
    return repr(str(tok.value))


def _syntax_error(exc: UnexpectedInput, lines: list[n.SourceLine], text: str) -> AsmError:
    line = getattr(exc, "line", None)
    column = getattr(exc, "column", None)
    if isinstance(exc, UnexpectedToken):
        tok = exc.token
        expected = set(exc.expected)
        try:  # LALR merges lookaheads; ask the parser what it would really accept here
            expected = set(exc.interactive_parser.accepts()) or expected
        except Exception:  # pragma: no cover - fall back to the table's set
            expected = set(exc.expected)
        if tok.type == "$END" or line in (None, -1):
            line, column = len(lines), len(lines[-1].text) + 1 if lines else 1
        unexpected = _describe_token(tok)
        if tok.type in _DIRECTIVE_TERMINALS:
            unexpected = f"directive {tok.value!r}"
        message = f"unexpected {unexpected}; expected {_describe_expected(expected)}"
    elif isinstance(exc, UnexpectedCharacters):
        pos = exc.pos_in_stream if exc.pos_in_stream is not None else -1
        ch = text[pos] if 0 <= pos < len(text) else ""
        allowed = set(exc.allowed or ())
        what = f"character {ch!r}"
        message = f"unexpected {what}; expected {_describe_expected(allowed)}" if allowed \
            else f"unexpected {what}"
    else:  # pragma: no cover - other lark input errors
        message = f"syntax error ({exc.__class__.__name__})"
    if not lines:
        return AsmError(message, line=1, column=1)
    line = min(max(int(line or 1), 1), len(lines))
    origin = lines[line - 1]
    col = max(int(column or 1), 1)
    return AsmError(message, file=origin.file, line=origin.line,
                    column=origin.original_column(col), source_line=origin.shown,
                    context=origin.context)
