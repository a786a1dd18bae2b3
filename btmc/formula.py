"""Boolean formulas over conditions (model-format.md, "Formulas").

Grammar: identifiers, ``true``, ``false``, ``!``, ``&``, ``|``, ``->``, ``<->`` and
parentheses; precedence ``!`` > ``&`` > ``|`` > ``->`` > ``<->``; ``->`` is
right-associative, ``&``, ``|`` and ``<->`` associate to the left.

A formula is a small immutable AST (:class:`Const`, :class:`Var`, :class:`Not`,
:class:`And`, :class:`Or`, :class:`Implies`, :class:`Iff`).  Every walker over it
(:func:`fold`) is iterative, so a formula with thousands of operators or deep
nesting never hits Python's recursion limit; the parser itself is a
shunting-yard loop for the same reason.

>>> f = parse("a & !b -> c | d")
>>> to_text(f)
'a & !b -> c | d'
>>> evaluate(f, {"a": True, "b": False, "c": False, "d": True})
True
"""

from __future__ import annotations

import re
from typing import Callable, Container, Iterable, Mapping, NamedTuple

IDENT = re.compile(r"[a-z_][a-z0-9_]*\Z")
RESERVED = frozenset({"true", "false"})
MAX_DEPTH = 5000          # nesting beyond this is an input error (documented in docs/model-format.md)


class FormulaError(ValueError):
    """A malformed formula; ``column`` is 1-based within the formula text."""

    def __init__(self, message: str, column: int):
        super().__init__(message)
        self.message, self.column = message, column


# ---------------------------------------------------------------------------
# AST
# ---------------------------------------------------------------------------

class Formula:
    """Base class of formula nodes; ``children`` lists the sub-formulas."""

    __slots__ = ()
    children: tuple = ()

    def __repr__(self) -> str:
        return "Formula(%r)" % to_text(self)

    def __str__(self) -> str:
        return to_text(self)


class Const(Formula):
    __slots__ = ("value",)

    def __init__(self, value: bool):
        self.value = bool(value)


class Var(Formula):
    __slots__ = ("name",)

    def __init__(self, name: str):
        self.name = name


class Not(Formula):
    __slots__ = ("children",)

    def __init__(self, arg: Formula):
        self.children = (arg,)

    @property
    def arg(self) -> Formula:
        return self.children[0]


class And(Formula):
    __slots__ = ("children",)

    def __init__(self, args: Iterable[Formula]):
        self.children = tuple(args)


class Or(Formula):
    __slots__ = ("children",)

    def __init__(self, args: Iterable[Formula]):
        self.children = tuple(args)


class Implies(Formula):
    __slots__ = ("children",)

    def __init__(self, left: Formula, right: Formula):
        self.children = (left, right)


class Iff(Formula):
    __slots__ = ("children",)

    def __init__(self, left: Formula, right: Formula):
        self.children = (left, right)


TRUE, FALSE = Const(True), Const(False)


def conj(parts: Iterable[Formula]) -> Formula:
    """The conjunction of ``parts`` (``true`` when empty), flattened."""
    out: list[Formula] = []
    for p in parts:
        if isinstance(p, And):
            out.extend(p.children)
        elif not (isinstance(p, Const) and p.value):
            out.append(p)
    if any(isinstance(p, Const) for p in out):
        return FALSE
    return TRUE if not out else out[0] if len(out) == 1 else And(out)


def disj(parts: Iterable[Formula]) -> Formula:
    """The disjunction of ``parts`` (``false`` when empty), flattened."""
    out: list[Formula] = []
    for p in parts:
        if isinstance(p, Or):
            out.extend(p.children)
        elif not (isinstance(p, Const) and not p.value):
            out.append(p)
    if any(isinstance(p, Const) for p in out):
        return TRUE
    return FALSE if not out else out[0] if len(out) == 1 else Or(out)


# ---------------------------------------------------------------------------
# Literals
# ---------------------------------------------------------------------------

