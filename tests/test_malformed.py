"""The malformed-input corpus (issue 8 "Malformed input"; issue 2's input-error list).

Every file in ``tests/corpus/malformed/`` is one failure class; ``EXPECTED`` below
gives its line, key and a fragment of its message (a test checks that the table
and the directory agree, so no file goes untested).  Files too big to commit
(100,000 nested brackets, 10 MB, a 65 MB file, formulas with 200,000
operators) are generated in ``tmp_path`` by ``GENERATED``.

For each: ``btmc tree FILE`` exits 2, writes nothing on stdout and exactly one
line ``FILE:LINE: key 'KEY': message`` on stderr -- never a traceback, never
"INTERNAL ERROR".  All cases run in-process (``btmc.cli.main``), a
representative subset also as a subprocess (``python -m btmc``).

``tests/corpus/valid/`` holds the files that must load, among them the
regressions of bugs where valid input was misread (``regress_*``).
"""

from __future__ import annotations

import os
import random
import re
import subprocess
import sys

import pytest

from btmc import cli, output
from btmc.errors import InputError, UsageError
from btmc.formula import (MAX_DEPTH, And, FormulaError, Iff, Lit, Not, Or, Var, compile_python,
                          evaluate, to_text)
from btmc.formula_parse import parse
from btmc.model import MAX_DURATION, MAX_FILE_BYTES, MAX_YAML_VALUES, load

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CORPUS = os.path.join(HERE, "corpus", "malformed")
VALID = os.path.join(HERE, "corpus", "valid")
BASE = open(os.path.join(VALID, "base.yaml"), encoding="utf-8").read()

