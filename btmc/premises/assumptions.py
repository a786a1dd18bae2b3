"""Assumptions 1 and 2 of the paper.

* **Assumption 1 (reversible actions)**: ``S0^AO`` is invariant under every
  action: ``D(s) and AO(s) and sel_k(s) and T_k(s, s')`` implies ``AO(s')``.
  It excludes a run that destroys the last way to the goal (a free path
  blocked for good, an object dropped where it cannot be reached).
* **Assumption 2 (restarting failed subtrees)**: a Fallback child ``P`` (an
  option, or a PPA's subtree) that returns Failure is not made to run again by
  an action elsewhere in the tree.  For every such ``P`` and every reachable
  action node ``k`` outside it: if the tick reaches ``P`` in ``s`` and ``P``
  fails, ``sel_k(s)`` and ``T_k(s, s')``, then it is not the case that the tick
  reaches ``P`` in ``s'`` and ``P`` returns Running.  It excludes the paper's
  drop-and-pick-up-again loop (Section IV-C).
"""

from __future__ import annotations

from ..encode import mask_of, negate
from ..readers import Readers, options_of
from ..semantics import node_statuses
from ..tree import ACTION, FAILURE, RUNNING
from ..vocabulary import Status
from ..results import AoExit, CheckResult, Failure, OptionRestart
from .base import Premise, StepPremise


class Assumption1(StepPremise):
    """``S0^AO`` is invariant under every action (Assumption 1)."""

    def structural(self, q, k):
        return q.structure.ao_monotone(k)

    def violation(self, q, k, v):
        return [v.ao(0, False), negate(v.ao(0, True), q.enc)]

    def validate(self, q, k, s, t, step):
        return q.witness(k, s, t, step, AoExit) if q._ao(s) and not q._ao(t) else None

    def message(self, q, k, w):
        return ("%s can take the state out of the And-Or region S0^AO (Assumption 1): %s %s, and then "
                "AO no longer holds." % (q.tree.describe(k), "running it" if w.step == "continue"
                                         else "completing it", q.change_text(w)))


class Assumption2(Premise):
    """Assumption 2 for every child ``P`` of a Fallback and every reachable
    action node ``k`` outside ``P``.

    Pairs are skipped without a query only where the formula is
    unsatisfiable by construction: ``P`` a condition (it never returns
    Running); ``k`` left of ``P`` (the tick stops at the running ``k`` before
    reaching ``P``); ``k`` writes no condition ``P`` reads (``P`` keeps its
    Failure); or no state lets the tick reach both."""

    def run(self, q) -> CheckResult:
        res = CheckResult(self.id)
        tree = q.tree
        options = options_of(tree)
        live = q.live()
        pairs, contradictory = candidate_pairs(q, options, live)
        res.note = ("%d option/action pairs; %d need a query (the others: P a condition, k left of P, "
                    "k writes nothing P reads, or the tick cannot reach both: %d)"
                    % (len(options) * len(live), len(pairs), contradictory))

        def build(pair, exact):
            P, k = pair
            v = q.view(k, exact)
            return [v.reach(k, False)] + q.transition(k, v) + [
                v.reach(P, False), v.failure(P, False), v.reach(P, True), v.running(P, True)], v

        def validate(pair, m, exact):
            P, k = pair
            found = q.step_states(k, m, exact)
            if found is None:
                return None
            s, t, step = found
            st_s, reach_s = node_statuses(tree, _bits(s, q.sem.n))
            st_t, reach_t = node_statuses(tree, _bits(t, q.sem.n))
            if reach_s[P] and st_s[P] == FAILURE and reach_t[P] and st_t[P] == RUNNING:
                return q.witness(k, s, t, step, OptionRestart, option=P, option_label=tree.label(P))
            return None
        decided = q.decide_batch(self.id, pairs, build, validate)
        for P, k in pairs:
            status, w = decided[(P, k)]
            if status == Status.UNKNOWN:
                res.undecided.append([P, k])
            elif status == Status.FAILS:
                res.failures.append(Failure(k, tree.action(k).id, w, (
                    "While the option at node %d (%s) returns Failure, %s %s it: %s, and the option "
                    "starts running again (Assumption 2: a failed subtree must not restart because of "
                    "actions elsewhere)." % (P, option_text(tree, P),
                                              "running" if w.step == "continue" else "completing",
                                              tree.describe(k) + " re-enables", q.change_text(w)))))
        return res.finish()


def candidate_pairs(q, options: list[int], live: list[int]) -> tuple[list[tuple[int, int]], int]:
    """The (option, action node) pairs that need a query, sorted, and how many
    were dropped because no state lets the tick reach both.  The options
    that end left of ``k`` and read what ``k`` writes come from
    :class:`btmc.readers.Readers` (linear on deep chains, where listing each
    option's conditions would be quadratic)."""
    tree = q.tree
    reads = q.enc.reads
    readers = Readers(tree, options, reads.__getitem__)
    pairs, contradictory = [], 0
    st = q.structure
    for k in live:
        cands: set[int] = set()
        readers.ending_before(k, mask_of(q.model, tree.action(k).writes), cands)
        for P in sorted(cands):
            if st.compatible(P, k):
                pairs.append((P, k))
            else:
                contradictory += 1
    pairs.sort()
    return pairs, contradictory


def option_text(tree, P: int) -> str:
    """``the option of Grasp Object (node 17)``, or the node's label."""
    acts = [c for c in tree.children(P) if tree.kind[c] == ACTION]
    return "the option of %s" % tree.describe(acts[-1]) if acts else tree.label(P)


def _bits(s: int, n: int) -> list[int]:
    return [s >> i & 1 for i in range(n)]


ASSUMPTION_1 = Assumption1.of("assumption-1")
ASSUMPTION_2 = Assumption2.of("assumption-2")
