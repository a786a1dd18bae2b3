"""Reading a model file's YAML into nodes that keep their lines.

The YAML is composed into nodes (never constructed blindly), so that every
value keeps its line, identifiers keep their raw text (``on`` and ``no`` stay
condition ids instead of YAML 1.1 booleans) and duplicate keys, which a plain
``yaml.safe_load`` merges silently, are caught.  The nodes are built by a loop
over libyaml's events (:func:`compose`), which bounds the number of values
(aliases counted expanded, so an alias bomb is refused without being expanded)
and rejects recursive aliases; nothing here recurses over the input.
:class:`Reader` is the validation vocabulary the loader uses (mappings,
lists, literals, formulas, integers), each error one
:class:`~btmc.errors.InputError` ``FILE:LINE: key 'KEY': message``.
"""

from __future__ import annotations

import hashlib
import re

import yaml

from ..errors import InputError
from ..inputs import display_name, read_input
from ..formula import Formula, FormulaError, Lit, parse_literal
from ..formula_parse import parse

MAX_FILE_BYTES = 64 * 1024 * 1024   # larger files are refused before they are parsed
MAX_YAML_VALUES = 500_000           # YAML values (aliases counted expanded): bounds time and memory
MAX_MERGE_DEPTH = 100               # nested YAML merge keys (<<)

_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_STR = "tag:yaml.org,2002:str"
_INT = "tag:yaml.org,2002:int"
_NULL = "tag:yaml.org,2002:null"
_MERGE = "tag:yaml.org,2002:merge"
_STANDARD_TAG = re.compile(r"!!(str|int|float|bool|null|timestamp|binary)(\s|\Z)")
_STANDARD = frozenset("tag:yaml.org,2002:" + t for t in (
    "str", "int", "float", "bool", "null", "timestamp", "binary", "value", "merge"))


# ---------------------------------------------------------------------------
# Errors
# ---------------------------------------------------------------------------

# YAML's line breaks (libyaml counts each of these as one line, so btmc does too)
_BREAKS_TEXT = re.compile("\r\n|[\r\n\x85\u2028\u2029]")
_BREAKS_BYTES = re.compile(b"\r\n|[\r\n]|\xc2\x85|\xe2\x80[\xa8\xa9]")


def _line_of(data: bytes, offset: int) -> int:
    """The 1-based line of byte ``offset``."""
    return len(_BREAKS_BYTES.findall(data, 0, offset)) + 1


_ID_MAPS = ("conditions", "actions", "disturbances")    # mappings whose keys are ids


def _error(path: str, line: int, key: str, message: str) -> InputError:
    """The one InputError constructor of the loader: the printed form is always
    exactly one line ``FILE:LINE: key 'KEY': message`` with LINE >= 1."""
    return InputError(path, line, key, message)


# ---------------------------------------------------------------------------
# YAML access with lines
# ---------------------------------------------------------------------------

