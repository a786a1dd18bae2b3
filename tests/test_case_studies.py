"""The case-study notebooks (issue 6, case_studies/README.md).

Every ``case_studies/NN_name.py`` (jupytext percent format) has a generated
``NN_name.ipynb`` with the same cells; every notebook runs headless under
nbclient in under a minute and shows the facts it claims, read back from the
``summary.json`` it writes into ``$BTMC_CASE_OUT`` (a temporary directory
here: the tests write nothing into the repository).

The kernel is ``python3``, resolved to a kernel spec written into a temporary
``JUPYTER_PATH`` that runs this interpreter (``sys.executable``), so the test
uses the virtual environment it runs in whatever kernels the user has
registered, and needs no ``ipykernel install``.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import pytest

jupytext = pytest.importorskip("jupytext", reason="the case studies need the notebooks extra")
nbformat = pytest.importorskip("nbformat", reason="the case studies need the notebooks extra")
nbclient = pytest.importorskip("nbclient", reason="the case studies need the notebooks extra")
pytest.importorskip("ipykernel", reason="the case studies need the notebooks extra")

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "case_studies"
SOURCES = sorted(CASES.glob("[0-9][0-9]_*.py"))
NAMES = [p.stem for p in SOURCES]
TIME_LIMIT = 60.0          # seconds per notebook, kernel start included


def test_every_case_study_is_there():
    assert NAMES == ["01_mobile_manipulator", "02_door_placements", "03_fire_alarm",
                     "04_flattened", "05_scaling"]
    notebooks = sorted(p.stem for p in CASES.glob("[0-9][0-9]_*.ipynb"))
    assert notebooks == NAMES, "every .py source needs its generated .ipynb and vice versa"
    readme = (CASES / "README.md").read_text(encoding="utf-8")
    for name in NAMES:
        assert name in readme, "%s is not described in case_studies/README.md" % name


def _cells(nb) -> list[tuple[str, str]]:
    return [(c.cell_type, c.source) for c in nb.cells]


@pytest.mark.parametrize("name", NAMES)
def test_notebook_in_sync_with_source(name):
    """The .ipynb is ``jupytext --to ipynb`` of the .py, cell by cell, with no stored outputs."""
    expected = jupytext.read(CASES / (name + ".py"))
    actual = nbformat.read(CASES / (name + ".ipynb"), as_version=4)
    assert _cells(actual) == _cells(expected), (
        "%s.ipynb is out of date: run  jupytext --update --to ipynb case_studies/%s.py"
        % (name, name))
    assert actual.metadata.get("kernelspec", {}).get("name") == "python3"
    for cell in actual.cells:
        if cell.cell_type == "code":
            assert not cell.outputs and cell.execution_count is None, \
                "%s.ipynb stores outputs: regenerate it from the .py" % name


@pytest.mark.parametrize("name", NAMES)
def test_source_runs_as_a_plain_script(name):
    """The percent-format source is valid Python too (``python case_studies/NN.py``):
    markdown cells are comments all the way down."""
    path = CASES / (name + ".py")
    compile(path.read_text(encoding="utf-8"), str(path), "exec")


def _snapshot() -> dict[str, float]:
    return {str(p.relative_to(CASES)): p.stat().st_mtime for p in CASES.rglob("*")}


@pytest.fixture(scope="module")
def kernel_env(tmp_path_factory):
    """A ``python3`` kernel spec for this interpreter, and Jupyter/IPython state kept in tmp."""
    base = tmp_path_factory.mktemp("jupyter")
    spec = base / "share" / "kernels" / "python3"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "Python 3 (btmc case studies)", "language": "python"}))
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("JUPYTER_PATH", str(base / "share"))
        mp.setenv("JUPYTER_RUNTIME_DIR", str(base / "runtime"))
        mp.setenv("IPYTHONDIR", str(base / "ipython"))
        mp.setenv("MPLBACKEND", "Agg")
        mp.setenv("BTMC_ROOT", str(ROOT))
        mp.setenv("PYDEVD_DISABLE_FILE_VALIDATION", "1")
        yield mp


def _execute(name: str, tmp_path: Path, mp) -> tuple[dict, Path, float]:
    out = tmp_path / "out"
    mp.setenv("BTMC_CASE_OUT", str(out))
    nb = nbformat.read(CASES / (name + ".ipynb"), as_version=4)
    before = _snapshot()
    t0 = time.monotonic()
    client = nbclient.NotebookClient(nb, kernel_name="python3", timeout=int(TIME_LIMIT),
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    seconds = time.monotonic() - t0
    assert _snapshot() == before, "running %s changed files under case_studies/" % name
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    for picture in summary.get("pictures", []) + ([summary["plot"]] if "plot" in summary else []):
        data = (out / picture).read_bytes()
        assert data.startswith(b"\x89PNG"), picture
    assert seconds < TIME_LIMIT, "%s took %.1f s (limit %.0f s)" % (name, seconds, TIME_LIMIT)
    return summary, out, seconds


def test_01_mobile_manipulator(tmp_path, kernel_env):
    s, out, _ = _execute("01_mobile_manipulator", tmp_path, kernel_env)
    assert s["tree_nodes"] == 32 and s["action_nodes"] == 7 and s["sum_tau"] == 91
    assert s["table_iii"] is True
    assert s["verdict"] == "verified"
    assert s["regions"] == {"D": 864, "S0": 144, "S0_AO": 528, "roa": 528, "S0_AO_in_roa": True}
    assert s["simulation"]["outcome"] == "success"
    assert s["simulation"]["after_slip"] == "grasp_object"          # the slip is rejected
    assert {"fig5_tree.png", "fig7_and_or.png", "trajectory_slip.png"} <= set(s["pictures"])


def test_02_door_placements(tmp_path, kernel_env):
    s, out, _ = _execute("02_door_placements", tmp_path, kernel_env)
    dashed, dotted = s["dashed"], s["dotted"]
    assert dashed["verdict"] == "violated"
    assert {"objective-acc", "acc-invariance", "convergence"} <= set(dashed["failed"])
    assert "empty_gripper <-> !object_in_gripper" in dashed["objective_acc_core"]
    assert dashed["replay"] == "confirmed" and dashed["replay_repeats"] >= 3
    assert sorted(dashed["lasso_nodes"]) == [17, 36]                  # Grasp / Drop
    assert s["table_iv"] == {"dashed": ["in_safe_area", "object_in_gripper"], "dotted": ["in_safe_area"]}
    assert dotted["verdict"] == "verified"
    assert 53 in dotted["dead_nodes"]
    assert dotted["simulation"] == "success"


def test_03_fire_alarm(tmp_path, kernel_env):
    s, out, _ = _execute("03_fire_alarm", tmp_path, kernel_env)
    assert s["verdict"] == "violated"
    assert "lasso" in s["counterexamples"]
    assert sorted(s["lasso_nodes"]) == [5, 16]                        # Move to Safe Area / Move to Object
    assert s["replay"] == "confirmed"
    assert s["switches"] >= 5
    assert s["distance_min"] < 0 < s["distance_max"]                  # on both sides of the boundary
    assert (out / "fire_alarm_distance.png").is_file()


def test_04_flattened(tmp_path, kernel_env):
    s, out, _ = _execute("04_flattened", tmp_path, kernel_env)
    assert s["teleo_reactive_failures"] >= 1
    assert "fails" in s["teleo_reactive"].values()
    assert s["verdict"] == "verified"
    assert s["tick_disagreements"]["green_and_red"] == 0
    assert s["completions"]["left"] == 0 and s["completions"]["right"] > 0


def test_05_scaling(tmp_path, kernel_env):
    s, out, _ = _execute("05_scaling", tmp_path, kernel_env)
    assert (out / "scaling.png").is_file()
    assert s["verdicts_as_expected"] is True
    assert s["spin_runs"] > 0
    assert s["btmc_largest"]["tree_nodes"] >= 3000


def test_05_reads_benchmark_results(tmp_path):
    """Case study 5's reader of ``benchmarks/results/*.jsonl`` (the records of
    ``benchmarks/spin_vs_btmc.py``, and flat ``{tool, tree_nodes, seconds}`` ones),
    run on a synthetic file: the repository may or may not hold results."""
    nb = jupytext.read(CASES / "05_scaling.py")
    cell = next(c.source for c in nb.cells if c.cell_type == "code" and "def read_results" in c.source)
    ns = {"json": json, "Path": Path}
    exec(compile(cell, "05_scaling.py:read_results", "exec"), ns)
    records = [
        {"kind": "machine", "cpu": "test"},
        {"kind": "row", "series": "grid", "conditions": 2, "tree_nodes": 6,
         "spin": {"tool": "spin", "verdict": "converges", "total_s": 1.1, "pan_s": 0.02, "reason": ""},
         "btmc": {"verdict": "verified", "wall_s": 0.4, "in_s": 0.01}, "explicit": None},
        {"kind": "row", "series": "conflict", "conditions": 31, "tree_nodes": 77,
         "spin": {"verdict": "error", "total_s": 198.0, "pan_s": 197.0, "reason": "memory bound"},
         "btmc": {"verdict": "violated", "wall_s": 0.5}, "explicit": None},
        {"kind": "row", "series": "grid", "conditions": 5460, "tree_nodes": 12000, "spin": None,
         "btmc": {"verdict": "verified", "wall_s": 9.0}, "explicit": None},
        {"kind": "row", "series": "models", "conditions": 11, "tree_nodes": 32,
         "spin": {"verdict": "converges", "total_s": 1.4}},
        {"tool": "spin", "tree_nodes": 10, "conditions": 4, "seconds": 1.2, "verdict": "converges"},
    ]
    path = tmp_path / "results.jsonl"
    path.write_text("\n".join(json.dumps(r) for r in records) + "\nnot json\n")
    got = ns["read_results"]([path])
    spin = [(e["tree_nodes"], e["seconds"], e["verdict"], e["conflict"]) for e in got if e["tool"] == "spin"]
    assert spin == [(6, 1.1, "converges", False), (77, 198.0, "error", True),
                    (12000, None, "not run", False), (10, 1.2, "converges", False)]
    btmc = [(e["tree_nodes"], e["seconds"]) for e in got if e["tool"] == "btmc"]
    assert btmc == [(6, 0.4), (77, 0.5), (12000, 9.0)]
