"""py_trees 2.x export (btmc/export/pytrees.py): py_trees ticks like btmc."""

from __future__ import annotations

import os
import random
import subprocess
import sys

import pytest

from btmc.backchain import build
from btmc.export import pytrees as export_pytrees
from btmc.export.pytrees import to_py_trees_source
from btmc.model import load
from btmc.tree import tick

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SMALL = ["models/exclusive_goals.yaml", "models/mobile_manipulator.yaml", "models/fire_alarm.yaml",
         "models/door_dashed.yaml", "tests/fixtures/export/edge_cases.yaml"]


def tree_of(rel):
    return build(load(os.path.join(ROOT, rel)))


def all_states(tree, shuffle: bool):
    """Every state as a bit mask; shuffled, successive ticks jump between
    arbitrary states (py_trees must keep no memory between ticks)."""
    states = list(range(2 ** len(tree.model.conditions)))
    if shuffle:
        random.Random(6).shuffle(states)
    return states


def check_every_state(tree, root, state: dict, log: list, shuffle: bool) -> int:
    """Tick ``root`` once per state; returns how many states were compared."""
    py_trees = pytest.importorskip("py_trees")
    ids = list(tree.model.conditions)
    names = {"success": py_trees.common.Status.SUCCESS, "failure": py_trees.common.Status.FAILURE,
             "running": py_trees.common.Status.RUNNING}
    n = 0
    for s in all_states(tree, shuffle):
        for j, c in enumerate(ids):
            state[c] = bool(s >> j & 1)
        before = len(log)
        root.tick_once()
        want, k = tick(tree, s)
        assert root.status == names[want], (s, want)
        assert log[before:] == ([] if k is None else [k]), s
        n += 1
    return n


@pytest.mark.parametrize("rel", SMALL, ids=os.path.basename)
@pytest.mark.parametrize("shuffle", [False, True], ids=["ordered", "shuffled"])
def test_py_trees_ticks_like_btmc_on_every_state(rel, shuffle):
    pytest.importorskip("py_trees")
    tree = tree_of(rel)
    state = {c: False for c in tree.model.conditions}
    log: list[int] = []
    root = export_pytrees.to_py_trees(tree, state, log)
    assert root.btmc_log is log
    assert check_every_state(tree, root, state, log, shuffle) == 2 ** len(tree.model.conditions)


@pytest.mark.parametrize("rel", SMALL, ids=os.path.basename)
def test_generated_module_ticks_like_btmc_on_every_state(rel):
    pytest.importorskip("py_trees")
    tree = tree_of(rel)
    namespace: dict = {"__name__": "exported"}
    exec(compile(to_py_trees_source(tree), "exported.py", "exec"), namespace)
    assert namespace["CONDITIONS"] == tree.model.conditions
    state = {c: False for c in tree.model.conditions}
    log: list[int] = []
    root = namespace["create_root"](state, log)
    check_every_state(tree, root, state, log, shuffle=True)


def test_structure_memoryless_composites_and_selectors():
    py_trees = pytest.importorskip("py_trees")
    tree = tree_of("models/mobile_manipulator.yaml")
    root = export_pytrees.to_py_trees(tree, {c: False for c in tree.model.conditions})
    nodes = list(root.iterate())                 # depth first, children in order
    assert len(nodes) == len(tree)
    for i, node in enumerate(sorted(nodes, key=lambda b: dfs_index(tree, root, b))):
        assert node.name == tree.label(i)
    for node in nodes:
        if isinstance(node, py_trees.composites.Composite):
            assert node.memory is False
            assert type(node) in (py_trees.composites.Sequence, py_trees.composites.Selector)
    assert type(root) is py_trees.composites.Sequence
    assert type(root.children[0]) is py_trees.composites.Selector


def dfs_index(tree, root, behaviour) -> int:
    """Preorder position of ``behaviour`` under ``root`` (py_trees' iterate is post-order)."""
    order, stack = [], [root]
    while stack:
        b = stack.pop()
        order.append(b)
        stack.extend(reversed(getattr(b, "children", [])))
    return order.index(behaviour)


def test_actions_record_that_they_ran():
    pytest.importorskip("py_trees")
    tree = tree_of("models/mobile_manipulator.yaml")
    state = {c: False for c in tree.model.conditions}
    state["free_path_to_safe_area"] = True
    root = export_pytrees.to_py_trees(tree, state)
    root.tick_once()
    root.tick_once()
    (move,) = [b for b in root.iterate() if getattr(b, "action", None) == "move_to_safe_area"]
    assert move.ticks == 2 and move.node == 5
    assert root.btmc_log == [5, 5]
    state["in_safe_area"] = True                 # the completion shows as the post condition
    state["free_path_to_object"] = True
    root.tick_once()
    assert move.ticks == 2 and root.btmc_log == [5, 5, 16]      # Move to Object (node 16)


def test_generated_module_runs_as_a_script(tmp_path):
    pytest.importorskip("py_trees")
    tree = tree_of("models/mobile_manipulator.yaml")
    script = tmp_path / "mobile_manipulator_bt.py"
    script.write_text(to_py_trees_source(tree), encoding="utf-8")
    run = subprocess.run([sys.executable, str(script), "free_path_to_safe_area"],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip().splitlines()[-1] == "root: RUNNING | running action node: 5"
    bad = subprocess.run([sys.executable, str(script), "no_such"], capture_output=True, text=True,
                         timeout=60)
    assert bad.returncode == 1 and "unknown condition 'no_such'" in bad.stderr


def test_source_needs_no_py_trees_but_the_tree_does(monkeypatch):
    tree = tree_of("models/exclusive_goals.yaml")
    monkeypatch.setitem(sys.modules, "py_trees", None)       # import py_trees -> ImportError
    monkeypatch.setattr(export_pytrees, "_classes_cache", None)
    text = to_py_trees_source(tree)
    compile(text, "exported.py", "exec")
    assert "memory=False" in text and "Selector" in text
    with pytest.raises(export_pytrees.PyTreesMissing, match=r"pip install 'btmc\[pytrees\]'"):
        export_pytrees.to_py_trees(tree, {})
