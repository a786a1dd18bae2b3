"""Typed results of the checks: witnesses, failures and check results.

Witnesses are typed (:class:`StepWitness` and its kinds, :class:`UnsatCore`,
:class:`RunWitness`); ``to_json`` gives the documented JSON
(docs/check-json.md).  A :class:`CheckResult` is ``holds`` only on an unsat
answer or an exhaustive search, ``fails`` with witnesses validated on the
explicit semantics, else ``unknown``.  :class:`WitnessText` states a witness
in the model's words; :class:`AccLists` holds the ACC lists a check reads.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any

from .analysis import acc
from .vocabulary import Status, StepKind

if TYPE_CHECKING:                      # pragma: no cover
    from .trace import Trace
    from .tree import Tree


# ---------------------------------------------------------------------------
# Witnesses
# ---------------------------------------------------------------------------

@dataclass
class Witness:
    """Base of the witnesses; ``to_json`` lists the fields that are set, in order."""

    def to_json(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None}


@dataclass
class StepWitness(Witness):
    """A step ``s -> s'`` of action node ``node`` (``state`` and ``next`` list the
    true conditions), validated on the explicit semantics."""

    state: list[str]
    next: list[str] | None = None
    step: StepKind | None = None
    node: int | None = None
    action: str | None = None


@dataclass
class AoExit(StepWitness):
    """Assumption 1: the step leaves ``S0^AO``."""


@dataclass
class AccViolation(StepWitness):
    """Definition 8: the step falsifies the ``violated`` ACC literals."""

    violated: list[str] = field(default_factory=list)


@dataclass
class ProgressBreak(StepWitness):
    """Theorem 1's ranking broken: the tick selects ``next_node`` (a lower DFS
    number) or the root fails (``next_status`` ``failure``)."""

    next_node: int | None = None
    next_action: str | None = None
    next_status: str | None = None


@dataclass
class OptionRestart(StepWitness):
    """Assumption 2: the failed Fallback child ``option`` starts running again."""

    option: int | None = None
    option_label: str | None = None


@dataclass
class DeadlockWitness(StepWitness):
    """A selected state without a completion: the ``blocking`` constraints and
    the literals whose addition to ``effects`` would ``fix`` it."""

    blocking: list[str] = field(default_factory=list)
    fix: list[str] = field(default_factory=list)


@dataclass
class UnsatCore(Witness):
    """A minimal unsat core (goals, objectives, ACC literals, constraints)."""

    node: int | None = None
    action: str | None = None
    acc: list[str] | None = None
    core: list[str] = field(default_factory=list)
    core_detail: list[dict] = field(default_factory=list)


@dataclass
class RunWitness(Witness):
    """A closed-loop run (a :class:`btmc.trace.Trace`) and its JSON form."""

    trace: "Trace"
    data: dict

    @property
    def kind(self) -> str:
        return self.trace.kind

    def to_json(self) -> dict:
        return self.data


# ---------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------

@dataclass
class Failure:
    """One failing node (or pair, for assumption-2) with its witness."""

    node: int | None
    action: str | None
    witness: Witness
    message: str

    def to_json(self) -> dict:
        d = {"node": self.node, "action": self.action, "witness": self.witness.to_json(),
             "message": self.message}
        return {k: v for k, v in d.items() if v is not None or k in ("node", "action")}


@dataclass
class CheckResult:
    """The outcome of one check: ``holds`` only on an unsat answer or an
    exhaustive search, ``fails`` with validated witnesses, else ``unknown``."""

    id: str
    status: Status = Status.HOLDS
    failures: list[Failure] = field(default_factory=list)
    undecided: list = field(default_factory=list)      # nodes / pairs whose query was unknown
    note: str = ""
    by: str | None = None               # convergence: theorem-1 | explicit | symbolic | ...
    confirmed_by: str | None = None
    bound: int | None = None
    longest: int | None = None
    extra: dict[str, Any] = field(default_factory=dict)   # check-specific JSON fields

    def finish(self) -> "CheckResult":
        self.status = Status.FAILS if self.failures else Status.UNKNOWN if self.undecided else Status.HOLDS
        return self

    def to_json(self) -> dict:
        d = {"status": self.status, "failures": [f.to_json() for f in self.failures]}
        if self.undecided:
            d["undecided"] = self.undecided
        if self.note:
            d["note"] = self.note
        for key in ("by", "confirmed_by", "bound", "longest"):
            if getattr(self, key) is not None:
                d[key] = getattr(self, key)
        d.update(self.extra)
        return d


class WitnessText:
    """How a premise's witness is stated (typed witnesses, changed conditions,
    unsat cores in the model's words); shared by :class:`Queries` and the
    premises on BDDs (btmc.engines.bdd_premises).  Needs ``sem``, ``tree``
    and ``model``."""

    def describe_state(self, s: int) -> list[str]:
        return self.sem.true_conditions(s)

    def witness(self, k: int, s: int, t: int | None = None, step: StepKind | None = None,
                kind: type = StepWitness, **extra) -> StepWitness:
        """A typed witness (``kind``, a :class:`StepWitness`) of a step of node ``k``."""
        return kind(self.describe_state(s), None if t is None else self.describe_state(t), step,
                    k, self.tree.action(k).id, **extra)

    def changed(self, s: int, t: int) -> str:
        parts = []
        for i, c in enumerate(self.sem.names):
            if (s ^ t) >> i & 1:
                parts.append(("%s becomes true" if t >> i & 1 else "%s becomes false") % self.model.conditions[c])
        return ", ".join(parts) or "nothing changes"

    def change_text(self, w: StepWitness) -> str:
        """What a witnessed step changes, in the condition labels."""
        return self.changed(self.sem.state(w.state), self.sem.state(w.next))

    def core_detail(self, core) -> list[dict]:
        out = []
        for c in core:
            kind, _, what = c.partition(":")
            if kind == "constraint":
                con = self.model.constraints[int(what)]
                out.append({"kind": "constraint", "text": con.text, "line": con.line})
            else:
                out.append({"kind": {"goal": "goal", "post": "objective", "acc": "acc"}[kind], "text": what})
        return out


class AccLists(dict):
    """ACC lists (btmc.analysis.acc) by action node, each computed on first use."""

    def __init__(self, tree: Tree):
        super().__init__()
        self.tree = tree

    def __missing__(self, k: int):
        self[k] = value = acc(self.tree, k)
        return value