class Lit(NamedTuple):
    """A literal: condition ``cond`` (``positive``) or its negation."""

    cond: str
    positive: bool = True

    def __str__(self) -> str:
        return self.cond if self.positive else "!" + self.cond

    def negated(self) -> "Lit":
        return Lit(self.cond, not self.positive)

    def holds(self, value: bool) -> bool:
        return value == self.positive

    def formula(self) -> Formula:
        return Var(self.cond) if self.positive else Not(Var(self.cond))


def parse_literal(text: str) -> Lit:
    """``id`` or ``!id``; raises :class:`FormulaError` otherwise."""
    body = text[1:] if text.startswith("!") else text
    if not IDENT.match(body) or body in RESERVED:
        raise FormulaError("%r is not a literal (an identifier [a-z_][a-z0-9_]*, "
                           "or ! and an identifier)" % text, 1)
    return Lit(body, not text.startswith("!"))


# ---------------------------------------------------------------------------
# Walkers
# ---------------------------------------------------------------------------

def fold(f: Formula, combine: Callable[[Formula, list], object]) -> object:
    """Bottom-up evaluation of ``combine(node, child_results)`` over the DAG of
    ``f``, each distinct node once, without recursion."""
    memo: dict[int, object] = {}
    stack: list[tuple[Formula, bool]] = [(f, False)]
    while stack:
        node, ready = stack.pop()
        key = id(node)
        if key in memo:
            continue
        if ready or not node.children:
            memo[key] = combine(node, [memo[id(c)] for c in node.children])
        else:
            stack.append((node, True))
            stack.extend((c, False) for c in node.children if id(c) not in memo)
    return memo[id(f)]


def variables(f: Formula) -> frozenset[str]:
    """The condition ids ``f`` mentions."""
    def combine(node, kids):
        if isinstance(node, Var):
            return frozenset((node.name,))
        return frozenset().union(*kids) if kids else frozenset()
    return fold(f, combine)


def depth(f: Formula) -> int:
    return fold(f, lambda node, kids: 1 + max(kids, default=0))


def evaluate(f: Formula, state: Mapping[str, bool]) -> bool:
    """Truth value of ``f`` in ``state`` (condition id -> bool)."""
    return compile_python(f, lambda name: (lambda s: state[name]))(None)


def compile_python(f: Formula, var: Callable[[str], Callable]) -> Callable:
    """``f`` as a Python closure ``g(arg) -> bool``; ``var(name)`` gives the
    closure of a variable (e.g. a bit test on an integer state)."""
    def combine(node, k):
        if isinstance(node, Const):
            v = node.value
            return lambda s: v
        if isinstance(node, Var):
            return var(node.name)
        if isinstance(node, Not):
            a = k[0]
            return lambda s: not a(s)
        if isinstance(node, And):
            return lambda s: all(g(s) for g in k)
        if isinstance(node, Or):
            return lambda s: any(g(s) for g in k)
        if isinstance(node, Implies):
            a, b = k
            return lambda s: (not a(s)) or b(s)
        a, b = k
        return lambda s: a(s) == b(s)
    return fold(f, combine)


_PREC = {Iff: 1, Implies: 2, Or: 3, And: 4, Not: 5}
_OPS = {Iff: " <-> ", Implies: " -> ", Or: " | ", And: " & "}


def to_text(f: Formula) -> str:
    """The formula in the model-format syntax, with as few parentheses as the
    precedence rules need."""
    def combine(node, kids):
        if isinstance(node, Const):
            return ("true" if node.value else "false"), 9
        if isinstance(node, Var):
            return node.name, 9
        prec = _PREC[type(node)]
        if isinstance(node, Not):
            text, p = kids[0]
            return "!" + (text if p >= prec else "(" + text + ")"), prec
        parts = []
        for i, (text, p) in enumerate(kids):
            # -> is right-associative, the others left: parenthesise the side
            # that would otherwise regroup
            if isinstance(node, Implies):
                need = p < prec or (p == prec and i == 0)
            else:
                need = p < prec or (p == prec and i > 0 and isinstance(node, Iff))
            parts.append("(" + text + ")" if need else text)
        return _OPS[type(node)].join(parts), prec
    return fold(f, combine)[0]


