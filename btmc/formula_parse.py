"""The formula parser (model-format.md, "Formulas"): a shunting-yard loop,
no recursion, with one-line errors that name the column and, for a common
slip (``=>``, ``and``, a misspelt id), what to write instead.

>>> from btmc.formula import to_text
>>> to_text(parse("a & (b | c) -> d"))
'a & (b | c) -> d'
"""

from __future__ import annotations

import re
from typing import Container

from .formula import (FALSE, IDENT, MAX_DEPTH, RESERVED, TRUE, And, Formula, FormulaError, Iff, Implies, Not,
                      Or, Var, abbreviate, id_problem)



_TOKEN = re.compile(r"\s*(?:(<->|->|[!&|()])|(\w+)|(\S))")
_BINARY = {"<->": (1, "left", Iff), "->": (2, "right", Implies),
           "|": (3, "left", Or), "&": (4, "left", And)}
_HINTS = {"=>": "write -> for implication", "==": "write <-> for equivalence",
          "<=>": "write <-> for equivalence", "<=": "write b -> a for a <= b",
          "~": "write ! for negation", "=": "write <-> for equivalence",
          "<": "the operators are -> and <->, written without spaces",
          ">": "the operators are -> and <->, written without spaces",
          "-": "the operators are -> and <->, written without spaces",
          "^": "for exclusive or write !(a <-> b)",
          "'": "quotes go around the whole formula in YAML, not inside it",
          '"': "quotes go around the whole formula in YAML, not inside it"}
_WORD_OPS = {"and": "&", "or": "|", "not": "!", "implies": "->", "iff": "<->", "xor": "!(a <-> b)"}


def _suggest(word: str, known) -> str:
    """``did you mean ...?`` among ``known`` when it can be listed."""
    from .suggest import did_you_mean
    try:
        return did_you_mean(word, iter(known))
    except TypeError:
        return ""


def _tokens(text: str):
    pos = 0
    while True:
        m = _TOKEN.match(text, pos)
        if m is None:
            return
        col = m.start(m.lastindex) + 1
        yield (m.group(m.lastindex), m.lastindex, col)
        pos = m.end()


def conj_raw(left: Formula, right: Formula, cls) -> Formula:
    """``left op right`` for op in {&, |}, flattening a left operand of the same
    operator (no constant folding: the parse keeps what the user wrote)."""
    args = left.children if isinstance(left, cls) else (left,)
    return cls(args + (right,))


class _Builder:
    """The operand stack of the shunting-yard parser, with the depth of every
    operand.  ``&`` and ``|`` chains grow one list in place (linear time for
    thousands of operands); :meth:`result` freezes them into tuples."""

    def __init__(self):
        self.operands: list[Formula] = []
        self.depths: list[int] = []
        self.growing: dict[int, Formula] = {}     # id -> And/Or whose children is still a list

    def push(self, f: Formula) -> None:
        self.operands.append(f)
        self.depths.append(1)

    def apply(self, op: str, col: int) -> None:
        if op == "!":
            arg, d = self.operands.pop(), self.depths.pop()
            self._put(Not(arg), d + 1, col)
            return
        right, dr = self.operands.pop(), self.depths.pop()
        left, dl = self.operands.pop(), self.depths.pop()
        cls = _BINARY[op][2]
        if cls is And or cls is Or:
            if isinstance(left, cls) and id(left) in self.growing:
                left.children.append(right)
                self._put(left, max(dl, dr + 1), col)
                return
            node = cls(())
            node.children = list(left.children if isinstance(left, cls) else (left,)) + [right]
            self.growing[id(node)] = node
            self._put(node, max(dl if isinstance(left, cls) else dl + 1, dr + 1), col)
        else:
            self._put(cls(left, right), max(dl, dr) + 1, col)

    def _put(self, f: Formula, d: int, col: int) -> None:
        if d > MAX_DEPTH:
            raise FormulaError("formula nested more than %d levels deep at column %d: split it "
                               "into smaller formulas (e.g. several constraints)" % (MAX_DEPTH, col), col)
        self.operands.append(f)
        self.depths.append(d)

    def result(self) -> Formula:
        for node in self.growing.values():
            node.children = tuple(node.children)
        self.growing.clear()
        return self.operands[0]


