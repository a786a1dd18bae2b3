"""Parse a PDDL domain and problem and ground them into a btmc model (docs/pddl.md).

The mapping (each rule is documented, with examples, in docs/pddl.md):

- Objects: the domain's ``:constants`` then the problem's ``:objects``, each in
  file order.  This order is the order of every enumeration below.
- Conditions: every ground atom of every predicate of ``:predicates``
  (predicates in file order, argument tuples over the type-compatible objects
  in lexicographic object order, the first argument varying slowest).
  ``(on a b)`` gets the id ``on_a_b`` (:func:`sanitize`) and the label
  ``(on a b)``; two atoms with the same id are an input error.
- Actions: naive grounding: operators in domain file order, then every tuple
  of type-compatible objects for the parameters, in the same lexicographic
  order (repeated objects included: ``(stack a a)`` is an action).  This order
  is the achievers' priority (first = highest).  Equality literals
  (``(= ?x ?y)``, ``(not (= ?x ?y))``) are decided while grounding: a ground
  action whose equality is false is dropped, a true one leaves ``pre``.
- ``pre``: the precondition literals (positive and negative) in PDDL order;
  ``post``: the add effects in PDDL order; ``effects``: the delete effects as
  negative literals, in PDDL order, except a delete that is also an add of the
  same action (PDDL applies deletes before adds: the add wins, the delete is
  dropped).  Duplicates are dropped after their first occurrence.
  ``changes`` is empty, ``duration`` 1 (or ``duration=`` / ``--duration``).
- Options (:class:`Options`): ``distinct`` keeps only bindings where distinct
  parameters take distinct objects; ``prune`` drops ground actions whose
  precondition provably contradicts itself or the declared constraints.
- Goals: the literals of ``(:goal (and ...))`` (or a single literal) in order.
- The initial state is not part of the model: it is kept in
  :attr:`PddlInfo.init` and written into the description (``init: ...``).
- Constraints: none, unless a mutex file is given (:mod:`btmc.pddl.mutex`).

Anything outside STRIPS with negative preconditions, typing and equality
(``or``, ``forall``, ``when``, numeric fluents, derived predicates, ...) is an
input error naming the operator's line, except ``(increase (total-cost) N)``
effects and numeric ``(= (f) N)`` initial values, which are ignored.
"""

from __future__ import annotations

import hashlib
import itertools
import math
import os
import re
import sys
import time
from dataclasses import dataclass, field

from ..errors import InputError
from ..formula import IDENT, RESERVED, Lit
from ..model import Action, Model
from .outline import Outline, outline

MAX_FILE_BYTES = 16 * 1024 * 1024
MAX_GROUND_ACTIONS = 1_000_000
MAX_CONDITIONS = 1_000_000
INSTALL_HINT = "pip install 'btmc[pddl]'"


class MissingDependency(InputError):
    """The optional ``pddl`` package is not installed (exit 2, one line)."""

    def __init__(self, detail: str):
        super().__init__("<pddl>", 0, "<pddl>", detail)

    def __str__(self) -> str:
        return ("btmc: importing PDDL needs the optional 'pddl' package (%s): %s"
                % (self.message, INSTALL_HINT))


@dataclass(frozen=True)
class Obj:
    """A PDDL object or constant: lower-case key, spelling as written, type."""

    key: str
    text: str
    type: str | None


@dataclass
class PddlInfo:
    """What the import knows beyond the model: sources, initial state, counts."""

    domain_name: str
    problem_name: str
    domain_path: str
    problem_path: str
    mutex_path: str | None
    objects: tuple[str, ...]
    init: tuple[str, ...]                          # condition ids true initially, condition order
    ground_counts: dict[str, int] = field(default_factory=dict)   # operator -> ground actions
    dropped_by_equality: int = 0
    mutex_patterns: int = 0
    constraint_sources: dict[int, str] = field(default_factory=dict)  # constraint index -> pattern
    options: "Options | None" = None
    impossible: tuple[str, ...] = ()              # ids dropped by Options.prune
    seconds: dict[str, float] = field(default_factory=dict)       # parse, ground, mutex


