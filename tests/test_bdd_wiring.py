"""The bdd engine wired into ``btmc check`` (issue 14): ``--engine auto`` by
predicted cost, ``--regions auto`` past the explicit tables, ``from-initial``
on BDDs (btmc.engines.bdd_initial) against the explicit search
(btmc.initial), and ``--premises bdd`` against the Z3 premises."""

from __future__ import annotations

import glob
import os

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from btmc import backchain, trace, verdict
from btmc.engines import bdd_initial
from btmc.engines.explicit import explicit
from btmc.errors import ResourceLimit
from btmc.formula import Lit, conj
from btmc.initial import check as explicit_initial, initial_states
from btmc.model import load
from btmc.semantics import bit_predicate
from btmc.vocabulary import Status

from helpers import ROOT, run_json
from modelgen import chained_models, models

EXAMPLES = int(os.environ.get("BTMC_EXAMPLES", "200"))
GEN_MODELS = os.path.join(ROOT, "benchmarks", "gen_models.py")
INITIAL = sorted(p for p in glob.glob(os.path.join(ROOT, "tests", "models", "initial", "*.yaml"))
                 if not p.endswith("unsatisfiable.yaml"))
SETTINGS = dict(deadline=None, suppress_health_check=list(HealthCheck))


def _gen(tmp_path, *argv) -> str:
    import subprocess
    import sys
    out = tmp_path / ("-".join(argv).replace("--", "") + ".yaml")
    with open(out, "w") as fh:
        subprocess.run([sys.executable, GEN_MODELS, *argv], stdout=fh, check=True)
    return str(out)


# -- from-initial: bdd against the explicit search -----------------------------------------------

def _same_from_initial(tree) -> None:
    """Both ways give the same status, counts and longest run; every run the
    bdd way shows starts in I at counter 0 and validates."""
    e, b = explicit_initial(tree), bdd_initial.check(tree)
    assert b.status == e.status and b.bound == e.bound and b.by == "bdd"
    for key in ("initial_states", "in_S0_AO"):
        assert b.extra[key] == e.extra[key], key
    init = bit_predicate(tree.model, tree.model.initial)
    runs = [f.witness.trace for f in b.failures]
    if e.status == Status.HOLDS:
        assert b.longest == e.longest and b.extra["pairs"] == e.extra["pairs"]
        assert len(b.extra["witness"]["steps"]) == b.longest + 1
        assert not b.failures
    else:
        assert len(b.failures) == 1 and "witness" not in b.extra
    for tr in runs:
        assert trace.validate(tr, tree) == []
        assert init(tr.steps[0].state) and tr.steps[0].counter == 0


@pytest.mark.parametrize("path", INITIAL, ids=[os.path.basename(p) for p in INITIAL])
def test_from_initial_bdd_agrees_with_explicit_on_the_initial_models(path):
    _same_from_initial(backchain.build(load(path)))


def _random_initial(model, data):
    names = list(model.conditions)
    cs = data.draw(st.lists(st.sampled_from(names), unique=True, max_size=len(names)))
    lits = [Lit(c, data.draw(st.booleans())) for c in cs]
    model.initial = conj(l.formula() for l in lits)
    model.initial_text = str(model.initial)
    try:
        tree = backchain.build(model, max_nodes=2000)
    except ResourceLimit:
        return None
    assume(initial_states(model))
    return tree


@settings(max_examples=EXAMPLES, **SETTINGS)
@given(st.one_of(models(max_conditions=7, max_actions=5), chained_models(7, 5)), st.data())
def test_from_initial_bdd_agrees_with_explicit_on_random_models(model, data):
    tree = _random_initial(model, data)
    if tree is not None:
        _same_from_initial(tree)


def test_auto_from_initial_moves_to_bdds_past_the_pair_cap(tmp_path, monkeypatch):
    """gen_models.py stages: 2^(stages x noise) states reachable from one start;
    with the explicit search capped below them, ``--engine auto`` answers on
    BDDs, as the uncapped search does."""
    tree = backchain.build(load(_gen(tmp_path, "stages", "--stages", "3", "--noise", "3")))
    ref = explicit_initial(tree)
    monkeypatch.setattr(verdict, "FROM_INITIAL_EXPLICIT_PAIRS", 100)
    got = verdict.run(tree).checks["from-initial"]
    assert ref.status == got.status == Status.HOLDS and got.by == "bdd" and ref.by is None
    assert got.longest == ref.longest and got.extra["pairs"] == ref.extra["pairs"] > 100
    explicit_only = verdict.run(tree, verdict.Options(engine="explicit")).checks["from-initial"]
    assert explicit_only.status == Status.HOLDS and explicit_only.by is None     # never on BDDs


# -- --engine auto and --regions auto --------------------------------------------------------------

