"""Fuzzing the formula parser and the model loader (issue 8, "Malformed input").

Properties:

* ``btmc.formula_parse.parse`` on token soups, arbitrary text and mutated valid
  formulas either returns a formula or raises :class:`FormulaError` whose
  column is within ``1 .. len(text) + 1`` and is named in the message -- never
  another exception.  Valid formulas round-trip: ``parse(to_text(f))`` evaluates
  like ``f`` on all 32 assignments of its 5 variables, and ``to_text`` is a fixed
  point after one round.
* ``btmc.model.load`` on random mutations of the shipped models and of the
  valid corpus (keys deleted, duplicated, retyped; lines and bytes flipped,
  inserted, truncated) either loads or raises :class:`InputError` with a line
  inside the file, a non-empty key and a one-line message -- never another
  exception; and ``btmc tree`` on the same file exits 0, 2 or 3, never 4.

The number of examples per property is modest by default (CI: the whole file
in ~30 s on 2 cores).  ``BTMC_FUZZ_EXAMPLES`` sets it, e.g. 10,000 examples per
property::

    BTMC_FUZZ_EXAMPLES=10000 python -m pytest tests/test_fuzz_input.py -q -p no:cacheprovider
"""

from __future__ import annotations

import atexit
import contextlib
import glob
import io
import itertools
import os
import re
import shutil
import tempfile

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from btmc import cli
from btmc.errors import InputError
from btmc.formula import (CLOSURE_DEPTH, FALSE, TRUE, And, Const, FormulaError, Iff, Implies, Not, Or,
                          Var, compile_python, evaluate, to_text, variables)
from btmc.formula_parse import parse
from btmc.model import Model, load

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

_N = int(os.environ.get("BTMC_FUZZ_EXAMPLES", "0") or 0)


def fuzz(default: int):
    """Hypothesis settings: ``default`` examples, or ``BTMC_FUZZ_EXAMPLES``."""
    return settings(max_examples=_N or default, deadline=None, derandomize=not _N,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much])


# ---------------------------------------------------------------------------
# Formulas
# ---------------------------------------------------------------------------

NAMES = ("a", "b", "c", "d", "e")
ASSIGNMENTS = [dict(zip(NAMES, bits)) for bits in itertools.product((False, True), repeat=len(NAMES))]
TOKENS = list(NAMES) + ["true", "false", "!", "&", "|", "->", "<->", "(", ")", " ", "  ", "\t", "\n",
                        "-", "<", ">", "=", "~", "^", "'", '"', "A", "1", "ab_1", "zz", "größe", "🤖",
                        "and", "not", "&&", "||", "<-", "\x00", "\u2028", "_"]


def reference(f, state) -> bool:
    """An independent (recursive) evaluator for small formulas."""
    if isinstance(f, Const):
        return f.value
    if isinstance(f, Var):
        return state[f.name]
    kids = [reference(c, state) for c in f.children]
    if isinstance(f, Not):
        return not kids[0]
    if isinstance(f, And):
        return all(kids)
    if isinstance(f, Or):
        return any(kids)
    if isinstance(f, Implies):
        return (not kids[0]) or kids[1]
    return kids[0] == kids[1]


def check_parse(text: str, known=NAMES):
    """The parser's contract on any text: a formula over ``known`` or a FormulaError with a column."""
    try:
        f = parse(text, known)
    except FormulaError as exc:
        assert 1 <= exc.column <= len(text) + 1, (text, exc.column, exc.message)
        assert "column %d" % exc.column in exc.message, (text, exc.message)
        assert exc.message and "\n" not in exc.message
        return None
    assert variables(f) <= set(known)
    again = parse(to_text(f), known)
    for state in ASSIGNMENTS:
        assert evaluate(again, state) == evaluate(f, state) == reference(f, state)
    return f


soups = st.lists(st.one_of(st.sampled_from(TOKENS), st.text(max_size=3)), max_size=40).map("".join)


@fuzz(300)
@given(soups)
def test_token_soup(text):
    check_parse(text)
    try:
        parse(text)                              # without a vocabulary: any identifier
    except FormulaError as exc:
        assert 1 <= exc.column <= len(text) + 1 and "column %d" % exc.column in exc.message


@fuzz(200)
@given(st.text(max_size=80))
def test_arbitrary_text(text):
    check_parse(text)


def _ast(leaves):
    return st.recursive(
        leaves,
        lambda sub: st.one_of(
            sub.map(Not),
            st.lists(sub, min_size=2, max_size=4).map(And),
            st.lists(sub, min_size=2, max_size=4).map(Or),
            st.tuples(sub, sub).map(lambda p: Implies(*p)),
            st.tuples(sub, sub).map(lambda p: Iff(*p)),
        ),
        max_leaves=25)


formulas = _ast(st.one_of(st.sampled_from(NAMES).map(Var), st.sampled_from([TRUE, FALSE])))