@dataclass
class Grounding:
    """The result of :func:`ground`: the model and its :class:`PddlInfo`."""

    model: Model
    info: PddlInfo


# ---------------------------------------------------------------------------
# Identifiers
# ---------------------------------------------------------------------------

_BAD = re.compile(r"[^a-z0-9_]")


def sanitize(*parts: str) -> str:
    """``('on', 'a', 'b')`` -> ``on_a_b``: parts joined by ``_``, lower case, every
    character outside ``[a-z0-9_]`` replaced by ``_``, a leading digit prefixed
    by ``_``.  (PDDL names start with a letter, so the prefix never happens for
    them; it keeps the function total.)"""
    text = _BAD.sub("_", "_".join(parts).lower())
    return "_" + text if not text or text[0].isdigit() else text


# ---------------------------------------------------------------------------
# Reading and parsing
# ---------------------------------------------------------------------------

def read_text(path: str) -> str:
    """The file's text (UTF-8); unreadable, huge or non-UTF-8 files are input errors."""
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise InputError(path, 1, "<file>", "cannot read the file: %s"
                         % (exc.strerror or exc)) from None
    if len(data) > MAX_FILE_BYTES:
        raise InputError(path, 1, "<file>", "file larger than %d MB" % (MAX_FILE_BYTES >> 20))
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise InputError(path, line, "<file>", "not UTF-8 text (byte %d)" % exc.start) from None


def _parsers():
    """The ``pddl`` package's parser classes, imported on first use."""
    try:
        from pddl.parser.domain import DomainParser
        from pddl.parser.problem import ProblemParser
    except ImportError as exc:
        raise MissingDependency(str(exc).splitlines()[0] if str(exc) else "not installed") from None
    return DomainParser, ProblemParser


def parse_text(kind: str, path: str, text: str):
    """Parse ``text`` as a ``'domain'`` or ``'problem'``; every failure of the
    ``pddl`` package becomes one :class:`InputError` line."""
    domain_parser, problem_parser = _parsers()
    parser_cls = domain_parser if kind == "domain" else problem_parser
    had_limit = hasattr(sys, "tracebacklimit")
    old_limit = getattr(sys, "tracebacklimit", None)
    try:
        return parser_cls()(text)
    except RecursionError:
        raise InputError(path, 1, "<file>", "not valid PDDL: nested too deeply") from None
    except (MemoryError, KeyboardInterrupt):
        raise
    except Exception as exc:                       # lark and pddl raise many kinds
        line, message = _describe(exc, text)
        raise InputError(path, line, "<file>", "not a valid PDDL %s: %s" % (kind, message)) from None
    finally:                                       # pddl sets sys.tracebacklimit = 0 and may leave it
        if had_limit:
            sys.tracebacklimit = old_limit
        elif hasattr(sys, "tracebacklimit"):
            del sys.tracebacklimit


def _describe(exc: Exception, text: str) -> tuple[int, str]:
    """A line and a one-line message for an exception of lark or pddl."""
    orig = getattr(exc, "orig_exc", None)          # lark.exceptions.VisitError
    if orig is not None:
        exc = orig
    line = getattr(exc, "line", None)
    kind = type(exc).__name__
    if kind == "UnexpectedCharacters":
        col = getattr(exc, "column", 0)
        message = "unexpected character %r at column %s" % (getattr(exc, "char", "?"), col)
    elif kind == "UnexpectedEOF" or (kind == "UnexpectedToken" and
                                     getattr(getattr(exc, "token", None), "type", "") == "$END"):
        line = text.count("\n") + 1
        message = "unexpected end of file (a ')' missing?)"
    elif getattr(exc, "requirement", None) is not None:
        req = str(getattr(exc.requirement, "value", exc.requirement)).lstrip(":")
        line, construct = _find_construct(req, text)
        message = ("%s needs the requirement :%s, which the file does not declare (and btmc "
                   "imports only STRIPS with negative preconditions, typing and equality; "
                   "docs/pddl.md)" % (construct, req))
    elif kind == "UnexpectedToken":
        tok = exc.token
        expected = sorted(getattr(exc, "expected", ()) or ())
        shown = ", ".join(expected[:6]) + (", ..." if len(expected) > 6 else "")
        message = "unexpected %r at column %s%s" % (str(tok), getattr(exc, "column", "?"),
                                                  " (expected %s)" % shown if shown else "")
    else:
        first = (str(exc).strip().splitlines() or [kind])[0]
        message = first if first else kind
        line = line or _guess_line(first, text)
    if not isinstance(line, int) or line < 1:
        line = 1
    return line, _one_line(message)


