"""`btnav tree`: ASCII / unicode text, dot that pydot parses, svg / png drawn by Graphviz."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pydot
import pytest

from tests.helpers import REPO


def btnav(*args: str) -> subprocess.CompletedProcess[bytes]:
    return subprocess.run([sys.executable, "-m", "btnav", *args], capture_output=True, cwd=REPO)


@pytest.mark.parametrize("fmt", ["ascii", "unicode"])
def test_text_tree(fmt):
    """The text tree names every visit in order, home last."""
    out = btnav("tree", "missions/paper.yaml", "--format", fmt)
    assert out.returncode == 0
    text = out.stdout.decode()
    assert "Visit home" in text and text.index("Visit home") > text.index("Visit a")


def test_blackboard_access_listed():
    """--blackboard lists the keys each behaviour reads and writes."""
    text = btnav("tree", "missions/paper.yaml", "--blackboard").stdout.decode()
    assert "Drive: reads" in text and "/cmd/motion" in text


def test_dot_parses_with_pydot():
    """The dot output parses as one graph with a node per behaviour."""
    out = btnav("tree", "missions/paper.yaml", "--format", "dot", "--blackboard")
    assert out.returncode == 0
    graphs = pydot.graph_from_dot_data(out.stdout.decode())
    assert graphs and len(graphs[0].get_nodes()) > 20


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")
@pytest.mark.parametrize(("fmt", "magic"), [("svg", b"<svg"), ("png", b"\x89PNG")])
def test_pictures_through_graphviz(tmp_path, fmt, magic):
    """svg and png are drawn by Graphviz into the given file."""
    path = tmp_path / f"tree.{fmt}"
    out = btnav("tree", "missions/paper.yaml", "--format", fmt, "-o", str(path))
    assert out.returncode == 0, out.stderr
    assert magic in path.read_bytes()[:1000]


def test_without_graphviz_svg_says_how_to_install(tmp_path):
    """Without Graphviz on the PATH, svg exits 2 with the install line."""
    env = {"PATH": str(tmp_path), "PYTHONPATH": str(REPO)}
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "btnav",
            "tree",
            "missions/paper.yaml",
            "--format",
            "svg",
            "-o",
            str(tmp_path / "t.svg"),
        ],
        capture_output=True,
        cwd=REPO,
        env=env,
    )
    assert out.returncode == 2
    assert b"apt-get install graphviz" in out.stderr and out.stderr.count(b"\n") == 1
