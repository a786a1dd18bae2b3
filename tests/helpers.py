"""Shared test helpers."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from btmc import backchain
from btmc.cli import main
from btmc.model import load

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODELS = os.path.join(ROOT, "models")


def model_path(name: str) -> str:
    return os.path.join(MODELS, name + ".yaml")


def tree_of(name: str):
    return backchain.build(load(model_path(name)))


def run_cli(capsys, *argv):
    """``btmc ARGV`` in-process: (exit status, stdout, stderr)."""
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def run_json(capsys, *argv):
    rc, out, err = run_cli(capsys, *argv)
    return rc, json.loads(out)


def run_subprocess(*argv, cwd=ROOT):
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-m", "btmc", *map(str, argv)], capture_output=True,
                          text=True, cwd=cwd, env=env)