_REQUIREMENT_KEYWORDS = {
    "disjunctive-preconditions": ("or", "imply"), "universal-preconditions": ("forall",),
    "existential-preconditions": ("exists",), "quantified-preconditions": ("forall", "exists"),
    "conditional-effects": ("when",), "non-deterministic": ("oneof",), "equality": ("=",),
    "numeric-fluents": ("increase", "decrease", "assign", "<", ">", "<=", ">="),
    "typing": ("-",),
}


def _find_construct(req: str, text: str) -> tuple[int, str]:
    """The first line using a construct that needs requirement ``req``."""
    from .outline import tokens
    words = _REQUIREMENT_KEYWORDS.get(req, ())
    toks = tokens(text)
    for (tok, line), (nxt, _) in zip(toks, toks[1:]):
        if tok == "(" and nxt.lower() in words:
            return line, "(%s ...)" % nxt.lower()
        if words == ("-",) and tok == "-":
            return line, "a typed list (-)"
    return 1, "a construct"


def _guess_line(message: str, text: str) -> int:
    """Best effort: the first line of ``text`` holding a name quoted in ``message``."""
    for quoted in re.findall(r"'([^'\s]+)'", message):
        m = re.search(r"(?<![-\w?])%s(?![-\w])" % re.escape(quoted), text, re.IGNORECASE)
        if m:
            return text.count("\n", 0, m.start()) + 1
    return 1


def _one_line(message: str, limit: int = 300) -> str:
    message = " ".join(message.split())
    return message if len(message) <= limit else message[:limit] + "..."


# ---------------------------------------------------------------------------
# Lifted structure
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class _Atom:
    """A lifted literal: predicate (lower), terms (('var'|'const', key)), sign.
    ``pred == '='`` for equality."""

    pred: str
    terms: tuple[tuple[str, str], ...]
    positive: bool


