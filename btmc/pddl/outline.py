"""Where things are in a PDDL file: the order and lines the ``pddl`` package drops.

The ``pddl`` package parses a file into frozensets (``Domain.actions``,
``Domain.predicates``, ``Problem.objects``, ``Problem.init``), so the file
order of operators, predicates and objects, which the import uses as the
achievers' priority (docs/pddl.md), and every line number are lost.  This
module recovers them with a lexical scan of the same text: comments are
dropped, parentheses are matched, and the ``(:action NAME``,
``(:predicates (NAME ...``, ``(:constants ...)`` / ``(:objects ...)`` and other
``(:section`` openings are located.  All meaning still comes from the
``pddl`` package; the scan runs only on text it has accepted.

PDDL is case-insensitive and the ``pddl`` package is not, so btmc parses the
text in lower case (:func:`btmc.pddl.parse.parse_text`); the outline of the
text as written keeps each name's spelling (``Outline.spelling``) for labels.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

TOKEN = re.compile(r";[^\n]*|[()]|[^\s();]+")       # a comment, a parenthesis or a word


@dataclass
class _List:
    """A parenthesised list: its opening line and its items (tokens or lists)."""

    line: int
    items: list = field(default_factory=list)

    def head(self) -> str:
        """The first item, lower case, when it is a token ('' otherwise)."""
        first = self.items[0] if self.items else None
        return first[0].lower() if isinstance(first, tuple) else ""


@dataclass
class Outline:
    """Order and lines of the named parts of one PDDL file (names lower case)."""

    actions: list[tuple[str, int]] = field(default_factory=list)
    predicates: list[tuple[str, int]] = field(default_factory=list)
    names: list[tuple[str, int]] = field(default_factory=list)   # :constants or :objects
    sections: dict[str, int] = field(default_factory=dict)      # ':goal' -> line, ...
    spelling: dict[str, str] = field(default_factory=dict)      # lower-case name -> as written
    facts: dict[tuple, int] = field(default_factory=dict)       # (pred, args) of :init -> line

    def line_of_action(self, name: str) -> int:
        return dict(self.actions).get(name.lower(), self.sections.get(":action", 1))

    def line_of_predicate(self, name: str) -> int:
        return dict(self.predicates).get(name.lower(), self.sections.get(":predicates", 1))

    def line(self, section: str) -> int:
        return self.sections.get(section, 1)


def tokens(text: str) -> list[tuple[str, int]]:
    """``(token, line)`` pairs; comments dropped."""
    out, line, pos = [], 1, 0
    for m in TOKEN.finditer(text):
        line += text.count("\n", pos, m.start())
        pos = m.start()
        tok = m.group()
        if not tok.startswith(";"):
            out.append((tok, line))
    return out


def nest(toks: list[tuple[str, int]]) -> list:
    """The top-level items of the token list, parentheses turned into :class:`_List`
    (iterative; unbalanced text is tolerated: missing ')' close at the end)."""
    top: list = []
    stack: list[list] = [top]
    for tok, line in toks:
        if tok == "(":
            lst = _List(line)
            stack[-1].append(lst)
            stack.append(lst.items)
        elif tok == ")":
            if len(stack) > 1:
                stack.pop()
        else:
            stack[-1].append((tok, line))
    return top


def typed_names(items: list, keep_case: bool = False) -> list[tuple[str, int]]:
    """Names of a typed list ``a b - t c - (either u v)``, in order, without the types
    (lower case unless ``keep_case``)."""
    out, skip = [], False
    for item in items:
        if skip:
            skip = False
            continue
        if isinstance(item, tuple):
            if item[0] == "-":
                skip = True
            else:
                out.append((item[0] if keep_case else item[0].lower(), item[1]))
    return out


def outline(text: str) -> Outline:
    """Scan a domain or problem file (see the module docstring)."""
    result = Outline()
    for item in nest(tokens(text)):
        if isinstance(item, _List) and item.head() == "define":
            _sections(item, result)
            break
    return result


def _sections(define: _List, result: Outline) -> None:
    for part in define.items[1:]:
        if not isinstance(part, _List):
            continue
        head = part.head()
        if head in ("domain", "problem"):
            result.sections.setdefault("(" + head, part.line)
        if not head.startswith(":"):
            continue
        result.sections.setdefault(head, part.line)
        rest = part.items[1:]
        if head == ":action" and rest and isinstance(rest[0], tuple):
            result.actions.append((rest[0][0].lower(), part.line))
            result.spelling.setdefault(rest[0][0].lower(), rest[0][0])
        elif head == ":predicates":
            for pred in rest:
                if isinstance(pred, _List) and pred.head():
                    result.predicates.append((pred.head(), pred.line))
                    result.spelling.setdefault(pred.head(), pred.items[0][0])
        elif head == ":init":
            for fact in rest:
                if isinstance(fact, _List) and all(isinstance(t, tuple) for t in fact.items):
                    words = tuple(t[0].lower() for t in fact.items)
                    if words:
                        result.facts.setdefault((words[0], words[1:]), fact.line)
        elif head in (":constants", ":objects"):
            names = typed_names(rest, keep_case=True)
            result.names.extend((name.lower(), line) for name, line in names)
            for name, _ in names:
                result.spelling.setdefault(name.lower(), name)
