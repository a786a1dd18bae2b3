"""What planners accept and the ``pddl`` package refuses (docs/pddl.md,
"Action costs" and "Tolerated").  Every change replaces text by spaces or
inserts on the same line, so every line number stays right.

**Action costs.** The IPC optimal and satisficing tracks since 2008 write
their STRIPS domains with action costs: a ``(:functions (total-cost) ...)``
block, ``(increase (total-cost) N)`` effects (``N`` a number or a static
function of the parameters, ``(travel-slow ?f1 ?f2)``), ``(= (f ...) N)``
initial values and a ``(:metric minimize (total-cost))``.  A cost changes
which plan is best, never which states a run reaches; btmc checks
convergence, so it ignores costs.  The ``pddl`` package refuses some of these
files (elevators declares ``:action-costs`` and reads a cost function;
floortile uses ``total-cost`` without declaring the requirement), so the cost
constructs are blanked out before parsing, only when costs are the only
numeric constructs: a domain that still has ``increase``, ``decrease``,
``assign`` or a numeric comparison is left as it is, and gets the parser's
one-line error about numeric fluents.

**Equality without** ``:equality`` (IPC 2018 snake): ``:equality`` is added
to a ``:requirements`` list that lacks it when the domain uses ``(= ...)``.
"""

from __future__ import annotations

from .outline import TOKEN

_NUMERIC = {"increase", "decrease", "assign", "scale-up", "scale-down", "<", ">", "<=", ">="}
_COST_REQUIREMENTS = {":action-costs", ":numeric-fluents", ":fluents"}


def _lists(text: str):
    """Every parenthesised list as ``(start, end, head, items)``: character
    offsets (``end`` past the ')'), its first token and its direct items
    (tokens as strings, lists as their index in the output)."""
    out, stack = [], []
    for m in TOKEN.finditer(text):
        tok = m.group()
        if tok.startswith(";"):
            continue
        if tok == "(":
            stack.append([m.start(), []])
        elif tok == ")":
            if not stack:
                continue
            start, items = stack.pop()
            head = items[0] if items and isinstance(items[0], str) else ""
            out.append((start, m.end(), head, items))
            if stack:
                stack[-1][1].append(len(out) - 1)
        elif stack:
            stack[-1][1].append(tok)
    return out


def _blank(text: str, spans) -> str:
    chars = list(text)
    for start, end in spans:
        for i in range(start, end):
            if chars[i] != "\n":
                chars[i] = " "
    return "".join(chars)


def _is_cost_increase(lists, entry) -> bool:
    _, _, head, items = entry
    if head != "increase" or len(items) < 2 or not isinstance(items[1], int):
        return False
    target = lists[items[1]]
    return target[2] == "total-cost" and len(target[3]) == 1


def _covered(pos: int, spans) -> bool:
    return any(start <= pos < end for start, end in spans)


def without_costs(text: str) -> tuple[str, bool]:
    """``text`` (lower case) with its action-cost constructs blanked, and
    whether any were; unchanged when numeric constructs other than costs
    remain (module docstring)."""
    lists = _lists(text)
    spans = []
    for entry in lists:
        start, end, head, items = entry
        if head in (":functions", ":metric") or _is_cost_increase(lists, entry):
            spans.append((start, end))
        elif head == ":init":                     # (= (f ...) N): a numeric initial value
            for i in items:
                if isinstance(i, int) and lists[i][2] == "=" and any(isinstance(x, int) for x in lists[i][3][1:2]):
                    spans.append(lists[i][:2])
    if not spans:
        return text, False
    if any(e[2] in _NUMERIC and not _covered(e[0], spans) for e in lists):
        return text, False                        # real numeric fluents: the parser says so
    for start, end, head, items in lists:
        if head == ":requirements":
            for m in TOKEN.finditer(text, start, end):
                if m.group() in _COST_REQUIREMENTS:
                    spans.append((m.start(), m.end()))
    return _blank(text, spans), True


def cost_free_files(paths: list[str], directory: str) -> list[str]:
    """The files, or lower-case copies in ``directory`` with the costs blanked
    where :func:`without_costs` blanks any (for a planner that reads files)."""
    import os
    out = []
    for i, path in enumerate(paths):
        with open(path, encoding="utf-8", errors="replace") as fh:
            text, blanked = without_costs(fh.read().lower())
        if blanked:
            path = os.path.join(directory, "%d-%s" % (i, os.path.basename(path)))
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(text)
        out.append(path)
    return out


def lenient(text: str) -> str:
    """``text`` (lower case) with what this module tolerates made acceptable
    to the ``pddl`` package (module docstring)."""
    text, _ = without_costs(text)
    lists = _lists(text)
    inserts = []
    uses_equality = any(e[2] == "=" for e in lists)
    for start, end, head, items in lists:
        if head == ":requirements" and uses_equality and ":equality" not in items:
            inserts.append(start + len("(:requirements"))
    for pos in sorted(inserts, reverse=True):
        text = text[:pos] + " :equality" + text[pos:]
    return text