# file -> (line, key, message fragment)
EXPECTED = {
    'empty.yaml': (1, '<file>', 'empty file'),
    'only_comment.yaml': (1, '<file>', 'empty file'),
    'only_blank_lines.yaml': (1, '<file>', 'empty file'),
    'top_list.yaml': (1, '<file>', 'a model is a YAML mapping of keys'),
    'top_scalar.yaml': (1, '<file>', "got 'hello world'"),
    'top_null.yaml': (1, '<file>', 'got nothing'),
    'yaml_unclosed_flow.yaml': (10, '<file>',
        "not valid YAML: did not find expected ',' or ']' (while parsing a flow sequence that starts at line 9)"),
    'yaml_bad_indent.yaml': (6, '<file>', 'not valid YAML'),
    'yaml_mapping_in_scalar.yaml': (2, '<file>',
        'not valid YAML: mapping values are not allowed in this context'),
    'yaml_tab_indent.yaml': (5, '<file>', 'YAML does not allow tabs'),
    'yaml_unterminated_quote.yaml': (24, '<file>',
        'found unexpected end of stream (while scanning a quoted scalar that starts at line 23)'),
    'yaml_two_documents.yaml': (24, '<file>', 'a second YAML document'),
    'yaml_undefined_alias.yaml': (13, '<file>', 'YAML alias *common_pre names no anchor'),
    'yaml_duplicate_anchor.yaml': (19, '<file>', 'duplicate YAML anchor &p (first at line 13)'),
    'yaml_recursive_alias.yaml': (13, '<file>', 'recursive YAML alias *loop'),
    'yaml_control_char.yaml': (6, '<file>', 'control character U+0001'),
    'yaml_unquoted_negation_flow.yaml': (13, '<file>', 'quote negated literals'),
    'yaml_unquoted_negation_anchor.yaml': (22, '<file>', 'quote negated literals'),
    'yaml_complex_key.yaml': (4, 'conditions', 'keys must be plain names, got a list'),
    'yaml_alias_bomb.yaml': (30, '<file>', 'YAML aliases expand to more than 500000 values (an alias bomb?)'),
    'yaml_alias_amplified_goals.yaml': (8, 'goals', "must be a literal (id or '!id'), got a list"),
    'binary_nul.yaml': (4, '<file>', 'binary data (a NUL byte at byte 40)'),
    'binary_png.yaml': (3, '<file>', 'binary data (a NUL byte at byte 8)'),
    'invalid_utf8.yaml': (4, '<file>', 'not UTF-8 text: byte 0xf6 at column 8'),
    'utf16_bom.yaml': (1, '<file>', 'UTF-16 or UTF-32'),
    'cr_line_ends.yaml': (13, 'actions.get_a.pre', "unknown condition 'd'"),
    'cr_line_ends_yaml_error.yaml': (10, '<file>', "did not find expected ',' or ']'"),
    'unicode_line_separator.yaml': (13, 'actions.get_a.pre', "unknown condition 'x'"),
    'truncated_mid_flow.yaml': (9, '<file>', 'not valid YAML: did not find expected node content'),
    'truncated_mid_quote.yaml': (15, '<file>',
        'found unexpected end of stream (while scanning a quoted scalar)'),
    'truncated_after_actions.yaml': (10, 'actions',
        'must be a mapping from action ids to actions, got nothing'),
    'truncated_before_goals.yaml': (1, 'goals', 'required key missing'),
    'truncated_mid_key.yaml': (17, '<file>', "could not find expected ':'"),
    'truncated_in_action.yaml': (11, 'actions.get_a.post',
        'required key missing: an action needs at least one objective'),
    'missing_btmc.yaml': (1, 'btmc', 'required key missing: a model starts with btmc: 1'),
    'version_2.yaml': (1, 'btmc', "unsupported format version '2': this btmc reads version 1"),
    'version_string.yaml': (1, 'btmc',
        'the format version is the number 1, not a string: write btmc: 1 without quotes'),
    'version_float.yaml': (1, 'btmc', "unsupported format version '1.0'"),
    'version_bool.yaml': (1, 'btmc', "unsupported format version 'true'"),
    'version_null.yaml': (1, 'btmc', 'unsupported format version nothing'),
    'version_list.yaml': (1, 'btmc', 'unsupported format version a list'),
    'missing_name.yaml': (1, 'name', 'required key missing'),
    'missing_conditions.yaml': (1, 'conditions', 'required key missing'),
    'missing_goals.yaml': (1, 'goals', 'required key missing'),
    'missing_actions.yaml': (1, 'actions', 'required key missing'),
    'missing_post.yaml': (11, 'actions.get_a.post', 'required key missing'),
    'missing_when.yaml': (21, 'disturbances.lose_b.when', 'required key missing'),
    'missing_effect.yaml': (21, 'disturbances.lose_b.effect', 'required key missing'),
    'unknown_top_key.yaml': (9, 'goal', 'unknown key: did you mean goals? (expected one of: btmc, name,'),
    'unknown_top_key_far.yaml': (24, 'priority', 'unknown key (expected one of: btmc, name,'),
    'unknown_action_key.yaml': (13, 'actions.get_a.precondition',
        'unknown action key (expected one of: label, pre, post, effects, changes, duration)'),
    'unknown_action_key_typo.yaml': (15, 'actions.get_a.effect', 'unknown action key: did you mean effects?'),
    'unknown_disturbance_key.yaml': (22, 'disturbances.lose_b.if', 'unknown disturbance key'),
    'conditions_list.yaml': (4, 'conditions', 'must be a mapping from condition ids to labels, got a list'),
    'conditions_empty.yaml': (3, 'conditions', 'must declare at least one condition'),
    'label_mapping.yaml': (5, 'conditions.b', 'must be a label (a string), got a mapping'),
    'label_list.yaml': (5, 'conditions.b', 'must be a label (a string), got a list'),
    'action_label_mapping.yaml': (12, 'actions.get_a.label', 'must be a string, got a mapping'),
    'name_list.yaml': (2, 'name', 'must be a string, got a list'),
    'name_empty.yaml': (2, 'name', 'must be a non-empty string'),
    'description_mapping.yaml': (3, 'description', 'must be a string, got a mapping'),
    'pre_string.yaml': (13, 'actions.get_a.pre',
        "must be a list of literals, got 'b' (write [b] for a list of one)"),
    'pre_mapping.yaml': (13, 'actions.get_a.pre', 'must be a list of literals, got a mapping'),
    'pre_nested_list.yaml': (13, 'actions.get_a.pre', "must be a literal (id or '!id'), got a list"),
    'post_empty.yaml': (14, 'actions.get_a.post', 'must not be empty'),
    'post_null.yaml': (14, 'actions.get_a.post', 'must not be empty'),
    'effects_mapping.yaml': (15, 'actions.get_a.effects', 'must be a list of literals, got a mapping'),
    'changes_negated.yaml': (16, 'actions.get_a.changes',
        "changes lists condition ids, not literals (write 'c')"),
    'changes_unquoted_negation.yaml': (17, 'actions.get_a.changes',
        'changes lists condition ids, not literals'),
    'changes_string.yaml': (16, 'actions.get_a.changes', "must be a list of condition ids, got 'c'"),
    'duration_string.yaml': (17, 'actions.get_a.duration', "must be a positive integer, got 'two'"),
    'duration_quoted_number.yaml': (17, 'actions.get_a.duration', "got '2' (a string: remove the quotes)"),
    'duration_float.yaml': (17, 'actions.get_a.duration', "must be a positive integer, got '2.5'"),
    'duration_bool.yaml': (17, 'actions.get_a.duration', "must be a positive integer, got 'true'"),
    'duration_list.yaml': (17, 'actions.get_a.duration', 'must be a positive integer, got a list'),
    'duration_null.yaml': (17, 'actions.get_a.duration', 'must be a positive integer, got nothing'),
    'duration_zero.yaml': (17, 'actions.get_a.duration',
        "must be a positive integer of at most 1000000 ticks, got '0'"),
    'duration_negative.yaml': (17, 'actions.get_a.duration',
        "must be a positive integer of at most 1000000 ticks, got '-3'"),
    'duration_huge.yaml': (17, 'actions.get_a.duration',
        "must be a positive integer of at most 1000000 ticks, got '1000000000000000000000000000000'"),
    'duration_over_cap.yaml': (17, 'actions.get_a.duration', "of at most 1000000 ticks, got '1000001'"),
    'duration_many_digits.yaml': (17, 'actions.get_a.duration',
        "must be a positive integer of at most 1000000 ticks, got '9999999999"),
    'goals_empty.yaml': (9, 'goals', 'must not be empty'),
    'goals_mapping.yaml': (9, 'goals', 'must be a list of literals, got a mapping'),
    'actions_empty.yaml': (10, 'actions', 'must declare at least one action'),
    'actions_list.yaml': (11, 'actions', 'must be a mapping from action ids to actions, got a list'),
    'action_body_list.yaml': (18, 'actions.get_b',
        'must be a mapping of action keys (label, pre, post, ...), got a list'),
    'action_body_null.yaml': (18, 'actions.get_b',
        'must be a mapping of action keys (label, pre, post, ...), got nothing'),
    'constraints_mapping.yaml': (8, 'constraints', 'must be a list of formulas, got a mapping'),
    'constraints_string.yaml': (7, 'constraints',
        "must be a list of formulas, got 'a -> !c' (write [a -> !c] for a list of one)"),
    'constraint_list_item.yaml': (8, 'constraints', 'must be a formula (a string), got a list'),
    'disturbances_list.yaml': (21, 'disturbances', 'must be a mapping from ids to disturbances, got a list'),
    'when_list.yaml': (22, 'disturbances.lose_b.when', 'must be a formula (a string), got a list'),
    'effect_empty.yaml': (23, 'disturbances.lose_b.effect', 'must not be empty'),
    'literal_is_formula.yaml': (13, 'actions.get_a.pre',
        "'b & c' is not a literal (write one condition id or '!id' here, not a formula)"),
    'literal_double_negation.yaml': (13, 'actions.get_a.pre', "'!!b' is not a literal (no double negation"),
    'literal_empty.yaml': (13, 'actions.get_a.pre', 'empty literal'),
    'literal_unsupported_tag.yaml': (13, 'actions.get_a.pre', "unsupported YAML tag '!mytag'"),
    'top_empty_key.yaml': (24, '<empty key>', 'unknown key (expected one of'),
    'unknown_in_pre.yaml': (13, 'actions.get_a.pre', "unknown condition 'd': declare it under conditions"),
    'unknown_in_post.yaml': (14, 'actions.get_a.post', "unknown condition 'd'"),
    'unknown_in_effects.yaml': (15, 'actions.get_a.effects', "unknown condition 'd'"),
    'unknown_in_changes.yaml': (16, 'actions.get_a.changes',
        "unknown condition 'd': declare it under conditions"),
    'unknown_in_goals.yaml': (9, 'goals', "unknown condition 'd'"),
    'unknown_in_constraint.yaml': (8, 'constraints',
        "malformed formula 'a -> !d': unknown condition 'd' at column 7 (declare it under conditions)"),
    'unknown_in_when.yaml': (22, 'disturbances.lose_b.when', "unknown condition 'd' at column 6"),
    'unknown_in_effect.yaml': (23, 'disturbances.lose_b.effect', "unknown condition 'd'"),
    'duplicate_condition.yaml': (7, 'conditions.a', "duplicate id 'a' (first defined at line 4)"),
    'duplicate_action.yaml': (20, 'actions.get_a', "duplicate id 'get_a' (first defined at line 11)"),
    'duplicate_disturbance.yaml': (24, 'disturbances.lose_b',
        "duplicate id 'lose_b' (first defined at line 21)"),
    'duplicate_action_key.yaml': (15, 'actions.get_a.post',
        "duplicate key 'post' (first defined at line 14)"),
    'duplicate_top_key.yaml': (24, 'goals', "duplicate key 'goals' (first defined at line 9)"),
    'formula_unexpected_char.yaml': (8, 'constraints',
        "unexpected character '~' at column 5 (write ! for negation)"),
    'formula_ends_early.yaml': (8, 'constraints', 'formula ends at column 4 where a condition is expected'),
    'formula_unbalanced_close.yaml': (8, 'constraints', "unbalanced ')' at column 6"),
    'formula_unclosed_open.yaml': (8, 'constraints', "'(' at column 1 is never closed"),
    'formula_expected_operator.yaml': (8, 'constraints', "expected an operator or ')' at column 3, got 'c'"),
    'formula_word_operator.yaml': (8, 'constraints', "got 'and' (write & for and)"),
    'formula_expected_operand.yaml': (8, 'constraints',
        "expected a condition, true, false, '!' or '(' at column 5, got '|'"),
    'formula_double_ampersand.yaml': (8, 'constraints',
        "at column 4, got '&' (an operator needs an operand on each side)"),
    'formula_empty.yaml': (8, 'constraints', 'empty formula at column 1'),
    'formula_blank.yaml': (8, 'constraints', 'empty formula at column 1'),
    'formula_uppercase_id.yaml': (8, 'constraints',
        "'C' at column 5 is not a condition id (ids are lower case, found 'C')"),
    'formula_unicode_id.yaml': (8, 'constraints',
        "'größe' at column 5 is not a condition id (ids use only a-z, 0-9 and _, found 'ö')"),
    'formula_digit_id.yaml': (8, 'constraints',
        "'1c' at column 5 is not a condition id (an id must not start with a digit)"),
    'formula_spaced_arrow.yaml': (8, 'constraints', "unexpected character '-' at column 3"),
    'formula_unknown_id.yaml': (8, 'constraints', "unknown condition 'zzz' at column 5"),
    'formula_empty_parens.yaml': (8, 'constraints',
        "expected a condition, true, false, '!' or '(' at column 6, got ')'"),
    'formula_not_string.yaml': (22, 'disturbances.lose_b.when',
        'must be a formula (a string), got a mapping'),
    'contradiction_post_effects.yaml': (15, 'actions.get_a.effects',
        'a and !a together in post + effects: a completion cannot make both true'),
    'contradiction_in_post.yaml': (14, 'actions.get_a.post', 'a and !a together in post + effects'),
    'contradiction_in_effects.yaml': (15, 'actions.get_a.effects', '!c and c together in post + effects'),
    'contradiction_in_effect.yaml': (23, 'disturbances.lose_b.effect',
        '!b and b together: an effect cannot make both true'),
    'id_unicode.yaml': (6, 'conditions.größe',
        "'größe' is not a valid id: ids use only a-z, 0-9 and _, found 'ö'"),
    'id_emoji.yaml': (6, 'conditions.robot_🤖',
        "'robot_🤖' is not a valid id: ids use only a-z, 0-9 and _, found '🤖'"),
    'id_true.yaml': (6, 'conditions.true', "'true' is not a valid id: true and false are constants"),
    'id_false.yaml': (6, 'conditions.false', "'false' is not a valid id: true and false are constants"),
    'id_uppercase.yaml': (6, 'conditions.Cee', "'Cee' is not a valid id: ids are lower case, found 'C'"),
    'id_digit_first.yaml': (6, 'conditions.2c', "'2c' is not a valid id: an id must not start with a digit"),
    'id_with_space.yaml': (6, 'conditions.c c', 'an id is one word, found whitespace'),
    'id_with_dash.yaml': (6, 'conditions.c-1', "ids use only a-z, 0-9 and _, found '-'"),
    'id_empty.yaml': (6, 'conditions.', "'' is not a valid id: an id must not be empty"),
    'id_action_unicode.yaml': (18, 'actions.hol_ö', 'is not a valid id'),
    'id_disturbance_true.yaml': (21, 'disturbances.true', 'true and false are constants'),
    'id_negated_key.yaml': (6, 'conditions.!c', "'!c' is not a valid id"),
    'regress_duration_binary_huge.yaml': (17, 'actions.get_a.duration',
        'must be a positive integer written in decimal'),
    'regress_duration_hex_huge.yaml': (17, 'actions.get_a.duration',
        'must be a positive integer written in decimal'),
    'regress_duration_sexagesimal.yaml': (17, 'actions.get_a.duration', "written in decimal, got '1:30'"),
    'regress_key_with_quote.yaml': (6, 'conditions.it\\x27s', '"it\'s" is not a valid id'),
    'regress_key_with_newline.yaml': (6, 'conditions.c\\x0ad', "'c\\nd' is not a valid id"),
    'regress_key_very_long.yaml': (6, 'conditions.cccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccccc...',
        'ids are lower case'),
    'regress_top_scalar_key.yaml': (1, '<file>', "got 'just a string'"),
    'regress_recursive_alias_simulation.yaml': (24, '<file>', 'recursive YAML alias *s'),
    'regress_alias_bomb_simulation.yaml': (30, '<file>', 'an alias bomb?'),
    'regress_nul_line.yaml': (6, '<file>', 'binary data'),
    'regress_control_char_line.yaml': (22, '<file>', 'control character U+0007'),
    'regress_eof_line.yaml': (23, '<file>', "could not find expected ':'"),
    'regress_formula_bang_tag_empty.yaml': (22, 'disturbances.lose_b.when',
        "unknown condition 'x' at column 4"),
    'regress_literal_double_bang_tag.yaml': (14, 'actions.get_a.pre',
        "'!!b' is not a literal (no double negation"),
    'regress_goals_tag_kind.yaml': (9, 'goals', "must be a list of literals, got '!a'"),
    'regress_merge_not_mapping.yaml': (12, 'actions.get_a.<<',
        'a merge key (<<) takes a mapping or a list of mappings'),
}

