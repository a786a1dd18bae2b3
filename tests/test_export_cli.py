"""``btmc export`` (btmc/export/commands.py): formats, options, errors."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

from btmc.backchain import build                      # noqa: E402
from btmc.cli import main                             # noqa: E402
from btmc.export import picture                       # noqa: E402
from btmc.export.btcpp import from_btcpp, to_btcpp    # noqa: E402
from btmc.export.pytrees import to_py_trees_source    # noqa: E402
from btmc.model import load                           # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MM = os.path.join(ROOT, "models", "mobile_manipulator.yaml")
CLASH = os.path.join(ROOT, "tests", "fixtures", "export", "name_clash.yaml")
FIG6 = "in_safe_area,free_path_to_safe_area,object_in_gripper,free_path_to_object,free_path_to_goal"


def run(capsysbinary, *argv):
    code = main(["export", *argv])
    out, err = capsysbinary.readouterr()
    return code, out, err.decode("utf-8")


def test_btcpp_to_stdout_round_trips(capsysbinary):
    code, out, err = run(capsysbinary, MM, "--to", "btcpp")
    assert code == 0 and err == ""
    tree = build(load(MM))
    assert out.decode("utf-8") == to_btcpp(tree)
    assert from_btcpp(out.decode("utf-8"), tree.model).to_json() == tree.to_json()


def test_py_trees_writes_the_module(tmp_path, capsysbinary):
    target = tmp_path / "bt.py"
    code, out, err = run(capsysbinary, MM, "--to", "py_trees", "-o", str(target))
    assert (code, out, err) == (0, b"", "")
    assert target.read_text(encoding="utf-8") == to_py_trees_source(build(load(MM)))


@pytest.mark.parametrize("fmt, magic", [("svg", b"<?xml"), ("png", b"\x89PNG"), ("dot", b"digraph")])
def test_pictures_to_files(tmp_path, capsysbinary, fmt, magic):
    target = tmp_path / ("tree." + fmt)
    code, out, err = run(capsysbinary, MM, "--to", fmt, "--state", FIG6, "--acc", "-o", str(target))
    assert (code, out, err) == (0, b"", "")
    data = target.read_bytes()
    assert data.startswith(magic)
    if fmt == "svg":
        tree = build(load(MM))
        from btmc.export.witness import parse_state
        assert data == picture.render(tree, "svg", parse_state(tree.model, FIG6), acc=True)
        ET.fromstring(data)
    if fmt == "dot":
        assert b"ACC: In Safe Area, Object in Gripper" in data
        assert data.count(b'peripheries="2"') == 2


def test_btcpp_acc_comments(capsysbinary):
    code, out, _ = run(capsysbinary, MM, "--to", "btcpp", "--acc")
    assert code == 0 and b"<!-- ACC: In Safe Area, Object in Gripper -->" in out


@pytest.mark.parametrize("argv, fragment", [
    (["--to", "svg", "--state", "bogus"], "--state: unknown condition 'bogus'"),
    (["--to", "png", "--state", "near_goal"], "--state: the state violates constraint"),
    (["--to", "btcpp", "--state", "in_safe_area"], "--state applies to --to dot, svg or png"),
    (["--to", "py_trees", "--acc"], "--acc applies to"),
    (["--to", "dot", "--renderer", "dot"], "--renderer applies to --to svg or png"),
    (["--to", "pdf"], "invalid choice: 'pdf'"),
])
def test_errors_are_one_line_exit_2_and_write_nothing(tmp_path, capsysbinary, argv, fragment):
    target = tmp_path / "out"
    code, out, err = run(capsysbinary, MM, *argv, "-o", str(target))
    assert code == 2 and out == b""
    assert err.count("\n") == 1 and fragment in err
    assert os.listdir(tmp_path) == []


def test_name_clash_is_exit_2(tmp_path, capsysbinary):
    code, out, err = run(capsysbinary, CLASH, "--to", "btcpp", "-o", str(tmp_path / "x.xml"))
    assert code == 2 and out == b"" and os.listdir(tmp_path) == []
    assert err == ("btmc export: condition 'near_goal' and action 'is_near_goal' both export as "
                   "BehaviorTree.CPP node 'IsNearGoal'; rename one of them\n")


def test_model_error_is_exit_2(tmp_path, capsysbinary):
    bad = tmp_path / "bad.yaml"
    bad.write_text("btmc: 1\nname: x\n")
    code, out, err = run(capsysbinary, str(bad), "--to", "btcpp")
    assert code == 2 and out == b"" and err.startswith(str(bad) + ":")


def test_max_nodes_stops_before_writing(tmp_path, capsysbinary):
    code, out, err = run(capsysbinary, MM, "--to", "svg", "--max-nodes", "5", "-o",
                         str(tmp_path / "t.svg"))
    assert code == 3 and os.listdir(tmp_path) == [] and "--max-nodes" in err


class _Terminal:
    """A stdout that says it is a terminal."""

    def __init__(self):
        self.written = []

    def isatty(self):
        return True

    def write(self, text):
        self.written.append(text)

    def flush(self):
        pass


def test_png_refuses_a_terminal(monkeypatch, capsys):
    fake = _Terminal()
    monkeypatch.setattr(sys, "stdout", fake)
    code = main(["export", MM, "--to", "png"])
    err = capsys.readouterr().err
    assert code == 2 and fake.written == []
    assert err == ("btmc export: refusing to write a binary PNG to a terminal; use -o FILE or "
                   "redirect stdout\n")


def test_png_to_a_pipe():
    env = dict(os.environ, PYTHONPATH=ROOT, MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-m", "btmc", "export", MM, "--to", "png"],
                          capture_output=True, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(b"\x89PNG\r\n\x1a\n")


@pytest.mark.skipif(shutil.which("dot") is not None, reason="Graphviz dot is installed")
def test_renderer_dot_without_graphviz_warns_and_uses_the_builtin(tmp_path, capsysbinary):
    target = tmp_path / "t.svg"
    code, out, err = run(capsysbinary, MM, "--to", "svg", "--renderer", "dot", "-o", str(target))
    assert code == 0
    assert err == "btmc: warning: Graphviz 'dot' is not installed; using the built-in renderer\n"
    assert target.read_bytes() == picture.render(build(load(MM)), "svg")


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz dot is not installed")
def test_renderer_dot_uses_graphviz(tmp_path, capsysbinary):
    target = tmp_path / "t.svg"
    code, _, err = run(capsysbinary, MM, "--to", "svg", "--renderer", "dot", "-o", str(target))
    assert code == 0 and err == ""
    assert b"Generated by graphviz" in target.read_bytes()



HOSTILE = "\n".join([
    "btmc: 1",
    "name: 'odd \"\"\" name -- <x>'",
    "conditions:",
    "  door_open: 'Door -- \"open\" --> <now> & \\ ok'",
    "  key: \"Key\\x01 held\\u2028x\"",
    "goals: [door_open]",
    "actions:",
    "  open:",
    "    label: \"Open \'\'\' --> \\\"door\\\"\"",
    "    pre: ['!key']",
    "    post: [door_open]",
    ""])


def test_labels_that_look_like_markup_or_code(tmp_path, capsysbinary):
    """Quotes, --, -->, <, &, backslashes and control characters in names and
    labels keep every output well formed (XML, Python, SVG)."""
    model_file = tmp_path / "hostile.yaml"
    model_file.write_text(HOSTILE, encoding="utf-8")
    tree = build(load(str(model_file)))
    assert tree.model.name == 'odd """ name -- <x>'
    assert tree.model.conditions["key"] == "Key\x01 held\u2028x"
    extra = {"btcpp": ["--acc"], "py_trees": [], "dot": ["--acc", "--state", ""],
             "svg": ["--acc", "--state", ""]}
    outputs = {}
    for fmt, more in extra.items():
        code, out, err = run(capsysbinary, str(model_file), "--to", fmt, *more)
        assert code == 0, err
        outputs[fmt] = out
    doc = ET.fromstring(outputs["btcpp"])
    assert doc.find("BehaviorTree").get("ID") == "OddNameX"
    assert from_btcpp(outputs["btcpp"].decode("utf-8"), tree.model).to_json() == tree.to_json()
    namespace: dict = {"__name__": "hostile"}
    exec(compile(outputs["py_trees"], "hostile.py", "exec"), namespace)
    assert namespace["CONDITIONS"] == tree.model.conditions
    ET.fromstring(outputs["svg"])