class Reader:
    """Validation helpers bound to one file (``text`` is its decoded content:
    scalars written with a tag are read back from it as written)."""

    def __init__(self, path: str, text: str = ""):
        self.path = path
        self.source = text

    def fail(self, node_or_line, key: str, message: str):
        line = node_or_line if isinstance(node_or_line, int) else node_or_line.start_mark.line + 1
        raise _error(self.path, line, key, message)

    def mapping(self, node, key: str, what: str = "a mapping"):
        """``[(key text, key node, value node)]``; duplicate keys are errors.
        YAML merge keys (``<<: *anchor``) are applied: explicit keys win."""
        return self._mapping(node, key, what, 0, set())

    def _mapping(self, node, key: str, what: str, depth: int, active: set):
        if not isinstance(node, yaml.MappingNode):
            self.fail(node, key, "must be %s, got %s" % (what, self.kind(node)))
        if id(node) in active or depth > MAX_MERGE_DEPTH:
            self.fail(node, key, "YAML merge keys (<<) nested too deeply or recursively")
        seen: dict[str, int] = {}
        out = []
        merged: list = []
        for knode, vnode in node.value:
            if not isinstance(knode, yaml.ScalarNode):
                self.fail(knode, key, "keys must be plain names, got %s" % self.kind(knode))
            if knode.tag == _MERGE:
                sources = vnode.value if isinstance(vnode, yaml.SequenceNode) else [vnode]
                for src in sources:
                    if not isinstance(src, yaml.MappingNode):
                        self.fail(src, _join(key, "<<"), "a merge key (<<) takes a mapping or a list "
                                  "of mappings (usually aliases like *defaults), got %s" % self.kind(src))
                    merged.append(self._mapping(src, key, what, depth + 1, active | {id(node)}))
                continue
            k = self.text(knode, key, "a plain name")
            if k in seen:
                self.fail(knode, _join(key, k), "duplicate %s %s (first defined at line %d): rename "
                          "or remove one" % ("id" if key in _ID_MAPS else "key", short(k), seen[k]))
            seen[k] = knode.start_mark.line + 1
            out.append((k, knode, vnode))
        for items in merged:                       # earlier merge sources win, explicit keys first
            for k, knode, vnode in items:
                if k not in seen:
                    seen[k] = knode.start_mark.line + 1
                    out.append((k, knode, vnode))
        return out

    def sequence(self, node, key: str, what: str):
        if isinstance(node, yaml.ScalarNode) and node.tag == _NULL:
            return []
        if not isinstance(node, yaml.SequenceNode):
            self.fail(node, key, "must be a list of %s, got %s%s" % (
                what, self.kind(node), " (write [%s] for a list of one)" % node.value.strip()
                if isinstance(node, yaml.ScalarNode) and node.tag == _STR and len(node.value) < 60
                and "\n" not in node.value and node.value.strip() else ""))
        return node.value

    def text(self, node, key: str, what: str = "a string") -> str:
        """Raw text of a scalar.  A plain scalar that starts with ``!`` (YAML
        reads ``!id`` as a tag) is read back exactly as it was written, so an
        unquoted ``!id`` or ``! a & b`` keeps its negation."""
        if not isinstance(node, yaml.ScalarNode):
            self.fail(node, key, "must be %s, got %s" % (what, self.kind(node)))
        if node.style in (None, "") and node.start_mark is not None:
            written = self.written(node)
            if written is not None:
                return written
        if node.tag in _STANDARD:
            return node.value
        self.fail(node, key, "unsupported YAML tag %s: quote the value (a negated literal is "
                  "written '!id')" % short(node.tag, 40))

    def written(self, node) -> str | None:
        """The source text of a plain scalar written with a ``!`` tag, else None."""
        start, end = node.start_mark.index, node.end_mark.index
        if not (0 <= start < end <= len(self.source)) or self.source[start] not in "!&":
            return None
        raw = self.source[start:end]
        raw = re.sub(r"\A&\S*\s+", "", raw)           # an anchor before the tag
        if not raw.startswith("!") or _STANDARD_TAG.match(raw):
            return None
        return " ".join(raw.split())                    # a multi-line plain scalar folds

    def label(self, node, key: str, what: str = "a string") -> str:
        """Human text (a name, a label, a description), stripped.  Any Unicode
        is kept, control characters too: every output escapes what it must
        (tests/test_export_cli.py)."""
        return self.text(node, key, what).strip()

    def kind(self, node) -> str:
        """What ``node`` is, for a message: a mapping, a list, nothing, or its text."""
        if isinstance(node, yaml.ScalarNode) and node.style in (None, ""):
            written = self.written(node)
            if written is not None:
                return short(written, 40)
        return _kind(node)

    def literal(self, node, key: str, conditions) -> Lit:
        raw = self.text(node, key, "a literal (id or '!id')")
        try:
            lit = parse_literal(raw.strip())
        except FormulaError as exc:
            self.fail(node, key, exc.message)
        if lit.cond not in conditions:
            self.fail(node, key, unknown_condition(lit.cond, conditions))
        return lit

    def literals(self, node, key: str, conditions, allow_empty: bool = True) -> tuple[Lit, ...]:
        items = self.sequence(node, key, "literals")
        if not items and not allow_empty:
            self.fail(node, key, "must not be empty: list at least one literal")
        return tuple(self.literal(item, key, conditions) for item in items)

    def formula(self, node, key: str, conditions) -> tuple[str, Formula]:
        raw = self.text(node, key, "a formula (a string)")
        try:
            return raw, parse(raw, conditions)
        except FormulaError as exc:
            self.fail(node, key, "malformed formula %s: %s" % (short(raw), exc.message))

    def integer(self, node, key: str, maximum: int | None = None, unit: str = "") -> int:
        """A positive decimal integer (``1_000`` allowed), at most ``maximum``;
        hex, octal, sexagesimal (``1:30``), floats, booleans and quoted numbers
        are refused rather than silently converted."""
        bound = "a positive integer" if maximum is None else \
            "a positive integer of at most %d%s" % (maximum, " " + unit if unit else "")
        what = "a positive integer"
        if isinstance(node, yaml.ScalarNode) and node.tag == _INT:
            digits = node.value.strip().replace("_", "")
            if re.fullmatch(r"[-+]?[0-9]+", digits):
                value = int(digits) if len(digits) <= 30 else None     # no 5000-digit ints
                if value is not None and value >= 1 and (maximum is None or value <= maximum):
                    return value
                self.fail(node, key, "must be %s, got %s" % (bound, short(node.value, 40)))
            self.fail(node, key, "must be %s written in decimal, got %s" % (what, short(node.value, 40)))
        shown = self.kind(node)
        if isinstance(node, yaml.ScalarNode) and node.tag == _STR and re.fullmatch(
                r"\s*[-+]?[0-9_]+\s*", node.value):
            shown += " (a string: remove the quotes)"
        self.fail(node, key, "must be %s, got %s" % (what, shown))


