"""Smoke test of benchmarks/family.py: its two smallest sizes run and verify.

The benchmarks themselves are run by hand (docs/benchmarks.md); this only
keeps the script from rotting.  A few seconds."""

import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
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


def test_generated_family_sizes_are_as_stated(tmp_path):
    """benchmarks/gen_models.py family: the stated counts are the model's (and
    the tree's), for a few shapes including the conflict variant."""
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    import gen_models
    from btmc import backchain
    from btmc.model import load
    for m, d, b, p, conflict in ((4, 3, 2, 2, False), (1, 4, 2, 2, True), (3, 2, 1, 2, True), (25, 4, 1, 1, False)):
        path = tmp_path / "f.yaml"
        path.write_text(gen_models.family_text(m, d, b, p, conflict))
        model = load(str(path))
        sz = gen_models.family_sizes(m, d, b, p)
        tree = backchain.build(model)
        assert (len(model.conditions), len(model.actions), len(tree)) == \
            (sz["conditions"], sz["actions"], sz["tree_nodes"])
        assert sum(1 for a in model.actions if a.changes) == (1 if conflict else 0)


def test_chain_and_copies(tmp_path):
    sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
    import gen_models
    from btmc import backchain
    from btmc.model import load
    path = tmp_path / "c.yaml"
    path.write_text(gen_models.chain_text(50))
    tree = backchain.build(load(str(path)))
    assert len(tree) == 1 + 4 * 50 + 1 and tree.action_count == 50
    copies = tmp_path / "x.yaml"
    copies.write_text(gen_models.copies_text(os.path.join(ROOT, "models", "door_dotted.yaml"), 3))
    model = load(str(copies))
    assert len(model.conditions) == 3 * len(load(os.path.join(ROOT, "models", "door_dotted.yaml")).conditions)


def test_scaling_tiny(tmp_path):
    """benchmarks/scaling.py: two tiny chains and one family shape, this
    checkout under two names; the tables, the exponent row and the plot."""
    out, png = tmp_path / "s.jsonl", tmp_path / "s.png"
    script = os.path.join(ROOT, "benchmarks", "scaling.py")
    p = subprocess.run([sys.executable, script, "--code", "a=" + ROOT, "--code", "b=" + ROOT, "--chain", "260,520",
                        "--family", "1,1,1,1", "--work", str(tmp_path), "--out", str(out), "--plot", str(png)],
                       capture_output=True, text=True, timeout=300, env=dict(os.environ, BTMC_PYTHON=sys.executable))
    assert p.returncode == 0, p.stdout + p.stderr
    assert p.stdout.count("| verified |") == 6, p.stdout
    assert "| linear | a | 2 | 1,042-2,082 |" in p.stdout, p.stdout
    assert png.stat().st_size > 0
    assert len(out.read_text().splitlines()) == 7          # machine + 6 runs
    again = subprocess.run([sys.executable, script, "--report", str(out)], capture_output=True, text=True, timeout=120)
    assert again.returncode == 0 and again.stdout.count("| verified |") == 6, again.stdout + again.stderr
