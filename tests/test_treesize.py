"""The tree size behind --max-nodes (btmc/treesize.py): exact against the
builder, exact on huge trees with few distinct subtrees, a lower bound when the
budget stops it (docs/design.md "Tree size")."""

from __future__ import annotations

import glob
import os
from collections import Counter

import pytest

from btmc import backchain
from btmc.errors import ResourceLimit
from btmc.model import load
from btmc.tree import FALLBACK
from btmc.treesize import count

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
YAML = sorted(glob.glob(os.path.join(ROOT, "models", "*.yaml")) +
              glob.glob(os.path.join(ROOT, "models", "repair", "*.yaml")) +
              glob.glob(os.path.join(HERE, "models", "*.yaml")))
FIX = os.path.join(HERE, "fixtures", "pddl")
PDDL = [("blocksworld", "probBLOCKS-2-0", {}), ("blocksworld", "probBLOCKS-2-0", {"naive": True}),
        ("hanoi", "pfile1", {}), ("hanoi", "pfile2", {}),
        ("gripper", "prob-2balls", {}), ("ferry", "p-3locs-2cars", {}), ("miconic", "s2-0", {}),
        ("logistics", "probLOGISTICS-4-0", {}), ("visitall", "problem02-full", {})]


def _pddl(domain, problem, options):
    pytest.importorskip("pddl")
    from btmc.pddl import load_pddl
    return load_pddl(os.path.join(FIX, domain, "domain.pddl"),
                     os.path.join(FIX, domain, problem + ".pddl"), **options)


def _check(model, prune_dead: bool, limit: int = 300_000):
    c = count(model, backchain.achievers(model), prune_dead, budget=None, expansions=True)
    assert c.exact
    if c.nodes > limit:
        return c, None
    tree = backchain.build(model, max_nodes=None, prune_dead=prune_dead)
    ppas = Counter(tree.literal(k) for k in range(len(tree)) if tree.kind[k] == FALLBACK)
    assert c.nodes == len(tree)
    assert c.expansions == ppas
    return c, tree


@pytest.mark.parametrize("path", YAML, ids=[os.path.basename(p) for p in YAML])
@pytest.mark.parametrize("prune_dead", [False, True])
def test_count_is_the_built_tree_model_files(path, prune_dead):
    _check(load(path), prune_dead)


@pytest.mark.parametrize("domain,problem,options", PDDL,
                         ids=["%s/%s%s" % (d, p, "-naive" if o else "") for d, p, o in PDDL])
@pytest.mark.parametrize("prune_dead", [False, True])
def test_count_is_the_built_tree_pddl(domain, problem, options, prune_dead):
    _check(_pddl(domain, problem, options), prune_dead)


def test_known_sizes():
    bw = _pddl("blocksworld", "probBLOCKS-2-0", {"naive": True})
    assert _check(bw, False)[0].nodes == 40_854 and _check(bw, True)[0].nodes == 1_633
    h2 = _pddl("hanoi", "pfile2", {})
    assert count(h2, backchain.achievers(h2), False, budget=None).nodes == 16_190_394
    assert _check(h2, True)[0].nodes == 27_182


def _chain(tmp_path, depth: int, width: int):
    """Goal c0; each c(i) has ``width`` achievers, each needing c(i+1): a tree of
    about width**depth nodes with one distinct subtree per level."""
    text = ["btmc: 1", "name: chain", "conditions:"] + ["  c%d: C%d" % (i, i) for i in range(depth + 1)]
    text += ["goals: [c0]", "actions:"]
    for i in range(depth):
        for k in range(width):
            text += ["  a%d_%d:" % (i, k), "    pre: [c%d]" % (i + 1), "    post: [c%d]" % i]
    path = tmp_path / "chain.yaml"
    path.write_text("\n".join(text) + "\n")
    return load(str(path))


def _chain_size(depth: int, width: int) -> int:
    size = 1                                   # c(depth): no achiever, a leaf
    for _ in range(depth):
        size = 2 + width * (2 + size)          # Fallback, condition; per option Sequence, action
    return 1 + size                            # the root Sequence


def test_huge_count_is_exact(tmp_path):
    small = _chain(tmp_path, 4, 3)
    assert _check(small, False)[0].nodes == _chain_size(4, 3) == len(backchain.build(small, None))
    big = _chain(tmp_path, 20, 5)
    c = count(big, backchain.achievers(big), False)
    assert c.exact and c.subtrees == 20
    assert c.nodes == _chain_size(20, 5) == 381_469_726_562_498        # 3.8e14 nodes
    with pytest.raises(ResourceLimit) as err:
        backchain.build(big)
    assert "a tree of 381,469,726,562,498 nodes, more than --max-nodes 1,000,000" in str(err.value)
    assert ("c19 (%s times), c18 (%s times)" % (format(5 ** 19, ","), format(5 ** 18, ","))
            in str(err.value))


@pytest.mark.parametrize("prune_dead", [False, True])
def test_budget_gives_a_lower_bound(prune_dead):
    m = _pddl("hanoi", "pfile2", {})
    exact = count(m, backchain.achievers(m), prune_dead, budget=None)
    for budget in (1, 10, 100, 300):
        c = count(m, backchain.achievers(m), prune_dead, budget=budget)
        assert not c.exact and c.subtrees >= budget
        assert 1 < c.nodes <= exact.nodes


def test_refusal_from_a_lower_bound():
    """Hanoi with one disc, grounded naively: about 8.7e12 nodes (the issue waited
    137 s for this refusal).  The budget stops the count; the lower bound is enough."""
    m = _pddl("hanoi", "pfile1", {"naive": True})
    c = count(m, backchain.achievers(m), False)
    assert not c.exact and c.nodes > 10 ** 11
    with pytest.raises(ResourceLimit) as err:
        backchain.build(m)
    text = str(err.value)
    assert "a tree of more than %s nodes (a lower bound" % format(c.nodes, ",") in text
    assert "without --naive-grounding" in text
    # pruned, the count stops at its budget too: no proof that --prune-dead shrinks it, so unnamed
    assert "--prune-dead" not in text


def _reach_by_search(g, i: int) -> int:
    """The definition: ``i`` and every literal its achievers' preconditions lead to."""
    seen, todo = {i}, [i]
    while todo:
        for a in g.ach[todo.pop()]:
            for p in g.pre[a]:
                if p not in seen:
                    seen.add(p)
                    todo.append(p)
    return sum(1 << p for p in seen)


@pytest.mark.parametrize("path", YAML, ids=os.path.basename)
def test_reach_masks_are_the_searches(path):
    """The condensation's masks (cycles included: blocksworld's achievers
    need each other) equal a search from each literal."""
    from btmc.treesize import LiteralGraph
    m = load(path)
    g = LiteralGraph(m, backchain.achievers(m))
    assert g.reach == [_reach_by_search(g, i) for i in range(2 * len(m.conditions))]


def test_reach_masks_on_pddl_with_cycles():
    from btmc.pddl import load_pddl
    from btmc.treesize import LiteralGraph
    m = load_pddl(os.path.join(FIX, "blocksworld", "domain.pddl"), os.path.join(FIX, "blocksworld",
                                                                                  "probBLOCKS-3-0.pddl"))
    g = LiteralGraph(m, backchain.achievers(m))
    assert any(g.reach[i] >> i and bin(g.reach[i]).count("1") > 1 for i in range(len(g.reach)))
    assert g.reach == [_reach_by_search(g, i) for i in range(2 * len(m.conditions))]