def test_twenty_conditions_get_their_regions_by_default(tmp_path, capsys):
    """The issue's case: 20 conditions, every premise holds; the default check
    now reports the regions, computed on BDDs (the explicit tables are
    predicted slower)."""
    path = _gen(tmp_path, "family", "--goals", "4", "--depth", "1", "--branching", "2", "--pre", "2")
    rc, d = run_json(capsys, "check", path, "--json", "--no-progress")
    assert rc == 0 and d["verdict"] == "verified" and d["tree"]["conditions"] == 20
    assert d["stats"]["engine"] == "bdd" and d["stats"]["engine_choice"]["engine"] == "bdd"
    assert d["checks"]["convergence"]["by"] == "theorem-1" and d["checks"]["convergence"]["confirmed_by"] == "bdd"
    assert d["regions"]["D"] == 2 ** 20 and d["regions"]["S0_AO_in_roa"] is True
    assert d["stats"]["bdd"]["peak_nodes"] > 0
    choice = d["stats"]["engine_choice"]
    assert set(choice) == {"engine", "reason", "regions", "premises", "predicted_s"}
    assert choice["predicted_s"]["bdd"] < choice["predicted_s"]["explicit"]


def test_a_regions_only_run_is_cut_at_twice_its_prediction(tmp_path, capsys, monkeypatch):
    """When every premise holds, the regions are extra: a run for them alone
    stops at REGIONS_ONLY_FACTOR times its predicted seconds (here 0: at
    once), the verdict stays Theorem 1's, and the text says the regions were
    not computed and how to get them."""
    path = _gen(tmp_path, "family", "--goals", "4", "--depth", "1", "--branching", "2", "--pre", "2")
    monkeypatch.setattr(verdict, "REGIONS_ONLY_FACTOR", 0)
    monkeypatch.setattr(verdict, "REGIONS_ONLY_MIN_S", 0.0)
    rc, d = run_json(capsys, "check", path, "--json", "--no-progress")
    assert rc == 0 and d["verdict"] == "verified" and d["regions"] is None
    assert d["checks"]["convergence"]["by"] == "theorem-1" and d["checks"]["convergence"].get("confirmed_by") is None
    from btmc.cli import main
    assert main(["check", path, "--no-progress"]) == 0
    assert "regions: not computed (bdd engine: the time budget ran out; --regions always computes them)" \
        in capsys.readouterr().out


def test_auto_regions_equal_the_explicit_engines(tmp_path):
    """Where auto picks the BDDs, their regions are the explicit engine's."""
    tree = backchain.build(load(_gen(tmp_path, "family", "--goals", "2", "--depth", "2", "--branching", "1",
                                     "--pre", "2", "--conflict")))
    rep = verdict.run(tree, verdict.Options(engine="bdd"))
    ref = explicit(tree)
    assert rep.convergence.regions.to_json() == {**ref.regions.to_json(),
                                                 "roa_within_bound": rep.convergence.regions.roa_within_bound}
    assert rep.checks["convergence"].status == ref.status


def test_small_models_keep_the_explicit_engine(capsys):
    rc, d = run_json(capsys, "check", os.path.join(ROOT, "models", "fire_alarm.yaml"), "--json", "--no-progress")
    assert d["stats"]["engine"] == "explicit" and d["stats"]["engine_choice"]["engine"] == "explicit"
    assert "within 1 s" in d["stats"]["engine_choice"]["reason"]


def test_the_text_report_names_the_engine_and_why(tmp_path, capsys):
    from helpers import run_cli
    path = _gen(tmp_path, "family", "--goals", "4", "--depth", "2", "--branching", "1", "--pre", "2")
    rc, out, _ = run_cli(capsys, "check", path, "--no-progress")
    assert rc == 0
    assert "engine: bdd (the explicit tables cannot hold 28 conditions; bdd predicted" in out
    assert "regions: |D| = 268435456" in out


# -- --premises bdd ------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["fire_alarm", "door_dashed", "mobile_manipulator"])
def test_premises_bdd_gives_the_z3_statuses(name, capsys):
    path = os.path.join(ROOT, "models", name + ".yaml")
    _, z3 = run_json(capsys, "check", path, "--json", "--no-progress", "--premises", "z3")
    _, got = run_json(capsys, "check", path, "--json", "--no-progress", "--premises", "bdd")
    assert got["stats"]["premises"] == "bdd" and got["verdict"] == z3["verdict"]
    for cid, res in z3["checks"].items():
        assert got["checks"][cid]["status"] == res["status"], cid
        assert [f["node"] for f in got["checks"][cid]["failures"]] == [f["node"] for f in res["failures"]], cid
    assert got["dead_nodes"] == z3["dead_nodes"] and got["disturbances"] == z3["disturbances"]


def test_a_failed_premise_lets_guided_search_answer_before_costly_bdds(tmp_path, capsys):
    """340 conditions, a lasso (--conflict): the BDDs are predicted to take
    tens of seconds, so the cheap search from the failed premises' witnesses
    runs first and its counterexample (validated) is the answer."""
    from helpers import run_cli
    path = _gen(tmp_path, "family", "--goals", "4", "--depth", "3", "--branching", "2", "--pre", "2", "--conflict")
    rc, d = run_json(capsys, "check", path, "--json", "--no-progress")
    assert rc == 1 and d["checks"]["convergence"]["status"] == "fails" and d["checks"]["convergence"]["by"] == "guided"
    assert d["stats"]["engine"] == "guided" and d["stats"]["engine_choice"]["engine"] == "bdd"
    assert d["stats"]["engine_choice"]["predicted_s"]["bdd"] > 1
    rc, out, _ = run_cli(capsys, "check", path, "--no-progress")
    assert "engine: guided (a search from the failed premises' witnesses found the counterexample before the bdd" in out
