"""Model files (spec section 1, model-format.md): loading and validation.

A model is ``M = (C, D, A, G, E)``: conditions, domain constraints, actions in
file order (= priority), goals, disturbances.  :func:`load` reads a YAML file
and validates everything model-format.md asks for; every problem is an
:class:`~btmc.errors.InputError` naming the file, the line and the key.

The YAML is composed into nodes (never constructed blindly), so that every
value keeps its line, identifiers keep their raw text (``on`` and ``no`` stay
condition ids instead of YAML 1.1 booleans) and duplicate keys, which a plain
``yaml.safe_load`` merges silently, are caught.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import yaml

from .errors import InputError
from .formula import IDENT, RESERVED, Formula, FormulaError, Lit, conj, parse, parse_literal

FORMAT_VERSION = 1
MAX_FILE_BYTES = 64 * 1024 * 1024
MAX_DURATION = 1_000_000
TOP_KEYS = ("btmc", "name", "description", "conditions", "constraints", "goals",
            "actions", "disturbances", "simulation")
ACTION_KEYS = ("label", "pre", "post", "effects", "changes", "duration")
DISTURBANCE_KEYS = ("when", "effect")

_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_STR = "tag:yaml.org,2002:str"
_INT = "tag:yaml.org,2002:int"
_NULL = "tag:yaml.org,2002:null"


@dataclass(frozen=True)
class Action:
    """An action of the library (spec section 1)."""

    id: str
    label: str
    pre: tuple[Lit, ...]
    post: tuple[Lit, ...]
    effects: tuple[Lit, ...] = ()
    changes: tuple[str, ...] = ()
    duration: int = 1
    line: int = 0

    @property
    def forced(self) -> tuple[Lit, ...]:
        """``post + effects``: the literals a completion makes true."""
        return self.post + self.effects

    @property
    def writes(self) -> frozenset[str]:
        """Every condition a step of this action may change."""
        return frozenset(self.changes) | {lit.cond for lit in self.forced}


@dataclass(frozen=True)
class Constraint:
    text: str
    formula: Formula
    line: int


@dataclass(frozen=True)
class Disturbance:
    id: str
    when_text: str
    when: Formula
    effect: tuple[Lit, ...]
    line: int


@dataclass
class Model:
    """A validated model.  ``conditions`` keeps file order (condition index =
    bit position in explicit states)."""

    name: str
    conditions: dict[str, str]
    goals: tuple[Lit, ...]
    actions: tuple[Action, ...]
    constraints: tuple[Constraint, ...] = ()
    disturbances: tuple[Disturbance, ...] = ()
    description: str = ""
    path: str = "<model>"
    sha256: str = ""
    lines: dict[str, int] = field(default_factory=dict)
    simulation: object = None      # raw YAML node of the optional `simulation` key

    def __post_init__(self):
        self.index = {c: i for i, c in enumerate(self.conditions)}
        self.action_index = {a.id: i for i, a in enumerate(self.actions)}

    @property
    def domain(self) -> Formula:
        """``D``: the conjunction of the constraints."""
        return conj(c.formula for c in self.constraints)

    def action(self, aid: str) -> Action:
        return self.actions[self.action_index[aid]]

    def label(self, lit: Lit) -> str:
        """A literal in the condition labels: ``In Safe Area``, ``not Empty Gripper``."""
        text = self.conditions[lit.cond]
        return text if lit.positive else "not " + text

    def state_labels(self, true_conditions) -> list[str]:
        return [self.conditions[c] for c in self.conditions if c in set(true_conditions)]


# ---------------------------------------------------------------------------
# YAML access with lines
# ---------------------------------------------------------------------------

class _Reader:
    """Validation helpers bound to one file."""

    def __init__(self, path: str):
        self.path = path

    def fail(self, node_or_line, key: str, message: str):
        line = node_or_line if isinstance(node_or_line, int) else node_or_line.start_mark.line + 1
        raise InputError(self.path, line, key, message)

    def mapping(self, node, key: str, what: str = "a mapping"):
        """``[(key text, key node, value node)]``; duplicate keys are errors."""
        if not isinstance(node, yaml.MappingNode):
            self.fail(node, key, "must be %s, got %s" % (what, _kind(node)))
        seen: dict[str, int] = {}
        out = []
        for knode, vnode in node.value:
            if not isinstance(knode, yaml.ScalarNode):
                self.fail(knode, key, "keys must be plain names, got %s" % _kind(knode))
            k = knode.value
            if k in seen:
                self.fail(knode, _join(key, k), "duplicate id %r (first defined at line %d)"
                          % (k, seen[k]))
            seen[k] = knode.start_mark.line + 1
            out.append((k, knode, vnode))
        return out

    def sequence(self, node, key: str, what: str):
        if isinstance(node, yaml.ScalarNode) and node.tag == _NULL:
            return []
        if not isinstance(node, yaml.SequenceNode):
            self.fail(node, key, "must be a list of %s, got %s" % (what, _kind(node)))
        return node.value

    def text(self, node, key: str, what: str = "a string") -> str:
        """Raw text of a scalar; a local tag ``!id`` (an unquoted negative
        literal) is read back as the text it was written as."""
        if not isinstance(node, yaml.ScalarNode):
            self.fail(node, key, "must be %s, got %s" % (what, _kind(node)))
        if node.tag.startswith("!") and not node.tag.startswith("!!"):
            return node.tag + (" " + node.value if node.value else "")
        if node.tag.startswith("tag:yaml.org,2002:") or node.tag == "!":
            return node.value
        self.fail(node, key, "unsupported YAML tag %r" % node.tag)

    def literal(self, node, key: str, conditions) -> Lit:
        raw = self.text(node, key, "a literal (id or '!id')")
        try:
            lit = parse_literal(raw.strip())
        except FormulaError as exc:
            self.fail(node, key, exc.message)
        if lit.cond not in conditions:
            self.fail(node, key, "unknown condition %r (not declared under conditions)" % lit.cond)
        return lit

    def literals(self, node, key: str, conditions, allow_empty: bool = True) -> tuple[Lit, ...]:
        items = self.sequence(node, key, "literals")
        if not items and not allow_empty:
            self.fail(node, key, "must not be empty")
        return tuple(self.literal(item, key, conditions) for item in items)

    def formula(self, node, key: str, conditions) -> tuple[str, Formula]:
        raw = self.text(node, key, "a formula (a string)")
        try:
            return raw, parse(raw, conditions)
        except FormulaError as exc:
            self.fail(node, key, "malformed formula %s: %s" % (_short(raw), exc.message))

    def integer(self, node, key: str) -> int:
        if not isinstance(node, yaml.ScalarNode) or node.tag != _INT:
            shown = node.value if isinstance(node, yaml.ScalarNode) else _kind(node)
            self.fail(node, key, "must be a positive integer, got %s" % _short(str(shown)))
        try:
            return int(yaml.SafeLoader("").construct_yaml_int(node))
        except (ValueError, TypeError, yaml.YAMLError):
            self.fail(node, key, "must be a positive integer, got %s" % _short(node.value))


def _kind(node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if node.tag == _NULL:
        return "nothing"
    return "%r" % _short(node.value, 40)


def _short(text: str, limit: int = 60) -> str:
    text = str(text)
    return repr(text if len(text) <= limit else text[:limit] + "...")


def _join(key: str, sub: str) -> str:
    return sub if not key else key + "." + sub


def _compose(path: str):
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise InputError(path, 1, "<file>", "cannot read the file: %s" % (exc.strerror or exc)) from None
    if len(data) > MAX_FILE_BYTES:
        raise InputError(path, 1, "<file>", "file larger than %d MB" % (MAX_FILE_BYTES >> 20))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise InputError(path, line, "<file>", "not UTF-8 text (byte %d)" % exc.start) from None
    try:
        node = yaml.compose(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(path, mark.line + 1 if mark else 1, "<file>",
                         "not valid YAML: %s" % problem) from None
    except RecursionError:
        raise InputError(path, 1, "<file>", "not valid YAML: nested too deeply") from None
    if node is None:
        raise InputError(path, 1, "<file>", "empty file: a model needs at least the keys "
                         "btmc, name, conditions, goals and actions")
    return node, hashlib.sha256(data).hexdigest()


# ---------------------------------------------------------------------------
# The loader
# ---------------------------------------------------------------------------

def load(path: str) -> Model:
    """Read and validate the model file at ``path`` (model-format.md).

    Raises :class:`~btmc.errors.InputError` on the first problem.
    """
    root, digest = _compose(path)
    r = _Reader(path)
    top = {k: (knode, vnode) for k, knode, vnode in r.mapping(root, "", "a mapping of keys")}
    for k, (knode, _) in top.items():
        if k not in TOP_KEYS:
            r.fail(knode, k, "unknown key (expected one of: %s)" % ", ".join(TOP_KEYS))
    if "btmc" not in top:
        r.fail(1, "btmc", "required key missing: the format version, btmc: %d" % FORMAT_VERSION)
    vnode = top["btmc"][1]
    if not (isinstance(vnode, yaml.ScalarNode) and vnode.tag == _INT and vnode.value.strip() == "1"):
        shown = vnode.value if isinstance(vnode, yaml.ScalarNode) else _kind(vnode)
        r.fail(vnode, "btmc", "unsupported format version %s (this btmc reads version %d)"
               % (_short(shown), FORMAT_VERSION))
    for k in ("name", "conditions", "goals", "actions"):
        if k not in top:
            r.fail(1, k, "required key missing")
    lines = {k: knode.start_mark.line + 1 for k, (knode, _) in top.items()}
    name = r.text(top["name"][1], "name").strip()
    if not name:
        r.fail(top["name"][1], "name", "must be a non-empty string")
    description = r.text(top["description"][1], "description").strip() if "description" in top else ""

    conditions = _conditions(r, top["conditions"][1], lines)
    constraints = _constraints(r, top.get("constraints", (None, None))[1], conditions)
    goals = r.literals(top["goals"][1], "goals", conditions, allow_empty=False)
    actions = _actions(r, top["actions"][1], conditions, lines)
    disturbances = _disturbances(r, top.get("disturbances", (None, None))[1], conditions, lines)
    return Model(name=name, description=description, conditions=conditions,
                 constraints=constraints, goals=goals, actions=actions,
                 disturbances=disturbances, path=path, sha256=digest, lines=lines,
                 simulation=top["simulation"][1] if "simulation" in top else None)


def _conditions(r: _Reader, node, lines) -> dict[str, str]:
    items = r.mapping(node, "conditions", "a mapping from condition ids to labels")
    if not items:
        r.fail(node, "conditions", "must declare at least one condition")
    out: dict[str, str] = {}
    for cid, knode, vnode in items:
        key = "conditions." + cid
        _check_id(r, knode, key, cid)
        label = cid if (isinstance(vnode, yaml.ScalarNode) and vnode.tag == _NULL) \
            else r.text(vnode, key, "a label (a string)").strip() or cid
        out[cid] = label
        lines[key] = knode.start_mark.line + 1
    return out


def _check_id(r: _Reader, node, key: str, ident: str) -> None:
    if not IDENT.match(ident) or ident in RESERVED:
        r.fail(node, key, "%s is not a valid id: use [a-z_][a-z0-9_]*, not true or false"
               % _short(ident))


def _constraints(r: _Reader, node, conditions) -> tuple[Constraint, ...]:
    if node is None:
        return ()
    out = []
    for i, item in enumerate(r.sequence(node, "constraints", "formulas")):
        text, f = r.formula(item, "constraints", conditions)
        out.append(Constraint(text.strip(), f, item.start_mark.line + 1))
    return tuple(out)


def _actions(r: _Reader, node, conditions, lines) -> tuple[Action, ...]:
    items = r.mapping(node, "actions", "a mapping from action ids to actions")
    if not items:
        r.fail(node, "actions", "must declare at least one action")
    out = []
    for aid, knode, body in items:
        key = "actions." + aid
        _check_id(r, knode, key, aid)
        line = knode.start_mark.line + 1
        lines[key] = line
        fields = {k: (kn, vn) for k, kn, vn in r.mapping(body, key, "a mapping of action keys")}
        for k, (kn, _) in fields.items():
            if k not in ACTION_KEYS:
                r.fail(kn, key + "." + k, "unknown action key (expected one of: %s)"
                       % ", ".join(ACTION_KEYS))
        if "post" not in fields:
            r.fail(knode, key + ".post", "required key missing: an action needs at least one objective")
        label = r.text(fields["label"][1], key + ".label").strip() if "label" in fields else aid
        pre = r.literals(fields["pre"][1], key + ".pre", conditions) if "pre" in fields else ()
        post = r.literals(fields["post"][1], key + ".post", conditions, allow_empty=False)
        effects = r.literals(fields["effects"][1], key + ".effects", conditions) \
            if "effects" in fields else ()
        _no_contradiction(r, fields, key, post, effects)
        changes: list[str] = []
        if "changes" in fields:
            for item in r.sequence(fields["changes"][1], key + ".changes", "condition ids"):
                cid = r.text(item, key + ".changes", "a condition id").strip()
                if cid.startswith("!"):
                    r.fail(item, key + ".changes", "%s: changes lists condition ids, not literals"
                           % _short(cid))
                if cid not in conditions:
                    r.fail(item, key + ".changes",
                           "unknown condition %s (not declared under conditions)" % _short(cid))
                if cid not in changes:
                    changes.append(cid)
        duration = 1
        if "duration" in fields:
            dnode = fields["duration"][1]
            duration = r.integer(dnode, key + ".duration")
            if not 1 <= duration <= MAX_DURATION:
                r.fail(dnode, key + ".duration", "must be a positive integer of at most %d ticks, "
                       "got %s" % (MAX_DURATION, _short(str(duration), 30)))
        out.append(Action(aid, label, pre, post, effects, tuple(changes), duration, line))
    return tuple(out)


def _no_contradiction(r: _Reader, fields, key, post, effects) -> None:
    seen: dict[str, Lit] = {}
    for where, lits in (("post", post), ("effects", effects)):
        for lit in lits:
            other = seen.get(lit.cond)
            if other is not None and other != lit:
                r.fail(fields[where][1], key + "." + where,
                       "%s and %s together in post + effects: a completion cannot make both true"
                       % (other, lit))
            seen[lit.cond] = lit


def _disturbances(r: _Reader, node, conditions, lines) -> tuple[Disturbance, ...]:
    if node is None or (isinstance(node, yaml.ScalarNode) and node.tag == _NULL):
        return ()
    out = []
    for did, knode, body in r.mapping(node, "disturbances", "a mapping from ids to disturbances"):
        key = "disturbances." + did
        _check_id(r, knode, key, did)
        lines[key] = knode.start_mark.line + 1
        fields = {k: (kn, vn) for k, kn, vn in r.mapping(body, key, "a mapping with when and effect")}
        for k, (kn, _) in fields.items():
            if k not in DISTURBANCE_KEYS:
                r.fail(kn, key + "." + k, "unknown disturbance key (expected when, effect)")
        for k in DISTURBANCE_KEYS:
            if k not in fields:
                r.fail(knode, key + "." + k, "required key missing")
        text, when = r.formula(fields["when"][1], key + ".when", conditions)
        effect = r.literals(fields["effect"][1], key + ".effect", conditions, allow_empty=False)
        seen: dict[str, Lit] = {}
        for lit in effect:
            if seen.get(lit.cond, lit) != lit:
                r.fail(fields["effect"][1], key + ".effect",
                       "%s and %s together: an effect cannot make both true" % (seen[lit.cond], lit))
            seen[lit.cond] = lit
        out.append(Disturbance(did, text.strip(), when, effect, knode.start_mark.line + 1))
    return tuple(out)
