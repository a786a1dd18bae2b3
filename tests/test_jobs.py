"""``--jobs N``: the per-node queries shared between forked worker processes
give the statuses and failing nodes of one process (btmc.query_jobs.parallel)."""

from __future__ import annotations

import glob
import os

import pytest

from btmc import backchain, premises, queries
from btmc.model import load

from helpers import MODELS, run_json

SHIPPED = sorted(glob.glob(os.path.join(MODELS, "*.yaml")))


def outcome(report) -> dict:
    return {cid: (r.status, sorted((f.node, getattr(f.witness, "option", None)) for f in r.failures))
            for cid, r in report.checks.items()}


@pytest.mark.parametrize("path", SHIPPED, ids=os.path.basename)
def test_workers_agree_with_one_process(path, monkeypatch):
    tree = backchain.build(load(path))
    one = premises.run(tree)
    monkeypatch.setattr(queries, "PARALLEL_MIN", 1)     # small models: split even a handful of items
    monkeypatch.setattr(queries, "BATCH", 2)
    calls = []
    parallel = queries.parallel
    monkeypatch.setattr(queries, "parallel", lambda *a: calls.append(a[1]) or parallel(*a))
    two = premises.run(backchain.build(load(path)), jobs=2)
    assert outcome(two) == outcome(one)
    assert two.dead_nodes == one.dead_nodes
    assert calls or one.stats["batch"] == 0             # every batched check went to the workers


def test_check_jobs_option(capsys):
    rc, d1 = run_json(capsys, "check", os.path.join(MODELS, "door_dashed.yaml"), "--json", "--jobs", "1")
    rc2, d2 = run_json(capsys, "check", os.path.join(MODELS, "door_dashed.yaml"), "--json", "--jobs", "2")
    assert rc == rc2 == 1 and d1["verdict"] == d2["verdict"] == "violated"
    assert {c: v["status"] for c, v in d1["checks"].items()} == {c: v["status"] for c, v in d2["checks"].items()}