class _Context:
    """Everything grounding needs from the parsed domain and problem."""

    def __init__(self, domain, problem, dpath, ppath, dout: Outline, pout: Outline):
        self.domain, self.problem = domain, problem
        self.dpath, self.ppath, self.dout, self.pout = dpath, ppath, dout, pout
        self.parent = {str(k).lower(): (str(v).lower() if v else None)
                       for k, v in dict(domain.types).items()}
        self.objects = self._objects()
        self.by_key = {o.key: o for o in self.objects}
        self.pred_params: dict[str, tuple[frozenset, ...]] = {}
        self.pred_text: dict[str, str] = {}
        self.atoms: dict[tuple[str, tuple[str, ...]], str] = {}   # (pred, args) -> condition id
        self.conditions: dict[str, str] = {}                     # id -> label

    # -- objects and types ------------------------------------------------
    def _objects(self) -> list[Obj]:
        constants = _ordered(self.domain.constants, self.dout.names)
        objects = _ordered(self.problem.objects, self.pout.names)
        out: dict[str, Obj] = {}
        for path, out_line, terms in ((self.dpath, self.dout, constants),
                                      (self.ppath, self.pout, objects)):
            for term in terms:
                tag = term.type_tag
                obj = Obj(str(term.name).lower(), str(term.name), str(tag).lower() if tag else None)
                prev = out.get(obj.key)
                if prev is not None and prev.type != obj.type:
                    line = dict(out_line.names).get(obj.key, out_line.line(":objects"))
                    raise InputError(path, line, ":objects", "object %r declared twice with "
                                     "different types (%s, %s)" % (obj.text, prev.type, obj.type))
                out.setdefault(obj.key, obj)
        return list(out.values())

    def compatible(self, obj: Obj, tags: frozenset) -> bool:
        """Whether ``obj`` may bind a term typed ``tags`` (empty = any object)."""
        if not tags or "object" in tags:
            return True
        t, seen = obj.type, set()
        while t is not None and t not in seen:
            if t in tags:
                return True
            seen.add(t)
            t = self.parent.get(t)
        return False

    def candidates(self, tags: frozenset) -> list[Obj]:
        return [o for o in self.objects if self.compatible(o, tags)]

    # -- ground atoms -----------------------------------------------------
    def declare_atoms(self) -> None:
        """Every ground atom of every predicate, in the documented order."""
        preds = _ordered(self.domain.predicates, self.dout.predicates)
        for pred in preds:
            key = str(pred.name).lower()
            tags = tuple(frozenset(str(t).lower() for t in term.type_tags) for term in pred.terms)
            self.pred_params[key] = tags
            self.pred_text[key] = str(pred.name)
            cands = [self.candidates(t) for t in tags]
            if len(self.conditions) + math.prod(len(c) for c in cands) > MAX_CONDITIONS:
                raise InputError(self.dpath, self.dout.line_of_predicate(key), ":predicates",
                                 "grounding gives more than %s conditions" % format(MAX_CONDITIONS, ","))
            for args in itertools.product(*cands):
                self._declare(key, args)

    def _declare(self, pred: str, args: tuple[Obj, ...]) -> None:
        cid = sanitize(pred, *(o.key for o in args))
        label = "(%s)" % " ".join([self.pred_text[pred]] + [o.text for o in args])
        line = self.dout.line_of_predicate(pred)
        if not IDENT.match(cid) or cid in RESERVED:
            raise InputError(self.dpath, line, ":predicates", "atom %s maps to %r, which is not "
                             "a valid condition id (true and false are reserved)" % (label, cid))
        if cid in self.conditions:
            raise InputError(self.dpath, line, ":predicates", "atoms %s and %s both map to the "
                             "condition id %r: rename a predicate or an object"
                             % (self.conditions[cid], label, cid))
        self.conditions[cid] = label
        self.atoms[(pred, tuple(o.key for o in args))] = cid

    def atom_id(self, pred: str, args: tuple[str, ...], path: str, line: int, key: str) -> str:
        cid = self.atoms.get((pred, args))
        if cid is None:
            text = "(%s)" % " ".join((pred,) + args)
            if pred not in self.pred_params:
                why = "predicate %r is not declared under :predicates" % pred
            elif len(args) != len(self.pred_params[pred]):
                why = "%s takes %d arguments" % (pred, len(self.pred_params[pred]))
            else:
                why = "an argument is not an object of the right type"
            raise InputError(path, line, key, "%s is not a ground atom of this problem: %s"
                             % (text, why))
        return cid


def _ordered(items, order: list[tuple[str, int]]) -> list:
    """``items`` (pddl objects with ``.name``) in the scanned file order; items the
    scan did not see go last, by name."""
    rank = {name: i for i, (name, _) in enumerate(order)}
    return sorted(items, key=lambda it: (rank.get(str(it.name).lower(), len(rank)),
                                         str(it.name).lower()))


def _lifted(formula, what: str, path: str, line: int, key: str,
            allow_eq: bool, effects: bool = False) -> list[_Atom]:
    """The literals of a conjunction, in order (``None`` = empty)."""
    from pddl.logic.base import And, Not
    from pddl.logic.predicates import EqualTo, Predicate
    if formula is None:
        return []
    parts = list(formula.operands) if isinstance(formula, And) else [formula]
    out: list[_Atom] = []
    for part in parts:
        positive, atom = True, part
        if isinstance(part, Not):
            positive, atom = False, part.argument
        if isinstance(atom, Predicate):
            out.append(_Atom(str(atom.name).lower(), tuple(_term(t) for t in atom.terms), positive))
        elif isinstance(atom, EqualTo) and allow_eq:
            out.append(_Atom("=", (_term(atom.left), _term(atom.right)), positive))
        elif effects and positive and _is_cost(atom):
            continue
        else:
            raise InputError(path, line, key, "%s %s is not supported: btmc imports STRIPS with "
                             "negative preconditions, typing and equality (docs/pddl.md)"
                             % (what, _one_line(str(part), 80)))
    return out


