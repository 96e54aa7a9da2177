"""The YAML layer every mission and scenario goes through: what it refuses before building a node, and the
one clear line (at the line and column an editor shows) for each way a file can be wrong."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from btnav.errors import MissionError
from btnav.formats import yamlspec
from btnav.formats.yamlspec import HIDDEN_BREAKS, MAP_ANYWHERE, MAX_VALUES, Document, kind_of

LOADERS = [yaml.SafeLoader, getattr(yaml, "CSafeLoader", yaml.SafeLoader)]


def doc_error(tmp_path: Path, text: str | bytes, what: str = "mission") -> MissionError:
    """The MissionError a Document of ``text`` raises (checked to be one line)."""
    path = tmp_path / "f.yaml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8", "surrogatepass"))
    with pytest.raises(MissionError) as info:
        Document(path, what)
    assert len(str(info.value).splitlines()) == 1
    return info.value


def value_of(tmp_path: Path, text: str) -> object:
    """The value of ``v:`` in a document of ``text``."""
    path = tmp_path / "v.yaml"
    path.write_text(text)
    doc = Document(path)
    return doc.scalar(doc.mapping(doc.root, "")["v"][1], "v")


def scalar_error(tmp_path: Path, value: str) -> str:
    with pytest.raises(MissionError) as info:
        value_of(tmp_path, f"v: {value}\n")
    return info.value.message


# --- hidden line breaks -------------------------------------------------------------------------------


@pytest.mark.parametrize("brk", sorted(HIDDEN_BREAKS), ids=lambda c: f"U+{ord(c):04X}")
def test_a_hidden_line_break_in_a_comment_is_refused_at_its_place(tmp_path, brk):
    """What every editor shows as a comment must not become a setting: the break is refused at line:col."""
    err = doc_error(tmp_path, f"name: x\n# a comment{brk}behaviour: {{obstacle_range_cm: 0.01}}\n")
    assert (err.line, err.column) == (2, 12)
    assert f"U+{ord(brk):04X}" in err.message and "editors do not show" in err.message


@pytest.mark.parametrize("brk", sorted(HIDDEN_BREAKS), ids=lambda c: f"U+{ord(c):04X}")
def test_a_hidden_line_break_in_a_plain_or_block_value_is_refused(tmp_path, brk):
    """A break in a plain value or a block text ends it early to YAML: refused too."""
    assert doc_error(tmp_path, f"name: a{brk}b: 1\n").line == 1
    assert doc_error(tmp_path, f"grid: |\n  ..{brk}x: 1\n  ..\n").line == 2


def test_a_hidden_line_break_inside_quotes_is_text(tmp_path):
    """Inside quotes a line separator is a character of the text, as YAML reads it."""
    assert value_of(tmp_path, 'v: "a\u2028b"\n') == "a\u2028b"
    assert value_of(tmp_path, "v: 'a\u2029b'\n") == "a\u2029b"


def test_a_hidden_line_break_before_a_syntax_error_is_named(tmp_path):
    """When the break is what broke the YAML, the break is the error, not the parser's puzzle."""
    err = doc_error(tmp_path, "a: 1\nb: [1,\u2028 c: 2\n")
    assert "U+2028" in err.message and err.line == 2


def test_lines_are_counted_as_editors_count_them(tmp_path):
    """CR-only and CRLF files: the line and column are the editor's, not PyYAML's index arithmetic."""
    text = "a: 1\rb: 2\rc: [1,\r"
    cr = doc_error(tmp_path, text)
    crlf = doc_error(tmp_path, text.replace("\r", "\r\n"))
    assert cr.line == crlf.line == 4
    assert doc_error(tmp_path, "a: 1\rb: 2\r# x\u2028y: 3\r").line == 3


# --- counting before building ------------------------------------------------------------------------


def test_a_file_with_too_many_values_is_refused_before_any_node_is_built(tmp_path, monkeypatch):
    """A 16 MB list cost 3 GB as nodes: values are counted while parsing, and nothing is composed."""

    def no_compose(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise AssertionError("composed a file that is over the value limit")

    monkeypatch.setattr(yamlspec.yaml, "compose_all", no_compose)
    err = doc_error(tmp_path, "junk: [" + ",".join(["0"] * (MAX_VALUES + 1)) + "]\n")
    assert f"more than {MAX_VALUES} values" in err.message and err.line == 1


def test_a_file_at_the_value_limit_loads(tmp_path):
    """The limit is on values, not bytes: a long list under it composes."""
    path = tmp_path / "f.yaml"
    path.write_text("junk: [" + ",".join(["0"] * (MAX_VALUES - 10)) + "]\n")
    assert len(Document(path).root.value[0][1].value) == MAX_VALUES - 10


def test_aliases_that_expand_past_the_limit_are_refused(tmp_path):
    """Rows repeated by alias, and nested "billion laughs" aliases, are counted as they expand."""
    row = "[" + ", ".join(["0"] * 1000) + "]"
    err = doc_error(tmp_path, f"map:\n  grid: [&r {row}" + ", *r" * 300 + "]\n")
    assert "aliases (*name) expand" in err.message and (err.line, err.column) == (2, 9)
    bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]\n" for i in range(1, 10)
    )
    assert "aliases (*name) expand" in doc_error(tmp_path, bomb).message


