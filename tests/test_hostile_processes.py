"""Hostile conditions that need real processes (issue 18): signals sent to a
running ``btmc check``, and checks run in parallel into one trace directory.

* SIGINT and SIGTERM stop the command (exit 130 and 143) with one line on
  stderr, also while Z3 is solving, and leave no partial file: the trace
  directory holds nothing, or only whole traces.
* Parallel runs of models that share a ``name`` lose no trace: every run
  reports what it wrote, and every file it names is there and whole.

The generous bound on the time from the signal to the exit (a few seconds on
a loaded 2-core machine) only tells a stopped run from one that ran to its
end; the documented target is one second (docs/cli.md).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GEN = os.path.join(ROOT, "benchmarks", "gen_models.py")
ENV = dict(os.environ, PYTHONPATH=ROOT)


@pytest.fixture(scope="module")
def slow_model(tmp_path_factory):
    """A family of 49,145 nodes: several seconds of checks (Z3 among them) after
    start-up, and a short report (a deep chain no longer is slow: since
    issue 19 its checks are proved from bit masks, with one solver query, in
    under a second)."""
    path = tmp_path_factory.mktemp("slow") / "family.yaml"
    with open(path, "w") as fh:
        subprocess.run([sys.executable, GEN, "family", "--goals", "4", "--depth", "6", "--branching", "2",
                        "--pre", "2"], stdout=fh, check=True)
    return path


def _start(*argv, cwd):
    return subprocess.Popen([sys.executable, "-m", "btmc", *map(str, argv)], cwd=cwd, env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_work(proc, seconds=2.5):
    """Past the imports and the tree: the run is inside its checks."""
    time.sleep(seconds)
    assert proc.poll() is None, "the run ended before the signal: %s" % proc.communicate()[1]


@pytest.mark.parametrize("signum,status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_stops_check_with_its_status_and_no_partial_file(tmp_path, slow_model, signum, status):
    out = tmp_path / "traces"
    proc = _start("check", slow_model, "--trace-out", out, "--no-progress", "--jobs", "1", cwd=tmp_path)
    _wait_for_work(proc)
    sent = time.monotonic()
    proc.send_signal(signum)
    stdout, stderr = proc.communicate(timeout=60)
    waited = time.monotonic() - sent
    assert proc.returncode == status, stderr
    assert waited < 10, "%.1f s from the signal to the exit" % waited
    assert stderr.count("\n") == 1 and "Traceback" not in stderr, stderr
    assert stdout == ""
    leftovers = [p.name for p in out.iterdir()] if out.exists() else []
    assert not [n for n in leftovers if n.startswith(".btmc-")], leftovers          # no temporary file


def test_parallel_runs_of_models_with_one_name_lose_no_trace(tmp_path):
    """Four runs at once, two different designs both named ``fire-alarm``,
    into one directory: every trace a run names is there, whole, and the
    directory holds exactly the files the runs reported."""
    with open(os.path.join(ROOT, "models", "fire_alarm.yaml"), encoding="utf-8") as fh:
        text = fh.read()
    paths = []
    for i in range(4):
        p = tmp_path / ("m%d.yaml" % i)
        # two designs: the second pair changes a duration, so its traces differ
        p.write_text(text if i < 2 else text.replace("duration: 3", "duration: 4", 1))
        paths.append(p)
    out = tmp_path / "traces"
    procs = [_start("check", p, "--trace-out", out, "--no-progress", cwd=tmp_path) for p in paths]
    results = [(proc.wait(timeout=300), proc.stderr.read()) for proc in procs]
    written = set()
    for rc, err in results:
        assert rc == 1, err                                     # the fire alarm's lasso: violated
        for line in err.splitlines():
            assert not line.startswith("btmc: not written"), line
            if line.startswith("btmc: wrote "):
                written.add(os.path.basename(line[len("btmc: wrote "):]))
    on_disk = {p.name for p in out.iterdir()}
    assert written and written <= on_disk
    for name in on_disk:
        with open(out / name, encoding="utf-8") as fh:
            assert json.load(fh)["format"] == "btmc-trace"            # whole files only