def _is_cost(effect) -> bool:
    """``(increase (total-cost) ...)``, which the import ignores."""
    fn = getattr(effect, "operands", None)
    return (type(effect).__name__ == "Increase" and fn is not None and len(fn) >= 1
            and str(getattr(fn[0], "name", "")).lower() == "total-cost")


def _term(term) -> tuple[str, str]:
    from pddl.logic.terms import Variable
    return ("var" if isinstance(term, Variable) else "const", str(term.name).lower())


# ---------------------------------------------------------------------------
# Grounding
# ---------------------------------------------------------------------------

def _ground_actions(ctx: _Context, opts: "Options", counts: dict, constraints=(),
                    impossible: list | None = None) -> tuple[list[Action], int]:
    """All ground actions, in the documented order; and how many equality dropped.
    With ``opts.distinct`` only injective bindings; with ``opts.prune`` the actions
    whose precondition contradicts itself or a constraint go to ``impossible``."""
    actions: list[Action] = []
    ids: dict[str, str] = {}
    dropped = 0
    for op in _ordered(ctx.domain.actions, ctx.dout.actions):
        line = ctx.dout.line_of_action(str(op.name))
        key = ":action " + str(op.name)
        pre = _lifted(op.precondition, "precondition", ctx.dpath, line, key, allow_eq=True)
        eff = _lifted(op.effect, "effect", ctx.dpath, line, key, allow_eq=False, effects=True)
        if not any(e.positive for e in eff):
            raise InputError(ctx.dpath, line, key, "the operator has no add effect: a btmc action "
                             "needs at least one objective (post)")
        params = [str(v.name).lower() for v in op.parameters]
        tags = [frozenset(str(t).lower() for t in v.type_tags) for v in op.parameters]
        counts[str(op.name)] = 0
        cands = [ctx.candidates(t) for t in tags]
        if len(actions) + math.prod(len(c) for c in cands) > MAX_GROUND_ACTIONS:
            raise InputError(ctx.dpath, line, key, "grounding gives more than %s actions"
                             % format(MAX_GROUND_ACTIONS, ","))
        for binding in itertools.product(*cands):
            if opts.distinct and len({o.key for o in binding}) < len(binding):
                continue
            env = dict(zip(params, binding))
            action = _ground_one(ctx, op, env, binding, pre, eff, opts.duration, line, key, ids)
            if action is None:
                dropped += 1
                continue
            if opts.prune and contradicts(action.pre, constraints):
                impossible.append(action.id)
                continue
            actions.append(action)
            counts[str(op.name)] += 1
    if not actions:
        raise InputError(ctx.dpath, ctx.dout.line(":action"), ":action",
                         "grounding gives no action (no operator, or no objects of its types)")
    return actions, dropped


def _ground_one(ctx, op, env, binding, pre, eff, duration, line, key, ids) -> Action | None:
    def obj(term):
        kind, name = term
        if kind == "var":
            if name not in env:
                raise InputError(ctx.dpath, line, key, "variable ?%s is not a parameter" % name)
            return env[name].key
        if name not in ctx.by_key:
            raise InputError(ctx.dpath, line, key, "unknown constant %r" % name)
        return name

    def lits(atoms):
        out: list[Lit] = []
        for a in atoms:
            lit = Lit(ctx.atom_id(a.pred, tuple(obj(t) for t in a.terms), ctx.dpath, line, key),
                      a.positive)
            if lit not in out:
                out.append(lit)
        return out

    for a in pre:
        if a.pred == "=" and (obj(a.terms[0]) == obj(a.terms[1])) != a.positive:
            return None
    pre_lits = lits([a for a in pre if a.pred != "="])
    adds = lits([a for a in eff if a.positive])
    added = {lit.cond for lit in adds}
    deletes = [lit for lit in lits([a for a in eff if not a.positive]) if lit.cond not in added]
    aid = sanitize(str(op.name), *(o.key for o in binding))
    label = "(%s)" % " ".join([str(op.name)] + [o.text for o in binding])
    if not IDENT.match(aid) or aid in RESERVED:
        raise InputError(ctx.dpath, line, key, "action %s maps to %r, not a valid id" % (label, aid))
    if aid in ids:
        raise InputError(ctx.dpath, line, key, "actions %s and %s both map to the id %r: "
                         "rename an operator or an object" % (ids[aid], label, aid))
    ids[aid] = label
    return Action(aid, label, tuple(pre_lits), tuple(adds), tuple(deletes), (), duration, line)