# ---------------------------------------------------------------------------
# Parser (shunting-yard)
# ---------------------------------------------------------------------------

_TOKEN = re.compile(r"\s*(?:(<->|->|[!&|()])|([A-Za-z_][A-Za-z0-9_]*)|(\S))")
_BINARY = {"<->": (1, "left", Iff), "->": (2, "right", Implies),
           "|": (3, "left", Or), "&": (4, "left", And)}


def _tokens(text: str):
    pos = 0
    while True:
        m = _TOKEN.match(text, pos)
        if m is None:
            return
        col = m.start(m.lastindex) + 1
        yield (m.group(m.lastindex), m.lastindex, col)
        pos = m.end()


def _apply(op, operands: list, col: int) -> None:
    if op == "!":
        operands.append(Not(operands.pop()))
        return
    right = operands.pop()
    left = operands.pop()
    cls = _BINARY[op][2]
    if cls is And:
        operands.append(conj_raw(left, right, And))
    elif cls is Or:
        operands.append(conj_raw(left, right, Or))
    else:
        operands.append(cls(left, right))


def conj_raw(left: Formula, right: Formula, cls) -> Formula:
    """``left op right`` for op in {&, |}, flattening a left operand of the same
    operator (no constant folding: the parse keeps what the user wrote)."""
    args = left.children if isinstance(left, cls) else (left,)
    return cls(args + (right,))


def parse(text: str, known: Container[str] | None = None) -> Formula:
    """Parse ``text``; when ``known`` is given every identifier must be in it.

    Raises :class:`FormulaError` with a 1-based column.
    """
    if not isinstance(text, str):
        raise FormulaError("a formula must be a string, got %s" % type(text).__name__, 1)
    operands: list[Formula] = []
    ops: list[tuple[str, int]] = []        # (operator or "(", column)
    expect_operand = True
    for tok, group, col in _tokens(text):
        if group == 3:
            raise FormulaError("unexpected character %r at column %d" % (tok, col), col)
        if expect_operand:
            if group == 2:
                if tok in RESERVED:
                    operands.append(TRUE if tok == "true" else FALSE)
                elif not IDENT.match(tok):
                    raise FormulaError("%r at column %d is not a condition id "
                                       "(lower case, digits, _)" % (tok, col), col)
                elif known is not None and tok not in known:
                    raise FormulaError("unknown condition %r at column %d" % (tok, col), col)
                else:
                    operands.append(Var(tok))
                expect_operand = False
            elif tok in ("!", "("):
                ops.append((tok, col))
            else:
                raise FormulaError("expected a condition, true, false, '!' or '(' at column %d, "
                                   "got %r" % (col, tok), col)
            continue
        if tok in _BINARY:
            prec, assoc, _ = _BINARY[tok]
            while ops and ops[-1][0] != "(":
                top = ops[-1][0]
                top_prec = 5 if top == "!" else _BINARY[top][0]
                if top_prec > prec or (top_prec == prec and assoc == "left"):
                    _apply(ops.pop()[0], operands, col)
                else:
                    break
            ops.append((tok, col))
            expect_operand = True
        elif tok == ")":
            while ops and ops[-1][0] != "(":
                _apply(ops.pop()[0], operands, col)
            if not ops:
                raise FormulaError("unbalanced ')' at column %d" % col, col)
            ops.pop()
        else:
            raise FormulaError("expected an operator or ')' at column %d, got %r" % (col, tok), col)
    end = len(text.rstrip()) + 1
    if expect_operand:
        if not text.strip():
            raise FormulaError("empty formula", 1)
        raise FormulaError("formula ends at column %d where a condition is expected" % end, end)
    while ops:
        op, col = ops.pop()
        if op == "(":
            raise FormulaError("'(' at column %d is never closed" % col, col)
        _apply(op, operands, col)
    f = operands[0]
    d = depth(f)
    if d > MAX_DEPTH:
        raise FormulaError("formula nested %d levels deep (at most %d)" % (d, MAX_DEPTH), 1)
    return f
