"""Boolean formulas over conditions (model-format.md, "Formulas").

Grammar: identifiers, ``true``, ``false``, ``!``, ``&``, ``|``, ``->``, ``<->`` and
parentheses; precedence ``!`` > ``&`` > ``|`` > ``->`` > ``<->``; ``->`` is
right-associative, ``&``, ``|`` and ``<->`` associate to the left.

A formula is a small immutable AST (:class:`Const`, :class:`Var`, :class:`Not`,
:class:`And`, :class:`Or`, :class:`Implies`, :class:`Iff`).  Every walker over it
(:func:`fold`) is iterative, so a formula with thousands of operators or deep
nesting never hits Python's recursion limit; the parser
(:mod:`btmc.formula_parse`) is a shunting-yard loop for the same reason.

>>> from btmc.formula_parse import parse
>>> f = parse("a & !b -> c | d")
>>> to_text(f)
'a & !b -> c | d'
>>> evaluate(f, {"a": True, "b": False, "c": False, "d": True})
True
"""

from __future__ import annotations

import re
from typing import Callable, Iterable, Mapping, NamedTuple

from .errors import EXIT_INPUT, BtmcError

IDENT = re.compile(r"[a-z_][a-z0-9_]*\Z")
RESERVED = frozenset({"true", "false"})
MAX_DEPTH = 5000          # nesting beyond this is an input error (documented in docs/model-format.md)


class FormulaError(BtmcError, ValueError):
    """A malformed formula; ``column`` is 1-based within the formula text."""

    exit_status = EXIT_INPUT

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


def id_problem(text: str) -> str | None:
    """Why ``text`` is not a valid condition id (``None`` when it is one)."""
    if IDENT.match(text):
        if text in RESERVED:
            return "true and false are constants, not condition ids"
        return None
    if not text:
        return "an id must not be empty"
    if text[0].isdigit():
        return "an id must not start with a digit"
    bad = next(ch for ch in text if not (ch == "_" or "a" <= ch <= "z" or "0" <= ch <= "9"))
    if "A" <= bad <= "Z":
        return "ids are lower case, found %r" % bad
    if bad.isspace():
        return "an id is one word, found whitespace"
    return "ids use only a-z, 0-9 and _, found %r" % bad


def parse_literal(text: str) -> Lit:
    """``id`` or ``!id`` (``! id`` is accepted too); raises :class:`FormulaError` otherwise."""
    if not isinstance(text, str):
        raise FormulaError("a literal must be a string, got %s" % type(text).__name__, 1)
    negated = text.startswith("!")
    body = text[1:].strip() if negated else text
    problem = id_problem(body)
    if problem is None:
        return Lit(body, not negated)
    if not text:
        raise FormulaError("empty literal: write a condition id, or '!id' for its negation", 1)
    if negated and body.startswith("!"):
        problem = "no double negation: write the id itself"
    elif any(op in body for op in ("&", "|", "->", "(", ")")) or (not negated and "!" in body):
        problem = "write one condition id or '!id' here, not a formula"
    raise FormulaError("%s is not a literal (%s)" % (abbreviate(text), problem), 1)


def abbreviate(text: str, limit: int = 60) -> str:
    """``text`` quoted, cut at ``limit`` characters (for one-line errors)."""
    return repr(text if len(text) <= limit else text[:limit] + "...")


# ---------------------------------------------------------------------------
# Walkers
# ---------------------------------------------------------------------------

def fold(f: Formula, combine: Callable[[Formula, list], object], memo: dict | None = None) -> object:
    """Bottom-up evaluation of ``combine(node, child_results)`` over the DAG of
    ``f``, each distinct node once, without recursion.  ``memo`` (node id ->
    result) may be shared between calls over formulas that stay alive, so
    sub-formulas they share are evaluated once."""
    memo = {} if memo is None else memo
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


CLOSURE_DEPTH = 100       # deeper formulas are evaluated by a loop, not nested closures


def compile_python(f: Formula, var: Callable[[str], Callable]) -> Callable:
    """``f`` as a Python closure ``g(arg) -> bool``; ``var(name)`` gives the
    closure of a variable (e.g. a bit test on an integer state).

    Shallow formulas become nested closures (fast); formulas deeper than
    :data:`CLOSURE_DEPTH` become a loop over their nodes in postorder, so
    that evaluating them never hits Python's recursion limit."""
    if depth(f) > CLOSURE_DEPTH:
        return _compile_flat(f, var)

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


def _compile_flat(f: Formula, var: Callable[[str], Callable]) -> Callable:
    """``f`` as a postorder program ``[(kind, payload)]`` run by one loop."""
    order: list[Formula] = []
    fold(f, lambda node, kids: order.append(node))      # each distinct node once, children first
    slot = {id(node): i for i, node in enumerate(order)}
    program = []
    for node in order:
        kids = [slot[id(c)] for c in node.children]
        if isinstance(node, Const):
            program.append((0, node.value))
        elif isinstance(node, Var):
            program.append((1, var(node.name)))
        else:
            program.append((_FLAT_KIND[type(node)], kids))

    def run(s):
        values = [False] * len(program)
        for i, (kind, x) in enumerate(program):
            if kind == 0:
                values[i] = x
            elif kind == 1:
                values[i] = bool(x(s))
            elif kind == 2:
                values[i] = not values[x[0]]
            elif kind == 3:
                values[i] = all(values[j] for j in x)
            elif kind == 4:
                values[i] = any(values[j] for j in x)
            elif kind == 5:
                values[i] = (not values[x[0]]) or values[x[1]]
            else:
                values[i] = values[x[0]] == values[x[1]]
        return values[-1]
    return run


_FLAT_KIND = {Not: 2, And: 3, Or: 4, Implies: 5, Iff: 6}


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
        if not kids:                       # And([]) / Or([]) built by hand
            return ("true" if isinstance(node, And) else "false"), 9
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