def _goals(ctx: _Context) -> tuple[Lit, ...]:
    line = ctx.pout.line(":goal")
    atoms = _lifted(ctx.problem.goal, "goal", ctx.ppath, line, ":goal", allow_eq=False)
    goals: list[Lit] = []
    for a in atoms:
        if any(kind == "var" for kind, _ in a.terms):
            raise InputError(ctx.ppath, line, ":goal", "the goal has a variable")
        lit = Lit(ctx.atom_id(a.pred, tuple(n for _, n in a.terms), ctx.ppath, line, ":goal"),
                  a.positive)
        if lit not in goals:
            goals.append(lit)
    if not goals:
        raise InputError(ctx.ppath, line, ":goal", "the goal is empty: a model needs a goal")
    return tuple(goals)


def _init(ctx: _Context) -> tuple[str, ...]:
    from pddl.logic.predicates import Predicate
    line = ctx.pout.line(":init")
    true: set[str] = set()
    for fact in ctx.problem.init:
        if isinstance(fact, Predicate):
            true.add(ctx.atom_id(str(fact.name).lower(), tuple(str(t.name).lower()
                                 for t in fact.terms), ctx.ppath, line, ":init"))
        elif type(fact).__name__ == "EqualTo" and hasattr(fact, "operands"):
            continue                                # numeric (= (f) N): ignored
        else:
            raise InputError(ctx.ppath, line, ":init", "initial fact %s is not supported "
                             "(only ground atoms)" % _one_line(str(fact), 80))
    return tuple(c for c in ctx.conditions if c in true)


@dataclass(frozen=True)
class Options:
    """Grounding options (docs/pddl.md, "Grounding options").

    ``duration``: every action's duration.  ``distinct``: only bindings where
    different parameters take different objects (drops ``(stack a a)``).
    ``prune``: drop ground actions whose precondition contradicts itself or a
    constraint of the mutex file (decided by three-valued evaluation, so only
    provable contradictions)."""

    duration: int = 1
    distinct: bool = False
    prune: bool = False

    def describe(self) -> str:
        parts = ["every parameter tuple" if not self.distinct
                 else "distinct objects for distinct parameters"]
        if self.prune:
            parts.append("actions with a contradictory precondition dropped")
        if self.duration != 1:
            parts.append("duration %d" % self.duration)
        return ", ".join(parts)


def contradicts(pre, constraints) -> bool:
    """Whether the conjunction of the literals ``pre`` is false in every state
    satisfying ``constraints``, as far as three-valued (Kleene) evaluation of each
    constraint under ``pre`` alone shows.  Sound, not complete."""
    from ..formula import Const, Iff, Implies, Not as FNot, Or, Var, fold
    from ..formula import And as FAnd
    value: dict[str, bool] = {}
    for lit in pre:
        if value.setdefault(lit.cond, lit.positive) != lit.positive:
            return True

    def combine(node, kids):
        if isinstance(node, Const):
            return node.value
        if isinstance(node, Var):
            return value.get(node.name)
        if isinstance(node, FNot):
            return None if kids[0] is None else not kids[0]
        if isinstance(node, FAnd):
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


