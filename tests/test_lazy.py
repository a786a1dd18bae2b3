"""The implicit tree (btmc.lazy) against the tree Algorithm 1 builds: the
same size, action nodes, Theorem 1 bound, And-Or region and, in every state,
the same root status and the same running action node (DFS number)."""

from __future__ import annotations

import glob
import os

import pytest
from hypothesis import HealthCheck, given, settings

from btmc import backchain
from btmc.analysis import ao_formula
from btmc.errors import ResourceLimit
from btmc.lazy import LazyTree
from btmc.model import load
from btmc.semantics import Bits, bit_predicate, compiled
from btmc.tree import tick_values

from helpers import MODELS
from modelgen import chained_models, models

EXAMPLES = int(os.environ.get("BTMC_EXAMPLES", "150"))
SHIPPED = sorted(glob.glob(os.path.join(MODELS, "*.yaml")) + glob.glob(os.path.join(MODELS, "repair", "*.yaml")))


def assert_same(model, prune_dead: bool, max_states: int = 1 << 12):
    try:
        tree = backchain.build(model, max_nodes=20_000, prune_dead=prune_dead)
    except ResourceLimit:
        return
    lazy = LazyTree(model, prune_dead)
    assert (len(lazy), lazy.action_count, lazy.sum_tau) == (len(tree), len(tree.action_nodes), tree.sum_tau)
    n = len(model.conditions)
    ao_t, ao_l = bit_predicate(model, ao_formula(tree)), bit_predicate(model, lazy.ao_formula())
    sem = compiled(lazy)
    step = max(1, (1 << n) // max_states)
    for s in range(0, 1 << n, step):
        status, k = tick_values(tree, Bits(s))
        assert lazy.tick(s)[:2] == (status, k)
        assert sem.select(s) == (status, k), (s, status, k)
        if k is not None:
            assert lazy.action(k).id == tree.action(k).id
        assert ao_t(s) == ao_l(s) == lazy.in_ao(s)


@pytest.mark.parametrize("path", SHIPPED, ids=os.path.basename)
@pytest.mark.parametrize("prune_dead", [False, True])
def test_shipped_models(path, prune_dead):
    assert_same(load(path), prune_dead)


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))
@given(models())
def test_random_models(model):
    assert_same(model, prune_dead=False)
    assert_same(model, prune_dead=True)


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))
@given(chained_models())
def test_random_chained_models(model):
    assert_same(model, prune_dead=False)
    assert_same(model, prune_dead=True)


def test_an_implicit_tree_with_too_many_subtrees_is_a_resource_limit(capsys, monkeypatch):
    """The counts behind node numbers and sum tau stop at MAX_KEYS distinct
    subtrees: exit 3 with one line, not a run that never ends."""
    from btmc import lazy
    from btmc.cli import main
    fix = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fixtures", "pddl", "hanoi")
    d, p = os.path.join(fix, "domain.pddl"), os.path.join(fix, "pfile3.pddl")
    from btmc.pddl import load_pddl
    with pytest.raises(ResourceLimit, match="more than 1,000 distinct subtrees"):
        LazyTree(load_pddl(d, p), prune_dead=True, max_keys=1000)
    monkeypatch.setattr(lazy, "MAX_KEYS", 1000)
    assert main(["check", "--pddl", d, p, "--no-progress"]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "btmc.lazy.MAX_KEYS" in err[0]