# run as a subprocess too: one or more of every family
SUBPROCESS = [
    "empty.yaml", "only_comment.yaml", "top_list.yaml", "binary_png.yaml", "invalid_utf8.yaml",
    "utf16_bom.yaml", "yaml_unclosed_flow.yaml", "yaml_tab_indent.yaml", "yaml_alias_bomb.yaml",
    "yaml_recursive_alias.yaml", "truncated_mid_quote.yaml", "missing_btmc.yaml", "version_string.yaml",
    "unknown_top_key.yaml", "unknown_action_key.yaml", "duration_huge.yaml", "duration_string.yaml",
    "pre_string.yaml", "unknown_in_when.yaml", "duplicate_action_key.yaml", "formula_ends_early.yaml",
    "contradiction_post_effects.yaml", "id_emoji.yaml", "id_true.yaml",
    "regress_duration_binary_huge.yaml", "regress_key_with_newline.yaml",
]

LINE = re.compile(r"^(?P<path>.*):(?P<line>\d+): key '(?P<key>[^']*)': (?P<message>.+)$")


def assert_one_error(path: str, rc: int, out: str, err: str, line: int, key: str, fragment: str):
    """Exit 2, nothing on stdout, exactly one well-formed line on stderr."""
    assert "Traceback" not in err and "INTERNAL ERROR" not in err, err
    assert rc == 2, (rc, err)
    assert out == "", out
    assert err.endswith("\n") and err.count("\n") == 1, repr(err)
    m = LINE.match(err[:-1])
    assert m, repr(err)
    assert m.group("path") == path
    assert (int(m.group("line")), m.group("key")) == (line, key), err
    assert fragment in m.group("message"), (fragment, err)


