"""Model loading (model-format.md): every input-error class of the foundation
issue, with its exact message shape and exit status 2 (the full malformed
corpus is in test_malformed.py)."""

from __future__ import annotations

import re

import pytest

from btmc.formula import Lit
from btmc.model import load

from helpers import model_path, run_cli

GOOD = """btmc: 1
name: tiny
conditions:
  a: A
  b: B
constraints:
  - a -> b
goals: [a]
actions:
  get_a:
    pre: ['!b', b]
    post: [a]
    effects: [b]
    changes: [b]
    duration: 2
disturbances:
  lose_a:
    when: a & b
    effect: ['!a']
"""

# (name, replace old -> new in GOOD (or whole text), line, key, message fragment)
CASES = [
    ("not yaml", None, "a: [b\n", 2, "<file>", "not valid YAML"),
    ("missing version", ("btmc: 1\n", ""), None, 1, "btmc", "required key missing"),
    ("wrong version", ("btmc: 1", "btmc: 2"), None, 1, "btmc", "unsupported format version '2'"),
    ("unknown top key", ("goals: [a]", "goals: [a]\ncolour: red"), None, 9, "colour", "unknown key"),
    ("unknown action key", ("    duration: 2", "    duration: 2\n    speed: 3"), None, 16, "actions.get_a.speed",
     "unknown action key"),
    ("unknown id in pre", ("pre: ['!b', b]", "pre: ['!b', c]"), None, 11, "actions.get_a.pre", "unknown condition 'c'"),
    ("unknown id in post", ("post: [a]", "post: [z]"), None, 12, "actions.get_a.post", "unknown condition 'z'"),
    ("unknown id in effects", ("effects: [b]", "effects: [q]"), None, 13, "actions.get_a.effects", "unknown condition 'q'"),
    ("unknown id in changes", ("changes: [b]", "changes: [q]"), None, 14, "actions.get_a.changes", "unknown condition 'q'"),
    ("unknown id in goals", ("goals: [a]", "goals: [a, x]"), None, 8, "goals", "unknown condition 'x'"),
    ("unknown id in constraints", ("  - a -> b", "  - a -> x"), None, 7, "constraints", "unknown condition 'x' at column 6"),
    ("unknown id in disturbance when", ("when: a & b", "when: a & y"), None, 18, "disturbances.lose_a.when",
     "unknown condition 'y'"),
    ("unknown id in disturbance effect", ("effect: ['!a']", "effect: ['!w']"), None, 19, "disturbances.lose_a.effect",
     "unknown condition 'w'"),
    ("duplicate condition", ("  b: B\n", "  b: B\n  a: Again\n"), None, 6, "conditions.a", "duplicate id 'a'"),
    ("duplicate action", ("disturbances:", "  get_a:\n    post: [b]\ndisturbances:"), None, 16, "actions.get_a",
     "duplicate id 'get_a'"),
    ("malformed formula", ("  - a -> b", "  - a -> & b"), None, 7, "constraints", "column 6"),
    ("empty post", ("post: [a]", "post: []"), None, 12, "actions.get_a.post", "must not be empty"),
    ("literal and negation", ("effects: [b]", "effects: ['!a']"), None, 13, "actions.get_a.effects",
     "a and !a together in post + effects"),
    ("duration 0", ("duration: 2", "duration: 0"), None, 15, "actions.get_a.duration", "positive integer"),
    ("duration not an integer", ("duration: 2", "duration: 2.5"), None, 15, "actions.get_a.duration",
     "must be a positive integer, got '2.5'"),
    ("duration a string", ("duration: 2", "duration: two"), None, 15, "actions.get_a.duration", "positive integer"),
]


def _write(tmp_path, name, repl, whole):
    text = whole if whole is not None else GOOD.replace(*repl)
    assert whole is not None or text != GOOD, name
    p = tmp_path / (re.sub(r"\W+", "_", name) + ".yaml")
    p.write_text(text)
    return p


def test_good_model_loads(tmp_path):
    p = tmp_path / "good.yaml"
    p.write_text(GOOD)
    m = load(str(p))
    a = m.actions[0]
    assert a.pre == (Lit("b", False), Lit("b"))
    assert (a.post, a.effects, a.changes, a.duration) == ((Lit("a"),), (Lit("b"),), ("b",), 2)
    assert m.disturbances[0].effect == (Lit("a", False),)
    assert m.constraints[0].line == 7


@pytest.mark.parametrize("name,repl,whole,line,key,fragment", CASES, ids=[c[0] for c in CASES])
def test_input_error(capsys, tmp_path, name, repl, whole, line, key, fragment):
    p = _write(tmp_path, name, repl, whole)
    rc, out, err = run_cli(capsys, "tree", p)
    assert rc == 2 and out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    m = re.match(r"^(.*):(\d+): key '([^']*)': (.+)$", lines[0])
    assert m, lines[0]
    assert (m.group(1), int(m.group(2)), m.group(3)) == (str(p), line, key)
    assert fragment in m.group(4)


def test_unquoted_negative_literal_tag_is_read_as_negation(tmp_path):
    p = tmp_path / "tag.yaml"
    p.write_text(GOOD.replace("effect: ['!a']", "effect:\n      - !a"))
    assert load(str(p)).disturbances[0].effect == (Lit("a", False),)


def test_yaml_booleans_stay_condition_ids(tmp_path):
    p = tmp_path / "on.yaml"
    p.write_text("btmc: 1\nname: on\nconditions: {'on': On, 'no': No}\ngoals: [on]\n"
                 "actions: {x: {pre: [no], post: [on]}}\n")
    m = load(str(p))
    assert m.goals == (Lit("on"),) and m.actions[0].pre == (Lit("no"),)


@pytest.mark.parametrize("name", ["mobile_manipulator", "fire_alarm", "door_dashed", "door_dotted",
                                  "exclusive_goals"])
def test_shipped_models_load(name):
    m = load(model_path(name))
    assert m.name.replace("-", "_") == name
    assert len(m.sha256) == 64