def test_a_few_aliases_are_fine(tmp_path):
    """Aliases that stay small (a shared value) load."""
    path = tmp_path / "f.yaml"
    path.write_text("a: &x [1, 2]\nb: *x\n")
    assert Document(path).root.value[1][1].value[0].value == "1"


def test_an_alias_inside_what_it_names_is_refused(tmp_path):
    """``&a [*a]`` is a list that holds itself: refused, not walked forever."""
    assert "refers to the list or mapping that holds it" in doc_error(tmp_path, "a: &x [1, *x]\n").message


# --- tags ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ("!!python/object/apply:os.system ['true']", "the tag !!python/object/apply:os.system is not allowed"),
        ("!!binary aGVsbG8=", "the tag !!binary is not allowed"),
        ("!foo x", "the tag !foo is not allowed"),
        ("2001-12-14", "'2001-12-14' reads as a special YAML value (!!timestamp); put it in quotes"),
        ("=", "reads as a special YAML value (!!value)"),
    ],
)
def test_tags_are_refused_in_words(tmp_path, value, words):
    """Only plain values: a written tag is named short; a date YAML guessed is explained (quote it)."""
    assert words in doc_error(tmp_path, f"v: {value}\n").message


def test_merge_keys_are_named_as_such(tmp_path):
    """``<<`` is a merge key to YAML: the user wrote no tag, so the message says merge keys."""
    err = doc_error(tmp_path, "base: &b {a: 1}\nv:\n  <<: *b\n")
    assert err.message == "merge keys (<<) are not supported; write each field out" and err.line == 3


# --- scalars ------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ('!!int ""', "cannot read '' as a whole number"),
        ('!!float ""', "cannot read '' as a number"),
        ('!!int "-"', "cannot read '-' as a whole number"),
        ("!!bool maybe", "cannot read 'maybe' as true or false"),
        ('!!float "abc"', "cannot read 'abc' as a number"),
        ('!!int "abc"', "cannot read 'abc' as a whole number"),
        ("9" * 5000, "a whole number of 5000 digits is too long to read"),
        ('!!int "' + "9" * 5000 + '"', "a whole number of 5000 digits is too long to read"),
    ],
)
def test_a_value_that_cannot_be_built_is_one_line_in_words(tmp_path, value, message):
    """Every constructor failure (IndexError, KeyError, ValueError inside PyYAML) says what it could not read."""
    assert scalar_error(tmp_path, value) == message


@pytest.mark.parametrize("loader", LOADERS, ids=["py", "c"])
@pytest.mark.parametrize(
    ("text", "value"), [("6.096e1", 60.96), ("5E0", 5.0), ("1.0e300", 1e300), ("1e-3", 0.001), ("-2.5E+2", -250.0)]
)
def test_numbers_with_an_exponent_are_numbers_under_either_parser(tmp_path, monkeypatch, loader, text, value):
    """YAML 1.1 reads 1e-3 as text; btnav reads it as the number, under libyaml (style '') as under PyYAML."""
    monkeypatch.setattr(yamlspec, "_LOADER", loader)
    assert value_of(tmp_path, f"v: {text}\n") == value
    assert value_of(tmp_path, f"v: '{text}'\n") == text  # quoted, it is text


def test_kind_of_never_shows_more_than_a_short_value(tmp_path):
    """Messages quote at most a few dozen characters of a value, whatever its size."""
    path = tmp_path / "v.yaml"
    path.write_text(f"n: {'9' * 3000}\nt: {'x' * 3000}\n")
    doc = Document(path)
    assert all(len(kind_of(value)) < 60 for _, value in doc.root.value)


# --- syntax errors ------------------------------------------------------------------------------------


@pytest.mark.parametrize("loader", LOADERS, ids=["py", "c"])
@pytest.mark.parametrize(
    ("text", "line"),
    [("keypoints:\n\thome: [9, 0]\n", 2), ("keypoints:\n  home: [9, 0]\n\ta: [0, 7]\n", 3)],
    ids=["first", "later"],
)
def test_a_tab_in_the_indentation_says_so(tmp_path, monkeypatch, loader, text, line):
    """A tab before a key is the classic YAML mistake: the message says tabs, at the tab."""
    monkeypatch.setattr(yamlspec, "_LOADER", loader)
    err = doc_error(tmp_path, text)
    assert err.message == "tabs are not allowed for indentation in YAML; indent with spaces"
    assert (err.line, err.column) == (line, 1)


@pytest.mark.parametrize(
    ("text", "line"),
    [
        ("keypoints:\n  home: [9, 0]\n a: [0, 7]\n  b: [4, 4]\nstart: home\n", 3),
        ("keypoints:\n  home: [9, 0]\n    a: [0, 7]\nstart: home\n", 3),
        ("map:\n  grid:\n    - '....'\n   - '....'\n", 4),
        ("map:\n  cell: 1\n   grid: 2\n", 3),
    ],
    ids=["under", "over", "list", "value"],
)
def test_an_indentation_mistake_names_the_line_to_check(tmp_path, text, line):
    """Under- or over-indenting a line: the parser's words, plus the line whose indentation to check."""
    err = doc_error(tmp_path, text)
    assert err.message.startswith("YAML syntax: ") and err.message.endswith(f"check the indentation of line {line}")
    assert err.line == line


