"""Read and parse a PDDL domain and problem into a lifted task (docs/pddl.md).

PDDL is case-insensitive: keywords, requirements and names may be written in
any letter case (the IPC-2000 files write ``(:INIT``, ``(AND``, ``(ON A B)``).
The ``pddl`` package is not, so the text is parsed in lower case; lowering
never moves a line, so every line number stays right, and the spelling of
each name as written comes from :mod:`btmc.pddl.outline` (labels keep it).

The result is a :class:`Lifted` task: objects in file order with their types,
predicates, operators (:class:`Operator`, literals as :class:`Atom`), the
initial atoms and the goal literals.  Nothing after this module touches the
``pddl`` package.  Anything outside STRIPS with negative preconditions,
typing and equality is one :class:`InputError` line (``FILE:LINE: key 'KEY':
message``), except action costs, which are ignored (:mod:`btmc.pddl.lenient`
blanks them before parsing).
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass

from ..errors import InputError
from .lenient import lenient
from .outline import Outline, outline, tokens

MAX_FILE_BYTES = 16 * 1024 * 1024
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


@dataclass(frozen=True)
class Atom:
    """A lifted literal: predicate (lower case), terms ``('var'|'const', key)``,
    sign.  ``pred == '='`` for equality."""

    pred: str
    terms: tuple[tuple[str, str], ...]
    positive: bool


@dataclass(frozen=True)
class Operator:
    """A PDDL action schema: parameters (lower case) with their type tags,
    precondition and effect literals in PDDL order."""

    name: str
    text: str
    line: int
    params: tuple[str, ...]
    tags: tuple[frozenset, ...]
    pre: tuple[Atom, ...]
    eff: tuple[Atom, ...]

    @property
    def key(self) -> str:
        return ":action " + self.text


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
    """Parse ``text`` (any letter case) as a ``'domain'`` or ``'problem'``; every
    failure of the ``pddl`` package becomes one :class:`InputError` line."""
    domain_parser, problem_parser = _parsers()
    parser_cls = domain_parser if kind == "domain" else problem_parser
    lowered = lenient(text.lower())                 # PDDL is case-insensitive; lines unchanged
    had_limit = hasattr(sys, "tracebacklimit")
    old_limit = getattr(sys, "tracebacklimit", None)
    try:
        return parser_cls()(lowered)
    except RecursionError:
        raise InputError(path, 1, "<file>", "not valid PDDL: nested too deeply") from None
    except (MemoryError, KeyboardInterrupt):
        raise
    except Exception as exc:                       # lark and pddl raise many kinds
        line, message = _describe(exc, lowered)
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
    return line, one_line(message)


_REQUIREMENT_KEYWORDS = {
    "disjunctive-preconditions": ("or", "imply"), "universal-preconditions": ("forall",),
    "existential-preconditions": ("exists",), "quantified-preconditions": ("forall", "exists"),
    "conditional-effects": ("when",), "non-deterministic": ("oneof",), "equality": ("=",),
    "numeric-fluents": ("increase", "decrease", "assign", "<", ">", "<=", ">="),
    "typing": ("-",),
}


def _find_construct(req: str, text: str) -> tuple[int, str]:
    """The first line using a construct that needs requirement ``req``."""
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


def one_line(message: str, limit: int = 300) -> str:
    message = " ".join(message.split())
    return message if len(message) <= limit else message[:limit] + "..."


# ---------------------------------------------------------------------------
# The lifted task
# ---------------------------------------------------------------------------

class Lifted:
    """Objects, types, predicates, operators, initial atoms and goal of a
    parsed domain and problem (names lower case; ``spell`` gives the spelling)."""

    def __init__(self, domain, problem, dpath: str, ppath: str, dout: Outline, pout: Outline):
        self.dpath, self.ppath, self.dout, self.pout = dpath, ppath, dout, pout
        self.domain_name, self.problem_name = str(domain.name), str(problem.name)
        self.spelling = {**dout.spelling, **pout.spelling}
        self.parent = {str(k).lower(): (str(v).lower() if v else None)
                       for k, v in dict(domain.types).items()}
        self.objects = self._objects(domain, problem)
        self.by_key = {o.key: o for o in self.objects}
        self.rank = {o.key: i for i, o in enumerate(self.objects)}
        self.pred_params: dict[str, tuple[frozenset, ...]] = {}
        self.pred_text: dict[str, str] = {}
        for pred in _ordered(domain.predicates, dout.predicates):
            key = str(pred.name).lower()
            self.pred_params[key] = tuple(frozenset(str(t).lower() for t in term.type_tags)
                                          for term in pred.terms)
            self.pred_text[key] = self.spelling.get(key, key)
        self.pred_rank = {p: i for i, p in enumerate(self.pred_params)}
        self.operators = [self._operator(op) for op in _ordered(domain.actions, dout.actions)]
        self.goal = self._goal(problem)
        self.init = self._init(problem)

    def spell(self, key: str) -> str:
        return self.spelling.get(key, key)

    # -- objects and types ------------------------------------------------
    def _objects(self, domain, problem) -> list[Obj]:
        out: dict[str, Obj] = {}
        for path, where, terms in ((self.dpath, self.dout, _ordered(domain.constants, self.dout.names)),
                                   (self.ppath, self.pout, _ordered(problem.objects, self.pout.names))):
            for term in terms:
                tag = term.type_tag
                key = str(term.name).lower()
                obj = Obj(key, self.spell(key), str(tag).lower() if tag else None)
                prev = out.get(obj.key)
                if prev is not None and prev.type != obj.type:
                    line = dict(where.names).get(obj.key, where.line(":objects"))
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

    # -- atoms -------------------------------------------------------------
    def label(self, pred: str, args: tuple[str, ...]) -> str:
        """``(on D C)``: the atom with the spelling of the files."""
        return "(%s)" % " ".join([self.pred_text.get(pred, pred)] + [self.by_key[a].text for a in args])

    def check_atom(self, pred: str, args: tuple[str, ...], path: str, line: int, key: str) -> None:
        """A ground atom of this problem, or an input error saying why not."""
        params = self.pred_params.get(pred)
        why = None
        if params is None:
            why = "predicate %r is not declared under :predicates" % pred
        elif len(args) != len(params):
            why = "%s takes %d arguments" % (pred, len(params))
        elif not all(a in self.by_key and self.compatible(self.by_key[a], t)
                     for a, t in zip(args, params)):
            why = "an argument is not an object of the right type"
        if why:
            raise InputError(path, line, key, "%s is not a ground atom of this problem: %s"
                             % ("(%s)" % " ".join((pred,) + args), why))

    # -- operators, goal, init --------------------------------------------
    def _operator(self, op) -> Operator:
        name = str(op.name).lower()
        line = self.dout.line_of_action(name)
        key = ":action " + self.spell(name)
        pre = _lifted(op.precondition, "precondition", self.dpath, line, key, allow_eq=True)
        eff = _lifted(op.effect, "effect", self.dpath, line, key, allow_eq=False, effects=True)
        params = tuple(str(v.name).lower() for v in op.parameters)
        for atom in pre + eff:
            for kind, term in atom.terms:
                if kind == "var" and term not in params:
                    raise InputError(self.dpath, line, key, "variable ?%s is not a parameter" % term)
                if kind == "const" and term not in self.by_key:
                    raise InputError(self.dpath, line, key, "unknown constant %r" % term)
        tags = tuple(frozenset(str(t).lower() for t in v.type_tags) for v in op.parameters)
        return Operator(name, self.spell(name), line, params, tags, tuple(pre), tuple(eff))

    def _goal(self, problem) -> tuple[tuple[str, tuple[str, ...], bool], ...]:
        line = self.pout.line(":goal")
        goals: list = []
        for a in _lifted(problem.goal, "goal", self.ppath, line, ":goal", allow_eq=False):
            if any(kind == "var" for kind, _ in a.terms):
                raise InputError(self.ppath, line, ":goal", "the goal has a variable")
            args = tuple(n for _, n in a.terms)
            self.check_atom(a.pred, args, self.ppath, line, ":goal")
            if (a.pred, args, a.positive) not in goals:
                goals.append((a.pred, args, a.positive))
        if not goals:
            raise InputError(self.ppath, line, ":goal", "the goal is empty: a model needs a goal")
        return tuple(goals)

    def _init(self, problem) -> frozenset:
        from pddl.logic.predicates import Predicate
        line = self.pout.line(":init")
        true = set()
        for fact in problem.init:
            if isinstance(fact, Predicate):
                atom = (str(fact.name).lower(), tuple(str(t.name).lower() for t in fact.terms))
                self.check_atom(atom[0], atom[1], self.ppath, self.pout.facts.get(atom, line), ":init")
                true.add(atom)
            elif type(fact).__name__ == "EqualTo" and hasattr(fact, "operands"):
                continue                                # numeric (= (f) N): ignored
            else:
                raise InputError(self.ppath, line, ":init", "initial fact %s is not supported "
                                 "(only ground atoms)" % one_line(str(fact), 80))
        return frozenset(true)


def load(domain_path: str, problem_path: str) -> Lifted:
    """Read, parse and check a domain and a problem (module docstring)."""
    dtext, ptext = read_text(domain_path), read_text(problem_path)
    domain = parse_text("domain", domain_path, dtext)
    problem = parse_text("problem", problem_path, ptext)
    dout, pout = outline(dtext), outline(ptext)
    _check_problem(domain, problem, problem_path, pout)
    if domain.derived_predicates:
        raise InputError(domain_path, dout.line(":derived"), ":derived",
                         "derived predicates are not supported")
    return Lifted(domain, problem, domain_path, problem_path, dout, pout)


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
                         "the problem does not fit the domain: %s" % one_line(first)) from None


def _ordered(items, order: list[tuple[str, int]]) -> list:
    """``items`` (pddl objects with ``.name``) in the scanned file order; items the
    scan did not see go last, by name."""
    rank = {name: i for i, (name, _) in enumerate(order)}
    return sorted(items, key=lambda it: (rank.get(str(it.name).lower(), len(rank)),
                                         str(it.name).lower()))


def _lifted(formula, what: str, path: str, line: int, key: str,
            allow_eq: bool, effects: bool = False) -> list[Atom]:
    """The literals of a conjunction, in order (``None`` = empty)."""
    from pddl.logic.base import And, Not
    from pddl.logic.predicates import EqualTo, Predicate
    if formula is None:
        return []
    parts = list(formula.operands) if isinstance(formula, And) else [formula]
    out: list[Atom] = []
    for part in parts:
        positive, atom = True, part
        if isinstance(part, Not):
            positive, atom = False, part.argument
        if isinstance(atom, Predicate):
            out.append(Atom(str(atom.name).lower(), tuple(_term(t) for t in atom.terms), positive))
        elif isinstance(atom, EqualTo) and allow_eq:
            out.append(Atom("=", (_term(atom.left), _term(atom.right)), positive))
        elif effects and positive and _is_cost(atom):
            continue
        else:
            raise InputError(path, line, key, "%s %s is not supported: btmc imports STRIPS with "
                             "negative preconditions, typing and equality (docs/pddl.md)"
                             % (what, one_line(str(part), 80)))
    return out


def _is_cost(effect) -> bool:
    """``(increase (total-cost) ...)``, which the import ignores."""
    fn = getattr(effect, "operands", None)
    return (type(effect).__name__ == "Increase" and fn is not None and len(fn) >= 1
            and str(getattr(fn[0], "name", "")).lower() == "total-cost")


def _term(term) -> tuple[str, str]:
    from pddl.logic.terms import Variable
    return ("var" if isinstance(term, Variable) else "const", str(term.name).lower())
