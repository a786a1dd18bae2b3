"""docs/simulation.md does not lie: its example commands run with the exit
status they claim, and every name the pick_place world registers is
documented."""

from __future__ import annotations

import os
import re
import shlex

import pytest

from btmc.cli import main
from btmc.sim.worlds import pick_place

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), ".."))
DOC = os.path.join(ROOT, "docs", "simulation.md")


def _doc() -> str:
    with open(DOC, encoding="utf-8") as fh:
        return fh.read()


def _examples() -> list[tuple[list[str], int]]:
    """``(argv, expected exit status)`` of each ``python -m btmc`` line in
    the sh blocks (``# exit 1`` or ``# not reproduced`` means 1)."""
    out = []
    for block in re.findall(r"```sh\n(.*?)```", _doc(), re.S):
        for cmd in block.replace("\\\n", " ").splitlines():
            if not cmd.startswith("python -m btmc "):
                continue
            code, _, comment = cmd.partition("#")
            expect = 1 if ("exit 1" in comment or "not reproduced" in comment) else 0
            out.append((shlex.split(code)[3:], expect))
    return out


def test_the_docs_have_examples():
    cmds = [argv[0] for argv, _ in _examples()]
    assert cmds.count("simulate") >= 4 and cmds.count("replay") >= 4


@pytest.mark.parametrize("argv, expect", _examples(), ids=lambda v: " ".join(v) if isinstance(v, list) else str(v))
def test_example_runs_as_documented(argv, expect, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    argv = [str(tmp_path / a[4:]) if a.startswith("out/") else a for a in argv]
    assert main(argv + ["--no-gif"]) == expect
    if argv[0] == "replay":
        first = capsys.readouterr().out.splitlines()[0]
        assert first == ("confirmed" if expect == 0 else "not reproduced")


def test_every_registered_name_and_layout_key_is_documented():
    doc = _doc()
    reg = pick_place.REGISTRY
    for name in list(reg.predicates) + list(reg.controllers) + list(reg.events):
        assert "| `%s` |" % name in doc, name
    for key in pick_place.LAYOUT:
        assert "`%s`" % key in doc, key
    for key in pick_place.START_KEYS:
        assert "`%s=" % key in doc, key
