"""Mutex side files: the domain constraints ``D`` of an imported PDDL model.

PDDL has no state constraints, and the import adds none by itself.  A user who
knows invariants of the domain declares them in a YAML side file
(docs/pddl.md, "Mutex files")::

    constraints:
      - "(holding ?x) -> !(handempty)"
      - "!((holding ?x) & (holding ?y))"
      - "handempty | holding_a | holding_b"

Each entry is a btmc formula (model-format.md syntax) whose atoms are ground
condition ids (``holding_a``) or PDDL atoms in parentheses, lifted
(``(on ?x ?y)``) or ground (``(on a b)``).  A lifted entry stands for all its
groundings: its variables range over the objects whose types fit every
argument position where the variable occurs, and **distinct variables bind
distinct objects** (so ``!((holding ?x) & (holding ?y))`` says "at most one
block is held", and ``!(on ?x ?x)`` needs one variable).  Bindings are
enumerated with the variables in order of first appearance, objects in the
import's object order; a grounding equal to an earlier one (up to operand
order, double negation and contraposition: :func:`canonical`) is kept once.  Every grounding must hold in the problem's
initial state, otherwise the file is rejected (a constraint removes states
from the model, so an unsound one would hide behaviours).
"""

from __future__ import annotations

import itertools
import re

import yaml

from ..errors import InputError
from ..formula import (And, Const, FormulaError, Iff, Implies, Not, Or, Var, evaluate, fold, to_text,
                       variables)
from ..formula_parse import parse
from ..model import Constraint
from .parse import one_line as _one_line, read_text

MAX_GROUND_CONSTRAINTS = 1_000_000
_NAME = r"[A-Za-z][-_A-Za-z0-9]*"
_ATOM = re.compile(r"\(\s*(%s)((?:\s+\??%s)*)\s*\)" % (_NAME, _NAME))


def ground_mutexes(path: str, ctx, init: tuple[str, ...]):
    """``(constraints, {constraint index: source entry}, number of entries)``.

    ``ctx`` (:class:`btmc.pddl.ground.AtomTable`) maps ground atoms to condition
    ids, or to ``true`` / ``false`` for atoms compiled away; a grounding that is
    then a constant ``true`` adds nothing and is left out."""
    entries = _entries(path)
    state = {c: c in set(init) for c in ctx.conditions}
    out: list[Constraint] = []
    sources: dict[int, str] = {}
    seen: set = set()
    for text, line in entries:
        for formula in _groundings(text, line, path, ctx):
            key = canonical(formula)
            if key in seen:
                continue
            seen.add(key)
            if not variables(formula) and evaluate(formula, {}):
                continue                           # about atoms compiled away: always true
            ground_text = to_text(formula)
            if not evaluate(formula, state):
                raise InputError(path, line, "constraints", "the initial state of the problem "
                                 "violates %s (grounded as %s): a constraint must hold in every "
                                 "state" % (_one_line(text, 80), _one_line(ground_text, 120)))
            sources[len(out)] = text
            out.append(Constraint(ground_text, formula, line))
            if len(out) > MAX_GROUND_CONSTRAINTS:
                raise InputError(path, line, "constraints", "more than %d ground constraints"
                                 % MAX_GROUND_CONSTRAINTS)
    return tuple(out), sources, len(entries)


