"""btmc.readers (issue 19): the options reading a condition, computed from the
condition leaves, against the definition (every option's own read set, as
btmc.encode.Encoding.reads has it) on random models, with and without
--prune-dead (pruned leaves read their And-Or formula's conditions too); and
the tree-size bound of btmc.backchain against the tree Algorithm 1 builds."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings, strategies as st

from btmc import backchain
from btmc.encode import Encoding
from btmc.engines import bdd_cost
from btmc.errors import ResourceLimit
from btmc.interrupt import z3_context
from btmc.readers import Readers, options_of, reader_counts
from btmc.tree import CONDITION

from modelgen import chained_models, models

from helpers import tree_of


def _tree(model, prune):
    try:
        return backchain.build(model, max_nodes=400, prune_dead=prune)
    except ResourceLimit:
        return None


def _agree(tree):
    reads = Encoding(tree, z3_context()).reads
    options = options_of(tree)
    n = len(tree.model.conditions)
    want = [sum(1 for P in options if reads[P] >> c & 1) for c in range(n)]
    assert reader_counts(tree, reads.__getitem__, n) == want
    assert bdd_cost.features(tree)["a2_candidates"] == sum(
        want[tree.model.index[c]] for k in tree.action_nodes for c in tree.action(k).writes)
    readers = Readers(tree, options, reads.__getitem__)
    for k in range(len(tree)):
        for mask in {reads[k], (1 << n) - 1, 1 << (k % n)}:
            found: set[int] = set()
            readers.ending_before(k, mask, found)
            assert found == {P for P in options if P + tree.size[P] <= k and reads[P] & mask}, (k, mask)


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.one_of(models(), chained_models()), st.booleans())
def test_readers_match_the_definition(model, prune):
    tree = _tree(model, prune)
    if tree is not None:
        assert all(tree.kind[i] != CONDITION or reads_leaf for i, reads_leaf in
                   enumerate(Encoding(tree, z3_context()).reads))
        _agree(tree)


def test_readers_on_shipped_trees():
    for name in ("mobile_manipulator", "fire_alarm", "door_dashed", "exclusive_goals"):
        _agree(tree_of(name))


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.one_of(models(), chained_models()), st.booleans())
def test_size_bound_is_an_upper_bound(model, prune):
    """Where the achiever graph has no cycle the bound is the tree's size
    without pruning, so at least the size of any tree build makes."""
    bound = backchain.size_bound(model, backchain.achievers(model), cap=10 ** 6)
    tree = _tree(model, prune)
    if bound is not None and tree is not None:
        assert len(tree) <= bound
        if not prune:
            assert len(tree) == bound