def parse(text: str, known: Container[str] | None = None) -> Formula:
    """Parse ``text``; when ``known`` is given every identifier must be in it.

    Raises :class:`FormulaError` with a 1-based column (between 1 and
    ``len(text) + 1``; the message names it too).  Nesting deeper than
    :data:`MAX_DEPTH` (parentheses, ``!``, chains of ``->`` or ``<->``) is an
    error; long ``&`` / ``|`` chains are not nesting and parse in linear time.
    """
    if not isinstance(text, str):
        raise FormulaError("a formula must be a string, got %s" % type(text).__name__, 1)
    out = _Builder()
    ops: list[tuple[str, int]] = []        # (operator or "(", column)
    expect_operand = True
    for tok, group, col in _tokens(text):
        if group == 3:
            hint = next((_HINTS[op] for op in (text[col - 1:col + 2], text[col - 1:col + 1], tok)
                         if op in _HINTS), None)
            raise FormulaError("unexpected character %r at column %d%s"
                               % (tok, col, " (%s)" % hint if hint else ""), col)
        if expect_operand:
            if group == 2:
                if tok in RESERVED:
                    out.push(TRUE if tok == "true" else FALSE)
                elif not IDENT.match(tok):
                    raise FormulaError("%s at column %d is not a condition id (%s)"
                                       % (abbreviate(tok, 40), col, id_problem(tok)), col)
                elif known is not None and tok not in known:
                    hint = _WORD_OPS.get(tok)
                    raise FormulaError("unknown condition %r at column %d (%s)" % (
                        tok, col, "write %s instead" % hint if hint
                        else _suggest(tok, known) or "declare it under conditions"), col)
                else:
                    out.push(Var(tok))
                expect_operand = False
            elif tok in ("!", "("):
                if len(ops) >= MAX_DEPTH:
                    raise FormulaError("formula nested more than %d levels deep at column %d: "
                                       "split it into smaller formulas (e.g. several constraints)"
                                       % (MAX_DEPTH, col), col)
                ops.append((tok, col))
            else:
                raise FormulaError("expected a condition, true, false, '!' or '(' at column %d, "
                                   "got %r%s" % (col, tok, " (an operator needs an operand on each "
                                                 "side)" if tok in _BINARY or tok == ")" else ""), col)
            continue
        if tok in _BINARY:
            prec, assoc, _ = _BINARY[tok]
            while ops and ops[-1][0] != "(":
                top = ops[-1][0]
                top_prec = 5 if top == "!" else _BINARY[top][0]
                if top_prec > prec or (top_prec == prec and assoc == "left"):
                    op, ocol = ops.pop()
                    out.apply(op, ocol)
                else:
                    break
            if len(ops) >= MAX_DEPTH:
                raise FormulaError("formula nested more than %d levels deep at column %d: split "
                                   "it into smaller formulas (e.g. several constraints)"
                                   % (MAX_DEPTH, col), col)
            ops.append((tok, col))
            expect_operand = True
        elif tok == ")":
            while ops and ops[-1][0] != "(":
                op, ocol = ops.pop()
                out.apply(op, ocol)
            if not ops:
                raise FormulaError("unbalanced ')' at column %d (no '(' before it)" % col, col)
            ops.pop()
        elif group == 2:
            hint = _WORD_OPS.get(tok)
            raise FormulaError("expected an operator or ')' at column %d, got %r%s" % (
                col, tok, " (write %s for %s)" % (hint, tok) if hint else
                " (conditions are joined by & | -> <->)"), col)
        else:
            raise FormulaError("expected an operator or ')' at column %d, got %r" % (col, tok), col)
    end = len(text.rstrip()) + 1
    if expect_operand:
        if not text.strip():
            raise FormulaError("empty formula at column 1: write true for a formula that "
                               "always holds", 1)
        raise FormulaError("formula ends at column %d where a condition is expected" % end, end)
    while ops:
        op, col = ops.pop()
        if op == "(":
            raise FormulaError("'(' at column %d is never closed" % col, col)
        out.apply(op, col)
    return out.result()