def unknown_condition(cid: str, conditions) -> str:
    """``unknown condition 'x': did you mean 'y'? ...``"""
    from ..suggest import did_you_mean
    hint = did_you_mean(cid, conditions)
    return "unknown condition %s: %s" % (short(cid), "%s (or declare it under conditions)" % hint
                                         if hint else "declare it under conditions")


def _kind(node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if node.tag == _NULL:
        return "nothing"
    return short(node.value, 40)


def short(text: str, limit: int = 60) -> str:
    text = str(text)
    return repr(text if len(text) <= limit else text[:limit] + "...")


def _join(key: str, sub: str) -> str:
    return sub if not key else key + "." + sub


# ---------------------------------------------------------------------------
# Reading and composing the YAML
# ---------------------------------------------------------------------------

def _read(path: str) -> tuple[bytes, str]:
    """The file's bytes and text; ``path`` ``-`` is standard input.  Only a
    regular file is read (:func:`btmc.inputs.read_input`: a FIFO or a device
    is refused, never waited on)."""
    data = read_input(path, MAX_FILE_BYTES, "model file",
                      "a model file is a few kB; is this the right file?")
    path = display_name(path)
    if data.startswith((b"\xff\xfe", b"\xfe\xff", b"\x00\x00\xfe\xff")):
        raise _error(path, 1, "<file>", "the file is UTF-16 or UTF-32 text: save it as UTF-8")
    nul = data.find(b"\x00")
    if nul >= 0:
        raise _error(path, _line_of(data, nul), "<file>",
                     "binary data (a NUL byte at byte %d): a model is a YAML text file" % nul)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = _line_of(data, exc.start)
        column = exc.start - max(data.rfind(b"\n", 0, exc.start), data.rfind(b"\r", 0, exc.start))
        raise _error(path, line, "<file>", "not UTF-8 text: byte 0x%02x at column %d cannot be "
                     "decoded; save the file as UTF-8" % (data[exc.start], column)) from None
    return data, text


def _yaml_error(path: str, data: bytes, text: str, exc: yaml.YAMLError) -> InputError:
    last_line = len(_BREAKS_TEXT.findall(text)) + 1     # the empty line after a final newline counts
    if isinstance(exc, yaml.reader.ReaderError):        # a character YAML does not allow
        position = getattr(exc, "position", 0) or 0
        if _Loader is yaml.SafeLoader:                   # pure Python: a character offset
            line = len(_BREAKS_TEXT.findall(text, 0, position)) + 1
        else:                                            # libyaml: a byte offset in the UTF-8 text
            line = _line_of(data, position)
        ch = exc.character
        code = ord(ch) if isinstance(ch, str) else int(ch or 0)
        return _error(path, min(line, last_line), "<file>",
                      "not valid YAML: control character U+%04X is not allowed (remove it; is this "
                      "a binary file?)" % code)
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    line = mark.line + 1 if mark is not None else 1
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    context = getattr(exc, "context", None)
    cmark = getattr(exc, "context_mark", None)
    message = "not valid YAML: " + (problem or "cannot parse")
    if context:
        message += " (%s%s)" % (context, " that starts at line %d" % (cmark.line + 1)
                                if cmark is not None and cmark.line + 1 != line else "")
    lines = _BREAKS_TEXT.split(text)
    source = lines[line - 1] if 0 < line <= len(lines) else ""
    if "tag" in message or "anchor" in message or re.search(r"(^|:\s|-\s|[\[{,])\s*!", source):
        message += "; note: YAML reads an unquoted ! as a tag, so quote negated literals " \
                   "and formulas that start with !: '!id'"
    elif "\t" in source[:len(source) - len(source.lstrip())]:
        message += "; note: YAML does not allow tabs for indentation, use spaces"
    return _error(path, min(line, last_line), "<file>", message)


class _Composing:
    """A collection being built: its node, its anchor, its expanded size and,
    for a mapping, the key waiting for its value."""

    __slots__ = ("node", "anchor", "size", "key")

    def __init__(self, node, anchor):
        self.node, self.anchor, self.size, self.key = node, anchor, 1, None


def compose(path: str):
    """(root node or None, sha256 of the bytes, decoded text).

    A loop over libyaml's events instead of ``yaml.compose``: it stops at
    :data:`MAX_YAML_VALUES` values (each alias counted with the size of what
    it names, so a billion-laughs bomb is refused after a few events), refuses
    recursive and undefined aliases and a second document, and never recurses
    (libyaml itself refuses nesting deeper than 1000)."""
    data, text = _read(path)
    path = display_name(path)
    loader = None
    try:
        loader = _Loader(text)                           # the pure-Python reader checks here
        root = _compose_events(path, loader)
    except yaml.YAMLError as exc:
        raise _yaml_error(path, data, text, exc) from None
    except RecursionError:                               # the pure-Python parser, no libyaml
        raise _error(path, 1, "<file>", "not valid YAML: nested too deeply") from None
    finally:
        if loader is not None:
            loader.dispose()
    if root is None:
        raise _error(path, 1, "<file>", "empty file: a model needs at least the keys btmc, name, "
                     "conditions, goals and actions (docs/model-format.md)")
    return root, hashlib.sha256(data).hexdigest(), text


def _compose_events(path: str, loader):
    anchors: dict[str, object] = {}          # anchor -> node
    anchor_line: dict[str, int] = {}
    sizes: dict[str, int] = {}               # anchor -> expanded size (complete nodes only)
    stack: list[_Composing] = []
    root = None
    documents = 0
    total = 0                                # values so far, aliases expanded
    scalar_event, alias_event = yaml.ScalarEvent, yaml.AliasEvent
    starts = {yaml.SequenceStartEvent: yaml.SequenceNode, yaml.MappingStartEvent: yaml.MappingNode}
    ends = (yaml.SequenceEndEvent, yaml.MappingEndEvent)
    scalar_node, sequence_node = yaml.ScalarNode, yaml.SequenceNode
    resolve, get_event = loader.resolve, loader.get_event
    too_many = ("more than %d YAML values: a model is much smaller; is this the right file?"
                % MAX_YAML_VALUES)

    def fail(mark, message):
        raise _error(path, mark.line + 1 if mark is not None else 1, "<file>", message)

    def register(anchor, node, mark):
        if anchor in anchors:
            fail(mark, "duplicate YAML anchor &%s (first at line %d): give it another name"
                 % (anchor[:40], anchor_line[anchor]))
        anchors[anchor] = node
        anchor_line[anchor] = mark.line + 1

    while True:
        ev = get_event()
        if ev is None:
            break
        kind = type(ev)
        if kind is scalar_event:
            tag = ev.tag
            if tag is None or tag == "!":
                tag = resolve(scalar_node, ev.value, ev.implicit)
            node = scalar_node(tag, ev.value, ev.start_mark, ev.end_mark, ev.style)
            size = new = 1
            if ev.anchor is not None:
                register(ev.anchor, node, ev.start_mark)
                sizes[ev.anchor] = 1
        elif kind in starts:
            cls = starts[kind]
            tag = ev.tag
            if tag is None or tag == "!":
                tag = resolve(cls, None, ev.implicit)
            node = cls(tag, [], ev.start_mark, None, ev.flow_style)
            total += 1
            if total > MAX_YAML_VALUES:
                fail(ev.start_mark, too_many)
            if ev.anchor is not None:
                register(ev.anchor, node, ev.start_mark)
            stack.append(_Composing(node, ev.anchor))
            continue
        elif kind in ends:
            done = stack.pop()
            node, size = done.node, done.size
            node.end_mark = ev.end_mark
            if done.anchor is not None:
                sizes[done.anchor] = size
            new = 0                                  # counted at its start, its values as they came
        elif kind is alias_event:
            name = ev.anchor
            if name not in anchors:
                fail(ev.start_mark, "YAML alias *%s names no anchor (write &%s on a value before "
                     "it)" % (name[:40], name[:40]))
            if name not in sizes:
                fail(ev.start_mark, "recursive YAML alias *%s: a value cannot contain itself"
                     % name[:40])
            node, size = anchors[name], sizes[name]
            if type(node) is not scalar_node:    # a shallow copy that remembers where the alias is
                node = type(node)(node.tag, node.value, ev.start_mark, ev.end_mark, node.flow_style)
            new = size
            if total + size > MAX_YAML_VALUES:
                fail(ev.start_mark, "YAML aliases expand to more than %d values (an alias bomb?): "
                     "write the values out or alias less" % MAX_YAML_VALUES)
        else:
            if kind is yaml.DocumentStartEvent:
                documents += 1
                if documents > 1:
                    fail(ev.start_mark, "a second YAML document (---): a model file holds one "
                         "document; split it into two files")
            continue
        # a complete value: count it and hang it under its parent
        total += new
        if total > MAX_YAML_VALUES:
            fail(ev.start_mark, too_many)
        if not stack:
            root = node
            continue
        top = stack[-1]
        top.size += size
        if type(top.node) is sequence_node:
            top.node.value.append(node)
        elif top.key is None:
            top.key = node
        else:
            top.node.value.append((top.key, node))
            top.key = None
    return root


# ---------------------------------------------------------------------------
# The loader