@fuzz(300)
@given(formulas)
def test_valid_formulas_round_trip(f):
    text = to_text(f)
    g = parse(text, NAMES)
    for state in ASSIGNMENTS:
        assert evaluate(g, state) == reference(f, state), (text, state)
    assert to_text(g) == text


@fuzz(300)
@given(formulas, st.lists(st.tuples(st.sampled_from(["delete", "insert", "replace"]), st.integers(0, 10_000),
                                    st.sampled_from(TOKENS)), min_size=1, max_size=4))
def test_mutated_formulas(f, edits):
    text = to_text(f)
    for op, where, token in edits:
        i = where % (len(text) + 1)
        if op == "delete":
            text = text[:i] + text[i + 1:]
        elif op == "insert":
            text = text[:i] + token + text[i:]
        else:
            text = text[:i] + token + text[i + len(token):]
    check_parse(text)


@fuzz(100)
@given(formulas, st.integers(CLOSURE_DEPTH // 2, 3 * CLOSURE_DEPTH))
def test_deep_formulas_compile_like_shallow_ones(f, pairs):
    """Past CLOSURE_DEPTH compile_python switches to a loop: same truth table."""
    deep = f
    for _ in range(pairs):
        deep = Not(Not(deep))
    bit = {name: 1 << i for i, name in enumerate(NAMES)}
    pred = compile_python(deep, lambda name: (lambda s, m=bit[name]: bool(s & m)))
    for i, state in enumerate(ASSIGNMENTS):
        s = sum(bit[n] for n in NAMES if state[n])
        assert pred(s) == reference(f, state)
        if i % 8 == 0:                           # evaluate() compiles again: a few states suffice
            assert evaluate(deep, state) == pred(s)
    assert i == 31


# ---------------------------------------------------------------------------
# The loader
# ---------------------------------------------------------------------------

SEEDS = sorted(glob.glob(os.path.join(ROOT, "models", "*.yaml"))
               + glob.glob(os.path.join(HERE, "corpus", "valid", "*.yaml")))
SEED_BYTES = {os.path.relpath(p, ROOT): open(p, "rb").read() for p in SEEDS}
WORK = tempfile.mkdtemp(prefix="btmc-fuzz-")
atexit.register(shutil.rmtree, WORK, True)
LINE = re.compile(r"^(?P<path>.*):(?P<line>\d+): key '(?P<key>[^']*)': (?P<message>.+)$")
YAML_BREAKS = re.compile(rb"\r\n|[\r\n]|\xc2\x85|\xe2\x80[\xa8\xa9]")      # what libyaml counts as lines

WEIRD_VALUES = ["", "~", "[]", "{}", "0", "-1", "1.5", "true", "no", "'1'", "1" * 40, "0x10", "0b1", "1:30",
                "010", "1e400", "!x", "'!x'", "!", "! a", "[a, b]", "{a: b}", "[[a]]", "größe", "🤖",
                "*nowhere", "&anchor", "&anchor x", "!!binary aGVsbG8=", "!!str x", "!<tag:x> y", "a & (",
                "'a -> -> b'", "a <-> b", "(a | !b) -> c", "'" + "(" * 50 + "'", "|\n  block", ">\n  folded",
                "<<", "? complex", "- item", "\"\\u0000\"", "\"\\x07\"", "'it''s'", "null", ".nan", "-.inf",
                "2001-12-14", "[a, *nowhere]", "9" * 5000, "0x" + "f" * 4000, "0b" + "1" * 20000]
YAML_TOKENS = [": ", "- ", "[", "]", "{", "}", "'", '"', "!", "&a ", "*a", "<<: ", "\t", "# ", "---\n", "...\n",
               "? ", "|", ">", ",", "\n", "  ", "\r", "\x00", "\x07", "\xff", "\ufeff", "%YAML 1.1\n", "@", "`",
               "\x85", "\u2028", "\r\n"]


def _text_lines(data: bytes) -> list[bytes]:
    return data.split(b"\n")


def mutate(data: bytes, op: str, where: int, amount: int, pick: int) -> bytes:
    """One random edit of a model file (``where``/``amount``/``pick`` are raw draws)."""
    lines = _text_lines(data)
    i = where % max(1, len(lines))
    if op == "truncate":
        return data[:where % (len(data) + 1)]
    if op == "flip_byte" and data:
        j = where % len(data)
        return data[:j] + bytes([data[j] ^ (1 << (amount % 8))]) + data[j + 1:]
    if op == "insert_bytes":
        j = where % (len(data) + 1)
        return data[:j] + bytes((pick * 7919 + k * 104729) % 256 for k in range(amount % 6 + 1)) + data[j:]
    if op == "insert_token":
        j = where % (len(data) + 1)
        return data[:j] + YAML_TOKENS[pick % len(YAML_TOKENS)].encode("utf-8", "surrogatepass") + data[j:]
    if op == "delete_line":
        del lines[i]
    elif op == "duplicate_line":                 # also: a duplicate key
        lines.insert(i, lines[i])
    elif op == "swap_lines":
        k = (i + 1 + amount) % len(lines)
        lines[i], lines[k] = lines[k], lines[i]
    elif op == "indent":
        lines[i] = b"  " + lines[i] if amount % 2 else lines[i][2:]
    elif op == "replace_value":                  # `key: value` -> `key: <weird>`
        for k in range(len(lines)):
            line = lines[(i + k) % len(lines)]
            m = re.match(rb"^(\s*(?:- )?[^:#\s]+:)(\s.*)?$", line)
            if m:
                new = WEIRD_VALUES[pick % len(WEIRD_VALUES)].encode("utf-8")
                lines[(i + k) % len(lines)] = m.group(1) + b" " + new
                break
    elif op == "structural":
        return _structural(data, where, amount, pick)
    return b"\n".join(lines)


def _structural(data: bytes, where: int, amount: int, pick: int) -> bytes:
    """Delete, duplicate or retype a random key of the parsed model, dump it again."""
    try:
        doc = yaml.safe_load(data)
    except (yaml.YAMLError, ValueError):
        return data
    # every (container, key) pair, in a fixed order
    slots, stack = [], [doc]
    while stack:
        node = stack.pop()
        items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
        for k, v in list(items):
            slots.append((node, k))
            if isinstance(v, (dict, list)):
                stack.append(v)
    if not slots:
        return data
    container, k = slots[where % len(slots)]
    action = amount % 4
    replacements = [None, 0, -7, 10 ** 30, 2.5, True, "", "x y", "größe", "!x", [], {}, ["a", "b"],
                    {"a": 1}, [[1]], "a & (", 10 ** 4]
    if action == 0:
        del container[k]
    elif action == 1 and isinstance(container, dict):
        container[str(k) + "_copy"] = container[k]
    elif action == 1:
        container.append(container[k])
    elif action == 2:
        container[k] = replacements[pick % len(replacements)]
    else:                                         # swap with another slot's value
        other, k2 = slots[pick % len(slots)]
        container[k], other[k2] = other[k2], container[k]
    try:
        return yaml.safe_dump(doc, allow_unicode=True, sort_keys=False).encode("utf-8")
    except (yaml.YAMLError, RecursionError, ValueError):
        return data


OPS = ["truncate", "flip_byte", "insert_bytes", "insert_token", "delete_line", "duplicate_line", "swap_lines",
       "indent", "replace_value", "structural"]
edits = st.lists(st.tuples(st.sampled_from(OPS), st.integers(0, 1 << 20), st.integers(0, 1 << 10),
                           st.integers(0, 1 << 10)), min_size=1, max_size=4)


def check_load(path: str, data: bytes):
    """The loader's contract on any file."""
    try:
        model = load(path)
    except InputError as exc:
        assert exc.path == path
        assert 1 <= exc.line <= len(YAML_BREAKS.findall(data)) + 1, (exc.line, str(exc))
        assert exc.key and exc.message, str(exc)
        text = str(exc)
        assert "\n" not in text and "\r" not in text, repr(text)
        m = LINE.match(text)
        assert m and m.group("path") == path and int(m.group("line")) == exc.line, text
        return None
    assert isinstance(model, Model) and model.conditions and model.actions and model.goals
    return model


def check_cli(path: str):
    """``btmc tree`` on the same file: 0 (a tree), 2 (one error line) or 3 (a resource bound), never 4."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(["tree", path])
    out, err = out.getvalue(), err.getvalue()
    assert rc in (0, 2, 3), (rc, err)
    assert "Traceback" not in err and "INTERNAL ERROR" not in err, err
    if rc == 0:
        assert out and not err
    else:
        assert out == "" and err.count("\n") == 1, (out, err)


@fuzz(300)
@given(st.sampled_from(sorted(SEED_BYTES)), edits)
def test_mutated_models(seed, changes):
    data = SEED_BYTES[seed]
    for change in changes:
        data = mutate(data, *change)
    path = os.path.join(WORK, "mutant.yaml")
    with open(path, "wb") as fh:
        fh.write(data)
    check_load(path, data)
    check_cli(path)


@fuzz(100)
@given(st.sampled_from(sorted(SEED_BYTES)), st.integers(0, 1 << 20))
def test_truncated_models(seed, cut):
    data = SEED_BYTES[seed]
    data = data[:cut % (len(data) + 1)]
    path = os.path.join(WORK, "truncated.yaml")
    with open(path, "wb") as fh:
        fh.write(data)
    check_load(path, data)


def test_every_line_truncation_of_every_seed():
    """Not random: each seed cut after each of its lines."""
    path = os.path.join(WORK, "cut.yaml")
    count = 0
    for seed, data in sorted(SEED_BYTES.items()):
        ends = [m.end() for m in re.finditer(rb"\n", data)]
        for end in [0] + ends:
            with open(path, "wb") as fh:
                fh.write(data[:end])
            check_load(path, data[:end])
            count += 1
    assert count > 300


def test_seeds_load():
    assert len(SEED_BYTES) >= 15
    for seed in SEED_BYTES:
        assert isinstance(load(os.path.join(ROOT, seed)), Model)
