"""`btnav tree`: text with a legend, dot with plain names and a legend, svg / png drawn by Graphviz,
visits folded on request (or when there are many), the format taken from -o FILE's extension."""

from __future__ import annotations

import re
import shutil
import struct
import subprocess
import sys

import pydot
import pytest

from btnav import blackboard as bb
from btnav.formats.mission import load_mission
from btnav.trees.mission import create_mission_tree
from btnav.trees.render import dot_tree, node_kind, rows, text_tree
from tests.helpers import MISSIONS, REPO

needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")


def btnav(*args: str) -> subprocess.CompletedProcess[bytes]:
    return subprocess.run([sys.executable, "-m", "btnav", *args], capture_output=True, cwd=REPO)


def tree_of(name: str):  # type: ignore[no-untyped-def]
    mission = load_mission(MISSIONS / name)
    bb.reset(mission)
    return create_mission_tree(mission)


@pytest.mark.parametrize("fmt", ["ascii", "unicode"])
def test_text_tree(fmt):
    """The text tree names every visit in order, home last, and ends with a legend of its symbols."""
    out = btnav("tree", "missions/paper.yaml", "--format", fmt)
    assert out.returncode == 0
    text = out.stdout.decode()
    assert "Visit home" in text and text.index("Visit home") > text.index("Visit a")
    assert "sequence" in text.splitlines()[-1]


def test_unicode_differs_from_ascii():
    """--format unicode draws with its own symbols, not the ASCII ones."""
    ascii_text = btnav("tree", "missions/paper.yaml", "--format", "ascii").stdout.decode()
    unicode_text = btnav("tree", "missions/paper.yaml", "--format", "unicode").stdout.decode()
    assert "{-}" in ascii_text and "{-}" not in unicode_text and "⇒" in unicode_text


def test_blackboard_access_listed():
    """--blackboard lists the keys each behaviour reads and writes."""
    text = btnav("tree", "missions/paper.yaml", "--blackboard").stdout.decode()
    assert "Drive: reads" in text and "/cmd/motion" in text


def test_dot_parses_with_pydot():
    """The dot output parses as one graph with a node per behaviour, plus the legend."""
    out = btnav("tree", "missions/paper.yaml", "--format", "dot", "--blackboard")
    assert out.returncode == 0
    graphs = pydot.graph_from_dot_data(out.stdout.decode())
    assert graphs and len(graphs[0].get_nodes()) > 20


def test_dot_names_are_plain_and_drawable():
    """Repeated names stay plain (no 'Step*'), no glyph a font may lack, the graph named after the mission."""
    dot = dot_tree(tree_of("paper.yaml"))
    assert "*" not in dot and "pastafarianism" not in dot
    assert all(ord(ch) < 128 for ch in dot), "a non-ASCII glyph in the dot text"
    assert dot.count("label=<Step>") == 4 and 'digraph "btnav tree: Mission paper-figure"' in dot
    assert "cluster_legend" in dot and "Selector: the first child" in dot


def test_kinds():
    """Sequences, selectors, decorators and actions are told apart."""
    kinds = {node.name: node_kind(node) for node in tree_of("paper.yaml").iterate()}
    assert kinds["Step"] == "sequence" and kinds["Drive or avoid"] == "selector"
    assert kinds["Step until arrived"] == "decorator" and kinds["Drive"] == "action"
    assert kinds["At a?"] == "condition"


def test_collapse_folds_every_visit_but_one():
    """collapse=True keeps the first visit open and folds the others, saying how much each hides."""
    root = tree_of("paper.yaml")
    whole = list(rows(root))
    drawn = list(rows(root, collapse=True))
    folded = [r for r in drawn if r.hidden]
    assert [r.node.name for r in folded] == ["Visit a", "Visit b", "Visit home"]
    per_visit = sum(1 for r in whole if r.node.name == "Visit c") and folded[0].hidden
    assert len(drawn) == len(whole) - 3 * per_visit
    assert f"(+{per_visit} below)" in text_tree(root, collapse=True)


def test_many_visits_fold_by_default():
    """A tree with many visits folds them by default (auto); a small one stays whole."""
    assert any(r.hidden for r in rows(tree_of("warehouse.yaml"), collapse=None))
    assert not any(r.hidden for r in rows(tree_of("paper.yaml"), collapse=None))
    assert "visits, collapsed" in dot_tree(tree_of("warehouse.yaml"), collapse=None)


def png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


@needs_dot
def test_warehouse_picture_is_viewable(tmp_path):
    """The warehouse tree's PNG, with its blackboard access, fits on a screen or two (it was 18596 px wide)."""
    path = tmp_path / "w.png"
    out = btnav("tree", "missions/warehouse.yaml", "--blackboard", "-o", str(path))
    assert out.returncode == 0, out.stderr
    width, height = png_size(path.read_bytes())
    assert width < 2500 and height < 2500


@needs_dot
@pytest.mark.parametrize(("fmt", "magic"), [("svg", b"<svg"), ("png", b"\x89PNG")])
def test_pictures_through_graphviz(tmp_path, fmt, magic):
    """svg and png are drawn by Graphviz into the file named, the format from its extension."""
    path = tmp_path / f"tree.{fmt}"
    out = btnav("tree", "missions/paper.yaml", "-o", str(path))
    assert out.returncode == 0, out.stderr
    assert magic in path.read_bytes()[:1000]


@needs_dot
def test_svg_goes_to_standard_output():
    """SVG is text: without -o it is written to standard output."""
    out = btnav("tree", "missions/paper.yaml", "--format", "svg")
    assert out.returncode == 0 and b"<svg" in out.stdout and b"Legend" in out.stdout


def test_an_unknown_extension_is_refused(tmp_path):
    """-o t.jpg names no format: one line, exit 2, nothing written."""
    out = btnav("tree", "missions/paper.yaml", "-o", str(tmp_path / "t.jpg"))
    assert out.returncode == 2 and out.stderr.count(b"\n") == 1
    assert not list(tmp_path.iterdir())


def test_text_extension_writes_text(tmp_path):
    """-o tree.txt writes the ASCII tree (not a picture)."""
    path = tmp_path / "tree.txt"
    assert btnav("tree", "missions/paper.yaml", "-o", str(path)).returncode == 0
    assert re.search(r"^\[-\] Mission paper-figure$", path.read_text(), re.M)


def test_without_graphviz_svg_says_how_to_install(tmp_path):
    """Without Graphviz on the PATH, svg exits 2 with the install line."""
    env = {"PATH": str(tmp_path), "PYTHONPATH": str(REPO)}
    out = subprocess.run(
        [sys.executable, "-m", "btnav", "tree", "missions/paper.yaml", "-o", str(tmp_path / "t.svg")],
        capture_output=True,
        cwd=REPO,
        env=env,
    )
    assert out.returncode == 2
    assert b"apt-get install graphviz" in out.stderr and out.stderr.count(b"\n") == 1