def test_a_key_over_yamls_length_limit_says_so(tmp_path):
    """libyaml reads at most 1024 characters of a key; a longer one is named, not "could not find ':'"."""
    err = doc_error(tmp_path, "k" * 100_000 + ": 1\n")
    assert "a key longer than 1024 characters" in err.message and err.line == 1
    assert len(str(err)) < 300


def test_a_control_character_is_named_at_its_line_and_column(tmp_path):
    """A control character: its code at its own line and column, without PyYAML's "<unicode string>"."""
    err = doc_error(tmp_path, 'name: x\nmap: é\n# ü\nbad: "a\x07b"\n')
    assert (err.line, err.column) == (4, 8)
    assert err.message == "the control character U+0007 is not allowed in YAML; delete it"


def test_no_message_carries_pyyamls_positions(tmp_path):
    """No message shows PyYAML's internal "<unicode string>, position N" or its "line N, column M" text."""
    for text in ["a: [1,\n", "a: 'x\n", "a: \x07\n", "- a\nb: 1\n", "a: *nope\n"]:
        message = str(doc_error(tmp_path, text))
        assert "<unicode string>" not in message and "position" not in message and "column" not in message


# --- the document's shape ------------------------------------------------------------------------------


def test_an_empty_or_null_scenario_is_the_default_world(tmp_path):
    """A scenario may be empty or null (the mission's world as it is); a list is refused with scenario fields."""
    for text in ["", "~\n", "# only a comment\n"]:
        (tmp_path / "s.yaml").write_text(text)
        assert Document(tmp_path / "s.yaml", "scenario", allow_empty=True).root.value == []
    (tmp_path / "s.yaml").write_text("- a\n")
    with pytest.raises(MissionError, match=r"a scenario is a mapping of fields \(world: \.\.\., obstacles"):
        Document(tmp_path / "s.yaml", "scenario", allow_empty=True)


def test_a_long_unknown_key_is_shown_short(tmp_path):
    """An unknown key of 100 000 characters (an explicit ``? key``) is quoted short in one line."""
    path = tmp_path / "f.yaml"
    path.write_text("? " + "k" * 100_000 + "\n: 1\n")
    doc = Document(path)
    with pytest.raises(MissionError) as info:
        doc.unknown_keys(doc.mapping(doc.root, ""), ["name"], "")
    assert len(str(info.value)) < 300 and "unknown key 'kkk" in str(info.value)


# --- files a document names ----------------------------------------------------------------------------


def included(tmp_path: Path, rel: str) -> Path:
    (tmp_path / "m").mkdir(exist_ok=True)
    path = tmp_path / "m" / "m.yaml"
    path.write_text(f"file: {rel}\n")
    doc = Document(path)
    return doc.include(doc.root.value[0][1], "map.file", "map file")


@pytest.mark.parametrize("rel", ["../outside.txt", "/etc/passwd", "link-out.txt", "'../m/../outside.txt'"])
def test_a_named_file_outside_the_folder_is_refused_unread(tmp_path, monkeypatch, rel):
    """``file:`` outside the document's folder (after resolving links) is refused before it is opened, so
    nothing of it (contents, shape, even whether it exists) shows in the message."""
    monkeypatch.delenv(MAP_ANYWHERE, raising=False)
    (tmp_path / "outside.txt").write_text("root:x:0:0:secret\n")
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "link-out.txt").symlink_to(tmp_path / "outside.txt")
    with pytest.raises(MissionError) as info:
        included(tmp_path, rel)
    assert "outside the mission's folder" in info.value.message and MAP_ANYWHERE in info.value.message
    assert "secret" not in str(info.value) and info.value.line == 1


def test_a_named_file_inside_the_folder_is_found(tmp_path, monkeypatch):
    """A file beside the document, in a folder under it, or linked to one inside, is allowed."""
    monkeypatch.delenv(MAP_ANYWHERE, raising=False)
    (tmp_path / "m" / "maps").mkdir(parents=True)
    (tmp_path / "m" / "maps" / "x.txt").write_text("..\n")
    (tmp_path / "m" / "link.txt").symlink_to(tmp_path / "m" / "maps" / "x.txt")
    assert included(tmp_path, "maps/x.txt") == tmp_path / "m" / "maps" / "x.txt"
    assert included(tmp_path, "link.txt").resolve() == (tmp_path / "m" / "maps" / "x.txt")


def test_the_user_may_allow_files_anywhere(tmp_path, monkeypatch):
    """BTNAV_MAP_ANYWHERE=1 in the environment (the user's choice, never the file's) lifts the rule."""
    monkeypatch.setenv(MAP_ANYWHERE, "1")
    assert included(tmp_path, "../outside.txt") == tmp_path / "m" / ".." / "outside.txt"
