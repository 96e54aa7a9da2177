"""`btnav map`: the grid, key points, the planned route and the path driven, as text with a legend or as
a picture with filled walls, axes, a legend beside the map, visited key points and the end marked."""

from __future__ import annotations

import struct
import subprocess
import sys

import pytest

from btnav.formats.mission import load_mission
from btnav.tools.mapview import MAX_MAP_PX, Drive, cell_px, drive_of, keypoint_symbols, picture
from tests.helpers import MISSIONS, REPO
from tests.tools.viewing import mission_trace

matplotlib = pytest.importorskip("matplotlib", reason="pictures need the plot extra")


def btnav(*args: str) -> subprocess.CompletedProcess[bytes]:
    return subprocess.run([sys.executable, "-m", "btnav", *args], capture_output=True, cwd=REPO)


def test_text_map_with_route():
    """The text map keeps the grid's shape, marks the route, and its legend explains every mark."""
    out = btnav("map", "missions/paper.yaml", "--route")
    assert out.returncode == 0
    lines = out.stdout.decode().splitlines()
    assert [len(line) for line in lines[:10]] == [8] * 10
    assert "*" in "".join(lines[:10])
    assert lines[10] == "# wall  . floor  * route"
    assert lines[11] == "key points: h home, a a, b b, c c"


def test_keypoint_symbols_are_their_initials_when_they_can_be():
    """A key point is drawn with its own first character unless another shares it or the map uses it."""
    mission = load_mission(MISSIONS / "mall.yaml")
    symbols = keypoint_symbols(mission)
    assert len(set(symbols.values())) == len(symbols)
    assert not set(symbols.values()) & set("#.*o@")
    assert symbols["info-desk"] == "i"


def test_map_with_driven_path(tmp_path):
    """A trace's cells are drawn as the path driven, and the legend says what 'o' is."""
    trace = mission_trace(tmp_path)
    out = btnav("map", "missions/paper.yaml", "--trace", str(trace))
    assert out.returncode == 0 and b"o driven" in out.stdout


def test_trace_of_another_mission_is_refused(tmp_path):
    """A trace recorded with another mission is one line naming the trace, exit 2."""
    trace = mission_trace(tmp_path)
    out = btnav("map", "missions/mall.yaml", "--trace", str(trace))
    assert (
        out.returncode == 2
        and out.stderr.count(b"\n") == 1
        and b"is not the mission this trace was recorded on" in out.stderr
    )


@pytest.mark.parametrize(("ext", "magic"), [("png", b"\x89PNG"), ("svg", b"<svg")])
def test_picture_format_from_the_extension(tmp_path, ext, magic):
    """-o map.png and -o map.svg draw pictures of that format."""
    path = tmp_path / f"map.{ext}"
    out = btnav("map", "missions/paper.yaml", "--route", "-o", str(path))
    assert out.returncode == 0, out.stderr
    assert magic in path.read_bytes()[:1000]


def test_svg_goes_to_standard_output():
    """SVG is text, so it may go to standard output."""
    out = btnav("map", "missions/paper.yaml", "--format", "svg")
    assert out.returncode == 0 and b"<svg" in out.stdout


def test_picture_says_what_it_shows(tmp_path):
    """With a trace: walls, route, path driven, its end, visited and unvisited key points in the legend."""
    trace = mission_trace(tmp_path, "missions/mall.yaml", "--max-time", "40")
    path = tmp_path / "m.svg"
    assert btnav("map", "missions/mall.yaml", "--route", "--trace", str(trace), "-o", str(path)).returncode == 0
    svg = path.read_text()
    for label in (
        "wall",
        "planned route",
        "path driven (believed)",
        "end (failure) at",
        "key point, visited",
        "key point, not visited",
        "column",
        "row",
    ):
        assert label in svg, label


def test_true_path_beside_the_believed_one():
    """A simulated trace's true poses are drawn beside the cells believed, with a legend entry."""
    ticks = [{"cell": [9, 0], "true_pose": [9.0, 0.0, 0.0]}, {"cell": [9, 1], "true_pose": [9.02, 0.98, 90.0]}]
    drive = drive_of(ticks, {"visited": [], "status": "failure"})
    assert drive.cells == [(9, 0), (9, 1)] and drive.true_path == [(9.0, 0.0), (9.02, 0.98)]
    svg = picture(load_mission(MISSIONS / "paper.yaml"), "svg", (), drive)
    assert isinstance(svg, str) and "true path (simulator)" in svg


def test_a_huge_map_stays_a_bounded_picture(tmp_path):
    """A 2000 x 2000 map draws in bounded size (about MAX_MAP_PX a side), not a 40,000-pixel image."""
    (tmp_path / "g.txt").write_text(("." * 2000 + "\n") * 2000)
    (tmp_path / "g.yaml").write_text(
        "version: 1\nname: g2000\nmap: {cell_size_cm: 50, file: g.txt}\n"
        "keypoints: {home: [0, 0], far: [1999, 1999]}\nstart: home\nstart_facing: forward\n"
        "bearings: {forward: 0, right: 90, backward: 180, left: 270}\n"
    )
    mission = load_mission(tmp_path / "g.yaml")
    assert cell_px(mission) * 2000 <= MAX_MAP_PX
    data = picture(mission, "png", (), Drive())
    width, height = struct.unpack(">II", data[16:24])
    assert width < MAX_MAP_PX + 600 and height < MAX_MAP_PX + 600


def test_png_to_a_terminal_is_refused():
    """Binary output to a terminal is a usage error (a pipe or -o FILE is fine)."""
    code = (
        "import sys, btnav.cli as c; sys.stdout.isatty = lambda: True; "
        "sys.exit(c.main(['map', 'missions/paper.yaml', '--format', 'png']))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, cwd=REPO)
    assert out.returncode == 2 and out.stderr.count(b"\n") == 1