def _entries(path: str) -> list[tuple[str, int]]:
    """``[(formula text, line)]`` of the file's ``constraints`` list."""
    text = read_text(path)
    try:
        root = yaml.compose(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise InputError(path, mark.line + 1 if mark else 1, "<file>", "not valid YAML: %s"
                         % (getattr(exc, "problem", None) or "syntax error")) from None
    if not isinstance(root, yaml.MappingNode):
        raise InputError(path, 1, "<file>", "a mutex file is a mapping with the key constraints")
    entries: list[tuple[str, int]] = []
    keys = set()
    for knode, vnode in root.value:
        key = getattr(knode, "value", "")
        if key != "constraints":
            raise InputError(path, knode.start_mark.line + 1, str(key),
                             "unknown key (a mutex file has only: constraints)")
        if key in keys:
            raise InputError(path, knode.start_mark.line + 1, key, "duplicate key")
        keys.add(key)
        if isinstance(vnode, yaml.ScalarNode) and vnode.tag.endswith(":null"):
            continue
        if not isinstance(vnode, yaml.SequenceNode):
            raise InputError(path, vnode.start_mark.line + 1, key, "must be a list of formulas")
        for item in vnode.value:
            if not isinstance(item, yaml.ScalarNode) or item.tag.endswith((":null", ":int",
                                                                          ":bool", ":float")):
                raise InputError(path, item.start_mark.line + 1, key,
                                 "each entry must be a formula (a string)")
            raw = item.value if not (item.tag.startswith("!") and not item.tag.startswith("!!")) \
                else item.tag + (" " + item.value if item.value else "")
            entries.append((raw.strip(), item.start_mark.line + 1))
    if "constraints" not in keys:
        raise InputError(path, 1, "constraints", "required key missing")
    return entries


def _groundings(text: str, line: int, path: str, ctx):
    """The ground formulas of one entry (see the module docstring)."""
    atoms = []                                     # (match, pred or None, args)
    for m in _ATOM.finditer(text):
        pred, args = m.group(1).lower(), tuple(a.lower() for a in m.group(2).split())
        if pred not in ctx.pred_params:
            if not args and m.group(1) in ctx.conditions:
                atoms.append((m, None, args))      # '(holding_a)': parentheses around an id
                continue
            raise InputError(path, line, "constraints", "%s: unknown predicate %r"
                             % (_one_line(text, 80), m.group(1)))
        if len(args) != len(ctx.pred_params[pred]):
            raise InputError(path, line, "constraints", "%s: %s takes %d arguments, got %d"
                             % (_one_line(text, 80), pred, len(ctx.pred_params[pred]), len(args)))
        atoms.append((m, pred, args))
    variables = _variables(atoms, ctx)
    names = list(variables)
    count = 0
    for combo in itertools.product(*(variables[v] for v in names)):
        if len({o.key for o in combo}) != len(combo):
            continue                               # distinct variables, distinct objects
        env = dict(zip(names, (o.key for o in combo)))
        ground_text = _substitute(text, atoms, env, ctx, path, line)
        try:
            formula = parse(ground_text, ctx.conditions)
        except FormulaError as exc:
            raise InputError(path, line, "constraints", "malformed formula %s: %s"
                             % (_one_line(text, 80), exc.message)) from None
        count += 1
        if count > MAX_GROUND_CONSTRAINTS:
            raise InputError(path, line, "constraints", "more than %d groundings"
                             % MAX_GROUND_CONSTRAINTS)
        yield formula


def _variables(atoms, ctx) -> dict[str, list]:
    """Variable -> candidate objects, in order of first appearance."""
    out: dict[str, list] = {}
    for _, pred, args in atoms:
        if pred is None:
            continue
        for arg, tags in zip(args, ctx.pred_params[pred]):
            if arg.startswith("?"):
                fits = [o for o in ctx.objects if ctx.compatible(o, tags)]
                out[arg] = [o for o in out[arg] if o in fits] if arg in out else fits
    return out


def _substitute(text, atoms, env, ctx, path, line) -> str:
    parts, pos = [], 0
    for m, pred, args in atoms:
        parts.append(text[pos:m.start()])
        if pred is None:
            parts.append(m.group(1))
        else:
            ground_args = tuple(env.get(a, a) for a in args)
            parts.append(ctx.atom_id(pred, ground_args, path, line, "constraints"))
        pos = m.end()
    parts.append(text[pos:])
    return " ".join("".join(parts).split())


def canonical(formula):
    """A key equal for formulas equal up to the order of ``&``, ``|``, ``<->``
    operands, double negation, and ``a -> b`` read as ``!a | b`` (so a pattern
    and its contrapositive grounding, ``on_a_b -> !on_b_a`` and
    ``on_b_a -> !on_a_b``, are kept once)."""
    def neg(key):
        return key[1] if isinstance(key, tuple) and key[0] == "!" else ("!", key)

    def combine(node, kids):
        if isinstance(node, Const):
            return node.value
        if isinstance(node, Var):
            return node.name
        if isinstance(node, Not):
            return neg(kids[0])
        if isinstance(node, Implies):
            return ("Or", frozenset((neg(kids[0]), kids[1])))
        if isinstance(node, (And, Or, Iff)):
            return (type(node).__name__, frozenset(kids))
        return (type(node).__name__, tuple(kids))
    return fold(formula, combine)


def contradicts(pre, constraints) -> bool:
    """Whether the conjunction of the literals ``pre`` is false in every state
    satisfying ``constraints``, as far as three-valued (Kleene) evaluation of each
    constraint under ``pre`` alone shows.  Sound, not complete."""
    value: dict[str, bool] = {}
    for lit in pre:
        if value.setdefault(lit.cond, lit.positive) != lit.positive:
            return True

    def combine(node, kids):
        if isinstance(node, Const):
            return node.value
        if isinstance(node, Var):
            return value.get(node.name)
        if isinstance(node, Not):
            return None if kids[0] is None else not kids[0]
        if isinstance(node, And):
            return False if False in kids else (None if None in kids else True)
        if isinstance(node, Or):
            return True if True in kids else (None if None in kids else False)
        if isinstance(node, Implies):
            a, b = kids
            return True if a is False or b is True else (None if None in (a, b) else False)
        if isinstance(node, Iff):
            return None if None in kids else kids[0] == kids[1]
        return None
    return any(fold(c.formula, combine) is False for c in constraints)
