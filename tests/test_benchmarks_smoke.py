"""Smoke test of benchmarks/family.py: its two smallest sizes run and verify.

The benchmarks themselves are run by hand (docs/benchmarks.md); this only
keeps the script from rotting.  A few seconds."""

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GEN = os.path.normpath(os.path.join(ROOT, "..", "shared", "bench", "gen_family.py"))


@pytest.mark.skipif(not os.path.exists(GEN), reason="../shared/bench/gen_family.py not available")
def test_family_tiny(tmp_path):
    out = tmp_path / "r.jsonl"
    p = subprocess.run([sys.executable, os.path.join(ROOT, "benchmarks", "family.py"), "--sizes", "tiny",
                        "--no-snapshot", "--timeout", "60", "--work", str(tmp_path), "--out", str(out)],
                       capture_output=True, text=True, timeout=120,
                       env=dict(os.environ, BTMC_PYTHON=sys.executable))
    assert p.returncode == 0, p.stdout + p.stderr
    assert p.stdout.count("| verified | theorem-1 |") == 2, p.stdout
    assert "| violated |" in p.stdout, p.stdout
    assert len(out.read_text().splitlines()) == 4      # machine + 3 runs