def ground(domain_path: str, problem_path: str, mutex: str | None = None,
           duration: int = 1, distinct: bool = False, prune: bool = False) -> Grounding:
    """Parse, ground and build the model (module docstring; docs/pddl.md)."""
    if not isinstance(duration, int) or isinstance(duration, bool) or duration < 1:
        raise InputError(problem_path, 1, "duration", "must be a positive integer")
    opts = Options(duration, bool(distinct), bool(prune))
    t0 = time.perf_counter()
    dtext, ptext = read_text(domain_path), read_text(problem_path)
    domain = parse_text("domain", domain_path, dtext)
    problem = parse_text("problem", problem_path, ptext)
    dout, pout = outline(dtext), outline(ptext)
    _check_problem(domain, problem, problem_path, pout)
    if domain.derived_predicates:
        raise InputError(domain_path, dout.line(":derived"), ":derived",
                         "derived predicates are not supported")
    t1 = time.perf_counter()
    ctx = _Context(domain, problem, domain_path, problem_path, dout, pout)
    ctx.declare_atoms()
    goals = _goals(ctx)
    init = _init(ctx)
    t2 = time.perf_counter()
    constraints, sources, patterns = (), {}, 0
    if mutex is not None:
        from .mutex import ground_mutexes
        constraints, sources, patterns = ground_mutexes(mutex, ctx, init)
    t3 = time.perf_counter()
    counts: dict[str, int] = {}
    impossible: list[str] = []
    actions, dropped = _ground_actions(ctx, opts, counts, constraints, impossible)
    t4 = time.perf_counter()
    info = PddlInfo(str(domain.name), str(problem.name), domain_path, problem_path, mutex,
                    tuple(o.text for o in ctx.objects), init, ground_counts=counts,
                    dropped_by_equality=dropped, mutex_patterns=patterns,
                    constraint_sources=sources, options=opts, impossible=tuple(impossible),
                    seconds={"parse": t1 - t0, "ground": (t2 - t1) + (t4 - t3),
                             "mutex": t3 - t2})
    model = Model(name=str(problem.name), conditions=dict(ctx.conditions), goals=goals,
                  actions=tuple(actions), constraints=tuple(constraints),
                  description=describe(info), path=problem_path,
                  lines={"goals": pout.line(":goal")})
    model.pddl = info                               # documented extra attribute
    from ..writer import to_yaml
    model.sha256 = hashlib.sha256(to_yaml(model).encode("utf-8")).hexdigest()
    return Grounding(model, info)


def _check_problem(domain, problem, path: str, pout: Outline) -> None:
    """The problem names this domain and fits its types (the pddl package's check)."""
    if str(problem.domain_name).lower() != str(domain.name).lower():
        raise InputError(path, pout.line(":domain"), ":domain", "the problem is for domain %r, "
                         "the domain file defines %r" % (str(problem.domain_name), str(domain.name)))
    try:
        problem.check(domain)
    except (MemoryError, KeyboardInterrupt):
        raise
    except Exception as exc:
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise InputError(path, pout.line(":objects"), ":objects",
                         "the problem does not fit the domain: %s" % _one_line(first)) from None


def describe(info: PddlInfo) -> str:
    """The model description: sources and the initial state (``init: ...``)."""
    src = "domain %s (%s), problem %s (%s)" % (info.domain_name, os.path.basename(info.domain_path),
                                               info.problem_name,
                                               os.path.basename(info.problem_path))
    if info.mutex_path:
        src += ", mutexes from %s" % os.path.basename(info.mutex_path)
    opts = info.options.describe() if info.options else Options().describe()
    if info.impossible:
        opts += ": %d" % len(info.impossible)
    return ("Imported from PDDL by btmc import pddl (docs/pddl.md): %s.\ngrounding: %s.\ninit: %s"
            % (src, opts, " ".join(info.init) if info.init else "(none)"))


def load_pddl(domain: str, problem: str, mutex: str | None = None, *, duration: int = 1,
              distinct: bool = False, prune: bool = False) -> Model:
    """The grounded model of ``domain`` + ``problem`` (``model.pddl`` holds the
    :class:`PddlInfo`, with the initial state).  Raises :class:`InputError`."""
    return ground(domain, problem, mutex, duration, distinct, prune).model


def to_yaml(model: Model) -> str:
    """The model file text (see :mod:`btmc.pddl.writer`)."""
    from ..writer import to_yaml as write
    return write(model)