def run_in_process(capsys, path: str):
    rc = cli.main(["tree", path])
    out, err = capsys.readouterr()
    return rc, out, err


def run_subprocess(path: str, cwd, timeout: float = 60):
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    env.pop("BTMC_DEBUG", None)
    p = subprocess.run([sys.executable, "-m", "btmc", "tree", path], capture_output=True, text=True,
                       cwd=cwd, env=env, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


# ---------------------------------------------------------------------------
# The committed corpus
# ---------------------------------------------------------------------------

def test_corpus_and_table_agree():
    assert sorted(os.listdir(CORPUS)) == sorted(EXPECTED)
    assert set(SUBPROCESS) <= set(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_corpus_file(capsys, name):
    path = os.path.join(CORPUS, name)
    assert_one_error(path, *run_in_process(capsys, path), *EXPECTED[name])


@pytest.mark.parametrize("name", SUBPROCESS)
def test_corpus_file_subprocess(tmp_path, name):
    path = os.path.join(CORPUS, name)
    assert_one_error(path, *run_subprocess(path, tmp_path), *EXPECTED[name])
    assert os.listdir(tmp_path) == []                  # nothing written


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_corpus_file_load_raises_input_error(name):
    """The API gives the same answer as the CLI, as an InputError."""
    line, key, fragment = EXPECTED[name]
    with pytest.raises(InputError) as info:
        load(os.path.join(CORPUS, name))
    exc = info.value
    assert (exc.line, exc.key) == (line, key) and fragment in exc.message


# ---------------------------------------------------------------------------
# Generated cases: too big (or too regular) to commit
# ---------------------------------------------------------------------------

def _sub(old, new, text=BASE):
    assert old in text, old
    return text.replace(old, new, 1)


def _constraint(formula: str) -> str:
    return _sub("  - a -> !c", "  - '%s'" % formula)


_CONJ = " & ".join(["a"] * 5000)                      # 5,000 conjuncts, 4,999 operators
_CONDITIONS = "conditions:\n  a: A\n  b: B\n  c: C\n"


def _too_deep(column: int) -> str:
    return "formula nested more than %d levels deep at column %d" % (MAX_DEPTH, column)


# name -> (file content, line, key, fragment)
GENERATED = {
    "yaml_100k_brackets": (_sub(_CONDITIONS, "conditions: " + "[" * 100_000 + "\n"), 3, "<file>",
                           "not valid YAML: exceeded maximum nesting depth"),
    "yaml_100k_braces": (_sub(_CONDITIONS, "conditions: " + "{a: " * 100_000 + "\n"), 3, "<file>",
                         "not valid YAML: exceeded maximum nesting depth"),
    "formula_100k_parentheses": (_constraint("(" * 100_000 + "a" + ")" * 100_000), 8, "constraints",
                                 _too_deep(MAX_DEPTH + 1)),
    "formula_100k_negations": (_constraint("!" * 100_000 + "a"), 8, "constraints", _too_deep(MAX_DEPTH + 1)),
    "formula_100k_unquoted_negations": (_sub("    when: b & !a", "    when: " + "!" * 100_000 + "a"), 22,
                                        "disturbances.lose_b.when", _too_deep(MAX_DEPTH + 1)),
    # right-associative: the 5001st pending -> is refused
    "formula_6000_implications": (_constraint(" -> ".join(["a"] * 6000)), 8, "constraints",
                                  _too_deep(5 * MAX_DEPTH + 3)),
    # left-associative: the 5000th <-> makes the tree 5001 deep
    "formula_6000_equivalences": (_constraint(" <-> ".join(["a"] * 6000)), 8, "constraints",
                                  _too_deep(6 * (MAX_DEPTH - 1) + 3)),
    "formula_5000_conjuncts_dangling": (_constraint(_CONJ + " & "), 8, "constraints",
                                        "formula ends at column %d where a condition is expected"
                                        % (len(_CONJ) + 3)),
    "formula_5000_conjuncts_then_paren": (_constraint(_CONJ + " & )"), 8, "constraints",
                                          "expected a condition, true, false, '!' or '(' at column %d, "
                                          "got ')'" % (len(_CONJ) + 4)),
    "formula_5000_conjuncts_unknown_last": (_constraint(_CONJ + " | zz"), 8, "constraints",
                                            "unknown condition 'zz' at column %d" % (len(_CONJ) + 4)),
    # 3,000 operators (1,000 each of &, ! and |), then one ')' too many
    "formula_3000_operators_unbalanced": (_constraint(" | ".join(["(a & !b)"] * 1000) + ")"), 8,
                                          "constraints", "unbalanced ')' at column %d" % (1000 * 11 - 2)),
    # the big ones are built when their test runs
    "garbage_10mb_printable": (lambda: "".join(random.Random(8).choices("ab:[]{}- \n,#!&*|>'\"", k=10 << 20)),
                               None, "<file>", "not valid YAML"),
    "garbage_10mb_bytes": (lambda: random.Random(9).randbytes(10 << 20), None, "<file>", "binary data"),
    "values_10mb": (lambda: BASE + "simulation: [" + "x, " * (3 << 20) + "x]\n", 24, "<file>",
                    "more than %d YAML values" % MAX_YAML_VALUES),
    "key_10mb": (lambda: BASE + "? " + "k" * (10 << 20) + "\n: 1\n", 24, "k" * 77 + "...", "unknown key"),
}


@pytest.mark.parametrize("name", sorted(GENERATED))
def test_generated(capsys, tmp_path, name):
    content, line, key, fragment = GENERATED[name]
    content = content() if callable(content) else content
    path = str(tmp_path / (name + ".yaml"))
    with open(path, "wb") as fh:
        fh.write(content if isinstance(content, bytes) else content.encode("utf-8"))
    rc, out, err = run_in_process(capsys, path)
    if line is None:                                     # garbage: any line, the file-level key
        m = LINE.match(err.rstrip("\n"))
        assert m, err
        line = int(m.group("line"))
        data = content if isinstance(content, bytes) else content.encode("utf-8")
        assert 1 <= line <= len(re.findall(rb"\r\n|[\r\n]|\xc2\x85|\xe2\x80[\xa8\xa9]", data)) + 1
    assert_one_error(path, rc, out, err, line, key, fragment)


@pytest.mark.parametrize("name", ["yaml_100k_brackets", "formula_100k_negations", "garbage_10mb_bytes",
                                  "values_10mb"])
def test_generated_subprocess(tmp_path, name):
    content, line, key, fragment = GENERATED[name]
    content = content() if callable(content) else content
    path = str(tmp_path / "in" / (name + ".yaml"))
    os.mkdir(os.path.dirname(path))
    with open(path, "wb") as fh:
        fh.write(content if isinstance(content, bytes) else content.encode("utf-8"))
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    rc, out, err = run_subprocess(path, cwd, timeout=30)
    if line is None:
        m = LINE.match(err.rstrip("\n"))
        assert m, err
        line = int(m.group("line"))
    assert_one_error(path, rc, out, err, line, key, fragment)
    assert os.listdir(cwd) == []


def test_file_over_the_size_cap_is_refused_unread(capsys, tmp_path):
    path = str(tmp_path / "huge.yaml")
    with open(path, "wb") as fh:                         # sparse: no 64 MB written to disk
        fh.truncate(MAX_FILE_BYTES + 1)
    assert_one_error(path, *run_in_process(capsys, path), 1, "<file>", "file larger than 64 MB")


@pytest.mark.parametrize("what", ["missing", "directory"])
def test_unreadable_path(capsys, tmp_path, what):
    path = str(tmp_path / "nope.yaml")
    if what == "directory":
        os.mkdir(path)
    assert_one_error(path, *run_in_process(capsys, path), 1, "<file>", "cannot read the file")


def test_file_name_with_a_newline_stays_one_line(capsys, tmp_path):
    path = str(tmp_path / "two\nlines.yaml")
    open(path, "w").close()
    rc, out, err = run_in_process(capsys, path)
    assert (rc, out) == (2, "")
    assert err == path.replace("\n", "\\n") + ":1: key '<file>': empty file: a model needs at least the keys " \
        "btmc, name, conditions, goals and actions (docs/model-format.md)\n"


# ---------------------------------------------------------------------------
# Valid inputs that must load (and regressions of misread ones)
# ---------------------------------------------------------------------------

def _when(m):
    return to_text(m.disturbances[0].when)


VALID_CHECKS = {
    "base.yaml": lambda m: (m.name, [a.id for a in m.actions]) == ("corpus-base", ["get_a", "get_b"]),
    # `! b & c` used to load as `b & c`: YAML's non-specific tag `!` swallowed the negation
    "regress_bang_space_formula.yaml": lambda m: (m.disturbances[0].when_text, _when(m))
    == ("! b & c", "!b & c"),
    # `!!!b -> c` used to load as the empty formula '' (a YAML tag `!!!b`)
    "regress_bang_tag_chain.yaml": lambda m: _when(m) == "!!!b -> c",
    # `label:` (null) used to give the label '' instead of the id
    "regress_label_null.yaml": lambda m: m.actions[0].label == "get_a",
    # `<<: *defaults` used to be "unknown action key '<<'"; explicit keys win over merged ones
    "regress_merge_key.yaml": lambda m: [(a.label, a.pre, a.duration) for a in m.actions]
    == [("Get A", (Lit("b"),), 2), ("Slow", (), 7)],
    # `duration: 010` used to be 8 (YAML 1.1 octal)
    "regress_leading_zero_duration.yaml": lambda m: m.actions[0].duration == 10,
    # 1,000 nested `!` loaded, then evaluating it overflowed Python's stack
    "regress_deep_negation.yaml": lambda m: [evaluate(m.constraints[0].formula, {"a": a, "c": c})
                                             for a in (False, True) for c in (False, True)]
    == [False, True, True, True],
    "unquoted_negation_block.yaml": lambda m: m.actions[0].pre == (Lit("b", False), Lit("c")),
    "unquoted_negation_flow_first.yaml": lambda m: m.actions[0].pre == (Lit("b", False), Lit("c")),
    "aliases.yaml": lambda m: m.actions[1].pre == (Lit("b"),),
    "yaml_bool_like_ids.yaml": lambda m: list(m.conditions) == ["on", "no", "yes", "null", "off"]
    and m.actions[0].pre == (Lit("no"), Lit("yes", False)),
    "unicode_labels.yaml": lambda m: list(m.conditions.values())[:2] == ["Größe erreicht 🤖", "把物体放下"],
    "crlf.yaml": lambda m: m.actions[0].duration == 2 and m.lines["actions.get_b"] == 18,
    "utf8_bom.yaml": lambda m: m.name == "corpus-base",
    "underscore_duration.yaml": lambda m: m.actions[0].duration == 1000,
    "empty_optional_sections.yaml": lambda m: (m.constraints, m.disturbances) == ((), ()),
}


def test_valid_corpus_and_table_agree():
    assert sorted(os.listdir(VALID)) == sorted(VALID_CHECKS)


@pytest.mark.parametrize("name", sorted(VALID_CHECKS))
def test_valid_file_loads(capsys, name):
    path = os.path.join(VALID, name)
    assert VALID_CHECKS[name](load(path))
    rc, out, err = run_in_process(capsys, path)
    assert (rc, err) == (0, "") and out


@pytest.mark.parametrize("padding", ["comment", "description"])
def test_10mb_valid_model_loads_fast(tmp_path, padding):
    if padding == "comment":
        text = BASE + ("# " + "padding " * 12 + "\n") * ((10 << 20) // 99 + 1)
    else:
        text = _sub("name: corpus-base\n", "name: corpus-base\ndescription: >\n"
                    + ("  " + "word " * 19 + "\n") * ((10 << 20) // 98 + 1))
    assert len(text) > 10 << 20
    path = tmp_path / "big.yaml"
    path.write_text(text)
    m = load(str(path))
    assert [a.id for a in m.actions] == ["get_a", "get_b"]
    assert padding == "comment" or len(m.description) > 10_000_000


def test_5000_conjunct_formula_loads(tmp_path):
    path = tmp_path / "conj.yaml"
    path.write_text(_constraint(" & ".join(("a", "!b", "c")[i % 3] for i in range(5000))))
    f = load(str(path)).constraints[0].formula
    assert isinstance(f, And) and len(f.children) == 5000
    assert not evaluate(f, {"a": True, "b": False, "c": False})
    assert evaluate(f, {"a": True, "b": False, "c": True})


def test_long_conjunction_parses_in_linear_time():
    """200,000 conjuncts took 45 s (each ``&`` copied the whole operand tuple)."""
    text = " & ".join(["a"] * 200_000)
    f = parse(text, {"a"})
    assert isinstance(f, And) and len(f.children) == 200_000 and isinstance(f.children, tuple)


def test_alias_bomb_stops_early(tmp_path):
    """A 9**30-value bomb is refused after a few events: no expansion, no memory."""
    lines = ["l0: &l0 [x, x, x, x, x, x, x, x, x]"]
    lines += ["l%d: &l%d [%s]" % (i, i, ", ".join(["*l%d" % (i - 1)] * 9)) for i in range(1, 31)]
    path = tmp_path / "bomb.yaml"
    path.write_text(BASE + "simulation:\n" + "".join("  %s\n" % x for x in lines))
    with pytest.raises(InputError, match="alias bomb"):
        load(str(path))


# ---------------------------------------------------------------------------
# Formula limits, exactly at the boundary
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("make", [lambda n: "(" * n + "a" + ")" * n, lambda n: "!" * n + "a",
                                  lambda n: " -> ".join(["a"] * (n + 1))])
def test_nesting_limit_boundary(make):
    parse(make(MAX_DEPTH - 1), {"a"})
    with pytest.raises(FormulaError) as info:
        parse(make(MAX_DEPTH + 1), {"a"})
    assert "nested more than %d levels deep" % MAX_DEPTH in info.value.message
    assert "column %d" % info.value.column in info.value.message


@pytest.mark.parametrize("depth", [10, 150, 4000])
def test_deep_formulas_evaluate_without_recursion(depth):
    """Evaluating a formula nested deeper than ~330 levels used to raise RecursionError."""
    f = Var("a")
    for i in range(depth):
        f = Not(f) if i % 2 else Iff(f, Var("b"))
    text = to_text(f)
    g = parse(text, {"a", "b"})
    chain = []                                    # the nodes from the root down to the `a` leaf
    node = g
    while not isinstance(node, Var):
        chain.append(node)
        node = node.children[0]
    assert len(chain) == depth
    for a in (False, True):
        for b in (False, True):
            value = a                                 # reference: the chain bottom-up, in a loop
            for n in reversed(chain):
                value = (not value) if isinstance(n, Not) else (value == b)
            assert evaluate(g, {"a": a, "b": b}) == value
            bits = {"a": 1, "b": 2}
            pred = compile_python(g, lambda name: (lambda s, m=bits[name]: bool(s & m)))
            assert pred(int(a) | 2 * int(b)) == value


def test_duration_cap_boundary(tmp_path):
    for value, ok in ((MAX_DURATION, True), (MAX_DURATION + 1, False), (1, True), (0, False)):
        path = tmp_path / ("d%d.yaml" % value)
        path.write_text(_sub("duration: 2", "duration: %d" % value))
        if ok:
            assert load(str(path)).actions[0].duration == value
        else:
            with pytest.raises(InputError, match="at most %d ticks" % MAX_DURATION):
                load(str(path))


# ---------------------------------------------------------------------------
# Output files: written whole or not at all
# ---------------------------------------------------------------------------

def _leftovers(directory):
    return sorted(n for n in os.listdir(directory) if n.startswith(".btmc-"))


def test_write_output_success(tmp_path):
    target = tmp_path / "sub" / "out.txt"
    output.write_output(str(target), "hello\n")
    assert target.read_text() == "hello\n" and _leftovers(target.parent) == []
    output.write_output(str(target), b"\x00bytes", mode="wb")
    assert target.read_bytes() == b"\x00bytes" and _leftovers(target.parent) == []


def test_write_output_failing_write_leaves_no_file(tmp_path):
    target = tmp_path / "out.txt"
    with pytest.raises(UnicodeEncodeError):
        output.write_output(str(target), "half written \ud800 then a lone surrogate")
    assert os.listdir(tmp_path) == []


def test_write_output_failing_write_keeps_the_old_file(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old\n")
    with pytest.raises(UnicodeEncodeError):
        output.write_output(str(target), "x" * 100_000 + "\ud800")
    assert target.read_text() == "old\n" and os.listdir(tmp_path) == ["out.txt"]


def test_write_output_failing_rename_leaves_no_file(tmp_path, monkeypatch):
    target = tmp_path / "out.txt"

    def refuse(src, dst):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(cli.os, "replace", refuse)
    with pytest.raises(UsageError, match="No space left on device"):   # one line, exit 2 (issue 18)
        output.write_output(str(target), "data\n")
    assert os.listdir(tmp_path) == []


# ---------------------------------------------------------------------------
# Smaller regressions
# ---------------------------------------------------------------------------

def test_empty_and_or_print_as_constants():
    """``to_text(And([]))`` was '' (which does not parse)."""
    assert (to_text(And([])), to_text(Or([]))) == ("true", "false")
    assert evaluate(parse(to_text(And([]))), {}) is True


@pytest.mark.parametrize("name", ["yaml_control_char.yaml", "binary_png.yaml", "yaml_alias_bomb.yaml",
                                  "yaml_recursive_alias.yaml", "truncated_mid_quote.yaml", "duration_huge.yaml"])
def test_without_libyaml_still_one_input_error(monkeypatch, name):
    """With PyYAML's pure-Python parser (no libyaml) a control character raised
    ReaderError outside the error handling: a crash."""
    import yaml

    import btmc.model.yaml_nodes
    monkeypatch.setattr(btmc.model.yaml_nodes, "_Loader", yaml.SafeLoader)
    with pytest.raises(InputError) as info:
        load(os.path.join(CORPUS, name))
    assert info.value.key == EXPECTED[name][1] and info.value.line >= 1
