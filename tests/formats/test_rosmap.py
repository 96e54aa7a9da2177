"""ROS maps: map_server's pixel rules, the PGM and PNG readers, downsampling to cells, export, the mission key."""

from __future__ import annotations

import io
import math
import os
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from btnav.cli import main
from btnav.errors import MissionError
from btnav.formats.mission import load_mission, mission_schema
from btnav.formats.rosmap import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    Image,
    classify,
    decode_image,
    downsample,
    load_ros_grid,
    read_ros_map,
    write_ros_map,
)
from btnav.planning.grid import Grid
from tests.formats.images import CHANNELS, chunk, pgm, png
from tests.helpers import MISSIONS

F, X, U = 254, 0, 205  # what map_saver writes for free, occupied (X) and unknown pixels

MAP_YAML = """\
image: {image}
resolution: {resolution}
origin: [-10.000000, -10.000000, 0.000000]
negate: {negate}
occupied_thresh: 0.65
free_thresh: 0.196
{extra}"""


def write_map(
    folder: Path, data: bytes, image: str = "map.pgm", resolution: float = 0.1, negate: int = 0, extra: str = ""
) -> Path:
    """A map_server YAML and its image in ``folder``; returns the YAML's path."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / image).write_bytes(data)
    path = folder / "map.yaml"
    path.write_text(MAP_YAML.format(image=image, resolution=resolution, negate=negate, extra=extra))
    return path


def rows_of(grid: Grid) -> list[str]:
    return grid.to_rows()


# --- a map as map_saver writes it -----------------------------------------------------------------------

# 5 x 7 pixels of 10 cm, cells of 20 cm: 2 x 2 pixels a cell, the last cell row and column half past the edge.
SAVED = np.array(
    [
        [F, F, F, F, F, F, F],
        [F, F, F, F, F, X, F],
        [F, F, F, F, F, F, F],
        [F, U, F, F, F, F, F],
        [F, F, F, F, F, F, F],
    ]
)


def test_map_saver_pgm_downsampled_cell_by_cell(tmp_path):
    """Any occupied or unknown pixel blocks its cell, and so does the half of a cell past the image's edge."""
    grid, raw = load_ros_grid(write_map(tmp_path, pgm(SAVED)), cell_size_cm=20)
    assert rows_of(grid) == ["..##", "#..#", "####"]
    assert raw.startswith(b"image: map.pgm") and raw.endswith(pgm(SAVED))


@pytest.mark.parametrize(
    "fraction, expected",
    [
        (0.25, ["...#", "...#", "####"]),  # one bad pixel of four is not more than a quarter
        (0.5, ["....", "....", "...#"]),  # half past the edge is not more than half; the corner is 3/4
        (0.75, ["....", "....", "...."]),
    ],
)
def test_occupied_fraction(tmp_path, fraction, expected):
    """A cell is blocked when more than the fraction of its pixels are occupied, unknown or past the edge."""
    grid, _ = load_ros_grid(write_map(tmp_path, pgm(SAVED)), cell_size_cm=20, occupied_fraction=fraction)
    assert rows_of(grid) == expected


def test_row_zero_is_the_image_top(tmp_path):
    """The image's top row is grid row 0 and its left column grid column 0 (no flip, unlike OccupancyGrid.data)."""
    grey = np.full((4, 6), F)
    grey[0, 0] = X
    grid, _ = load_ros_grid(write_map(tmp_path, pgm(grey)), cell_size_cm=10)
    assert grid.shape == (4, 6) and grid.blocked[0, 0] and grid.blocked.sum() == 1


def test_cells_not_a_whole_number_of_pixels(tmp_path):
    """60.96 cm cells over 5 cm pixels: a wall pixel straddling two cells blocks both; a clear cell stays free."""
    grey = np.full((25, 25), F)
    grey[:, 12] = X  # pixel column 12 spans 60-65 cm: cell 0 ends at 60.96 cm
    grid, _ = load_ros_grid(write_map(tmp_path, pgm(grey), resolution=0.05), cell_size_cm=60.96)
    assert grid.shape == (3, 3)  # 125 cm needs three 60.96 cm cells
    assert rows_of(grid) == ["###", "###", "###"]  # column 2 is mostly past the edge
    grid, _ = load_ros_grid(write_map(tmp_path, pgm(grey), resolution=0.05), cell_size_cm=60.96, occupied_fraction=0.1)
    assert rows_of(grid) == ["..#", "..#", "###"]  # the sliver in cell 0 is under a tenth


def test_a_whole_turtlebot_sized_map(tmp_path):
    """A 384 x 384 map_saver PGM at 5 cm (the TurtleBot3 world's size) imports in the expected shape."""
    grey = np.full((384, 384), U)
    grey[100:284, 100:284] = F
    grey[100:284, [100, 283]] = X
    grey[[100, 283], 100:284] = X
    grid, _ = load_ros_grid(write_map(tmp_path, pgm(grey), resolution=0.05), cell_size_cm=20)
    assert grid.shape == (96, 96)
    assert not grid.blocked[26:70, 26:70].any() and grid.blocked[25, 40] and grid.blocked[:25].all()


# --- map_server's pixel rules ---------------------------------------------------------------------------


def one(colour, alpha=None, maxval=255, negate=False, mode="trinary", occ=0.65, free=0.196) -> int:
    """The class of a single pixel."""
    image = Image(
        np.array(colour, dtype=np.uint16).reshape(1, 1, -1),
        None if alpha is None else np.array([[alpha]], dtype=np.uint16),
        maxval,
    )
    return int(classify(image, negate, occ, free, mode)[0, 0])


@pytest.mark.parametrize(
    "colour, alpha, kwargs, expected",
    [
        ([254], None, {}, FREE),
        ([0], None, {}, OCCUPIED),
        ([205], None, {}, UNKNOWN),  # occ 0.19608: just not under the ROS 1 default free_thresh 0.196
        ([205], None, {"free": 0.25}, FREE),
        ([102], None, {"occ": 0.6}, UNKNOWN),  # occ == occupied_thresh is not above it
        ([153], None, {"free": 0.4}, UNKNOWN),  # occ == free_thresh is not below it
        ([0], None, {"negate": True}, FREE),
        ([255], None, {"negate": True}, OCCUPIED),
        ([254, 254, 254], None, {}, FREE),
        ([255, 255, 0], None, {}, UNKNOWN),  # the mean of R, G and B: 170
        ([65535], None, {"maxval": 65535}, FREE),
        ([30000], None, {"maxval": 65535}, UNKNOWN),
        ([1], None, {"maxval": 1}, FREE),  # a 1-bit image
        # Trinary averages the alpha in (a grey sample counting as three): transparent black is occupied.
        ([0], 0, {}, OCCUPIED),
        ([254], 0, {}, UNKNOWN),
        ([254, 254, 254], 255, {}, FREE),
        # Scale: not opaque is unknown; between the thresholds is a probability, free to Nav2's static layer.
        ([254], 254, {"mode": "scale"}, UNKNOWN),
        ([254], 255, {"mode": "scale"}, FREE),
        ([128], None, {"mode": "scale"}, FREE),
        ([50], 255, {"mode": "scale"}, OCCUPIED),
        ([50], None, {"mode": "scale", "negate": True}, FREE),
        # Raw: the grey value is the occupancy 0..100; above 100 unknown.
        ([100], None, {"mode": "raw"}, OCCUPIED),
        ([99], None, {"mode": "raw"}, FREE),
        ([0], None, {"mode": "raw", "negate": True}, FREE),
        ([101], None, {"mode": "raw"}, UNKNOWN),
    ],
)
def test_pixel_rules(colour, alpha, kwargs, expected):
    """Each pixel's class follows nav2_map_server's loadMapFromFile, thresholds strict."""
    assert one(colour, alpha, **kwargs) == expected


def test_negate_and_scale_in_yaml(tmp_path):
    """``negate: 1`` and ``mode: scale`` from the YAML reach the pixel rules."""
    grey = np.array([[0, 255]])
    ros = read_ros_map(write_map(tmp_path, pgm(grey), negate=1))
    assert ros.classes.tolist() == [[FREE, OCCUPIED]]
    ros = read_ros_map(write_map(tmp_path, pgm(np.array([[128, 0]])), extra="mode: scale\n"))
    assert ros.meta.mode == "scale" and ros.classes.tolist() == [[FREE, OCCUPIED]]


# --- the image readers ----------------------------------------------------------------------------------

PNG_KINDS = [
    (t, d)
    for t, depths in {0: (1, 2, 4, 8, 16), 2: (8, 16), 3: (1, 2, 4, 8), 4: (8, 16), 6: (8, 16)}.items()
    for d in depths
]


@pytest.mark.parametrize("interlace", [False, True])
@pytest.mark.parametrize("colour_type, depth", PNG_KINDS)
def test_png_every_colour_type_and_depth(colour_type, depth, interlace):
    """Every colour type and bit depth, each row with a random filter, interlaced or not, reads back exactly."""
    rng = np.random.default_rng(colour_type * 100 + depth)
    h, w = 13, 19
    top = (1 << depth) - 1
    samples = rng.integers(0, top + 1, (h, w, CHANNELS[colour_type]))
    extra = []
    palette = None
    if colour_type == 3:
        palette = rng.integers(0, 256, (top + 1, 3))
        extra.append(chunk(b"PLTE", palette.astype(np.uint8).tobytes()))
    image = decode_image(png(samples, colour_type, depth, filters=rng, interlace=interlace, extra=extra))
    assert image.maxval == (255 if colour_type == 3 else top)
    if colour_type == 3:
        np.testing.assert_array_equal(image.colour, palette[samples[..., 0]])
    elif colour_type in (4, 6):
        np.testing.assert_array_equal(image.colour, samples[..., :-1])
        np.testing.assert_array_equal(image.alpha, samples[..., -1])
    else:
        np.testing.assert_array_equal(image.colour, samples)
        assert image.alpha is None


@pytest.mark.parametrize("kind", [0, 1, 2, 3, 4])
def test_png_each_filter_on_every_row(kind):
    """A whole image filtered by one type (Paeth and Average take the diagonal path) reads back exactly."""
    rng = np.random.default_rng(kind)
    samples = rng.integers(0, 256, (31, 23, 3))
    image = decode_image(png(samples, 2, 8, filters=kind))
    np.testing.assert_array_equal(image.colour, samples)


def test_png_transparency():
    """tRNS: palette entries get their alpha (255 past the table); a grey key colour is wholly transparent."""
    palette = np.array([[0, 0, 0], [254, 254, 254], [9, 9, 9]])
    index = np.array([[0, 1, 2]]).reshape(1, 3, 1)
    extra = [chunk(b"PLTE", palette.astype(np.uint8).tobytes()), chunk(b"tRNS", bytes([0, 128]))]
    image = decode_image(png(index, 3, 8, extra=extra))
    assert image.alpha.tolist() == [[0, 128, 255]]
    grey = np.array([[7, 8]]).reshape(1, 2, 1)
    image = decode_image(png(grey, 0, 8, extra=[chunk(b"tRNS", (7).to_bytes(2, "big"))]))
    assert image.alpha.tolist() == [[0, 255]]


def test_png_written_by_pillow():
    """Pillow's files (grey, grey+alpha, RGB, RGBA, palette, 1-bit, 16-bit, interlaced) read as Pillow reads them."""
    pil = pytest.importorskip("PIL.Image")
    rng = np.random.default_rng(5)
    a = rng.integers(0, 256, (21, 34, 4), dtype=np.uint8)
    images = {
        "L": pil.fromarray(a[..., 0], "L"),
        "LA": pil.fromarray(a[..., :2], "LA"),
        "RGB": pil.fromarray(a[..., :3], "RGB"),
        "RGBA": pil.fromarray(a, "RGBA"),
        "P": pil.fromarray(a[..., :3], "RGB").quantize(16),
        "1": pil.fromarray(a[..., 0] > 128),
        "I;16": pil.fromarray(a[..., 0].astype(np.uint16) * 257),
    }
    for mode, picture in images.items():
        for interlace in (0, 1):
            out = io.BytesIO()
            picture.save(out, "PNG", interlace=interlace)
            image = decode_image(out.getvalue())
            theirs = pil.open(io.BytesIO(out.getvalue()))
            if mode in ("1", "I;16"):
                expected = np.asarray(theirs).astype(np.uint16)
                np.testing.assert_array_equal(image.colour[..., 0], expected, err_msg=mode)
                continue
            rgba = np.asarray(theirs.convert("RGBA"))
            colour = image.colour if image.colour.shape[2] == 3 else np.repeat(image.colour, 3, axis=2)
            np.testing.assert_array_equal(colour, rgba[..., :3], err_msg=mode)
            if image.alpha is not None:
                np.testing.assert_array_equal(image.alpha, rgba[..., 3], err_msg=mode)


@pytest.mark.parametrize("maxval", [255, 1000, 65535])
@pytest.mark.parametrize("text", [False, True])
def test_pgm_binary_and_text(maxval, text):
    """P5 (8 and 16 bits, big-endian) and P2 read back with their maximum value."""
    grey = np.random.default_rng(maxval).integers(0, maxval + 1, (7, 9))
    image = decode_image(pgm(grey, maxval, text))
    assert image.maxval == maxval
    np.testing.assert_array_equal(image.colour[..., 0], grey)


def test_png_and_pgm_give_the_same_grid(tmp_path):
    """The same map as an 8-bit PNG and as a PGM downsamples to the same grid."""
    grey = np.random.default_rng(2).choice([F, X, U], size=(40, 30), p=[0.8, 0.1, 0.1])
    a, _ = load_ros_grid(write_map(tmp_path / "a", pgm(grey)), cell_size_cm=30)
    b, _ = load_ros_grid(write_map(tmp_path / "b", png(grey[..., None], 0, 8, filters=4), image="map.png"), 30)
    np.testing.assert_array_equal(a.blocked, b.blocked)


def _good_png() -> bytes:
    return png(np.zeros((4, 4, 1)), 0, 8)


def _damaged(data: bytes, at: int) -> bytes:
    return data[:at] + bytes([data[at] ^ 0xFF]) + data[at + 1 :]


@pytest.mark.parametrize(
    "data, message",
    [
        (_damaged(_good_png(), 40), "CRC"),
        (_good_png()[:40], "truncated"),
        (_good_png()[:33] + chunk(b"IEND", b""), "truncated"),  # no image data
        (b"P6\n2 2\n255\n" + bytes(12), "P6 netpbm image is not supported"),
        (b"GIF89a", "neither a PGM"),
        (b"P5\n2 2\n255\n" + bytes(3), "truncated"),
        (b"P5\n2 x\n255\n", "header is damaged"),
        (b"P5\n2 2\n70000\n", "maximum value 70000"),
        (b"P5\n2 2\n100\n" + bytes([0, 0, 0, 200]), "over the maximum"),
        (
            _good_png()[:33] + chunk(b"ABCD", b"") + _good_png()[33:],
            "'ABCD'",
        ),
        (
            b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", (6000).to_bytes(4, "big") * 2 + bytes([8, 0, 0, 0, 0])),
            "over the limit",
        ),
        (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", (4).to_bytes(4, "big") * 2 + bytes([4, 2, 0, 0, 0])), "bit depth 4"),
    ],
)
def test_bad_images_are_one_line(tmp_path, data, message):
    """A damaged, truncated or unsupported image is one MissionError naming the image file."""
    path = write_map(tmp_path, data)
    with pytest.raises(MissionError) as exc:
        read_ros_map(path)
    text = str(exc.value)
    assert message in text and "\n" not in text and str(tmp_path / "map.pgm") in text


def test_unknown_filter_type_refused(tmp_path):
    """A row filter type above 4 is damage, named with its row."""
    import struct
    import zlib

    header = struct.pack(">IIBBBBB", 2, 2, 8, 0, 0, 0, 0)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(bytes([0, 1, 1, 7, 1, 1])))
    with pytest.raises(MissionError, match="row 1 has the unknown filter type 7"):
        read_ros_map(write_map(tmp_path, data + chunk(b"IEND", b"")))


def test_image_that_is_not_a_regular_file(tmp_path):
    """A FIFO (or a folder) as the image is refused at once, never waited on."""
    path = write_map(tmp_path, b"")
    (tmp_path / "map.pgm").unlink()
    os.mkfifo(tmp_path / "map.pgm")
    with pytest.raises(MissionError, match="not a regular file"):
        read_ros_map(path)
    (tmp_path / "map.pgm").unlink()
    with pytest.raises(MissionError, match="no such file"):
        read_ros_map(path)


@pytest.mark.parametrize(
    "change, line, field",
    [
        (("resolution: 0.1\n", ""), 1, "resolution"),
        (("resolution: 0.1", "resolution: 0"), 2, "resolution"),
        (("negate: 0", "negate: 2"), 4, "negate"),
        (("negate: 0", "negate: maybe"), 4, "negate"),
        (("free_thresh: 0.196", "free_thresh: 1.5"), 6, "free_thresh"),
        (("[-10.000000, -10.000000, 0.000000]", "[1, 2]"), 3, "origin"),
        (("free_thresh: 0.196\n", "free_thresh: 0.196\nmode: trinaryy\n"), 7, "mode"),
    ],
)
def test_bad_yaml_points_at_its_line(tmp_path, change, line, field):
    """A wrong field of the map's YAML is one line with that file, its line and the field."""
    path = write_map(tmp_path, pgm(SAVED))
    path.write_text(path.read_text().replace(*change))
    with pytest.raises(MissionError) as exc:
        read_ros_map(path)
    assert exc.value.file == str(path) and exc.value.field == field and exc.value.line == line


def test_unknown_yaml_keys_are_left_alone(tmp_path):
    """Keys map_server does not read either (a slam tool's extras) do not stop the import."""
    path = write_map(tmp_path, pgm(SAVED), extra="cost_translation_table: [1, 2]\n")
    assert read_ros_map(path).classes.shape == (5, 7)


def test_grid_size_limit_before_downsampling(tmp_path):
    """Cells so small the grid would pass the mission limit are refused with the sizes."""
    path = write_map(tmp_path, pgm(SAVED))
    with pytest.raises(MissionError, match="over the limit of 100"):
        load_ros_grid(path, cell_size_cm=1, max_cells=100)


# --- downsampling against a slow reference --------------------------------------------------------------


def reference(bad: np.ndarray, per_cell: Fraction, fraction: Fraction) -> np.ndarray:
    """Cell by cell, pixel by pixel, in exact fractions: the area of bad (or outside) pixels in each cell."""
    h, w = bad.shape
    rows, cols = math.ceil(h / per_cell), math.ceil(w / per_cell)
    out = np.zeros((rows, cols), dtype=bool)

    def overlap(lo: Fraction, hi: Fraction, pixel: int) -> Fraction:
        return max(Fraction(0), min(hi, Fraction(pixel + 1)) - max(lo, Fraction(pixel)))

    for r in range(rows):
        for c in range(cols):
            y0, y1, x0, x1 = r * per_cell, (r + 1) * per_cell, c * per_cell, (c + 1) * per_cell
            area = Fraction(0)
            for i in range(math.floor(y0), math.ceil(y1)):
                for j in range(math.floor(x0), math.ceil(x1)):
                    if i >= h or j >= w or bad[i, j]:
                        area += overlap(y0, y1, i) * overlap(x0, x1, j)
            out[r, c] = area > fraction * per_cell * per_cell
    return out


@st.composite
def pictures(draw):
    """A random bad-pixel image, a rational cell size in pixels, and a fraction."""
    h, w = draw(st.integers(1, 14)), draw(st.integers(1, 14))
    density = draw(st.sampled_from([0.0, 0.05, 0.3, 0.8]))
    seed = draw(st.integers(0, 2**32 - 1))
    bad = np.random.default_rng(seed).random((h, w)) < density
    per_cell = Fraction(draw(st.integers(1, 12)), draw(st.integers(1, 4)))
    fraction = draw(st.sampled_from([Fraction(0), Fraction(1, 10), Fraction(1, 4), Fraction(1, 2), Fraction(9, 10)]))
    return bad, per_cell, fraction


@settings(max_examples=300, deadline=None)
@given(pictures())
def test_downsampling_equals_the_reference(case):
    """The strip-wise numpy downsampling equals the cell-by-cell exact one, for whole and fractional cells."""
    bad, per_cell, fraction = case
    np.testing.assert_array_equal(downsample(bad, float(per_cell), float(fraction)), reference(bad, per_cell, fraction))


def test_downsampling_in_strips_equals_one_pass(monkeypatch):
    """Cutting the image into strips of rows changes nothing."""
    import btnav.formats.rosmap as rosmap

    bad = np.random.default_rng(9).random((203, 157)) < 0.02
    whole = downsample(bad, 6.5, 0.1)
    monkeypatch.setattr(rosmap, "_STRIP_PIXELS", 500)
    np.testing.assert_array_equal(downsample(bad, 6.5, 0.1), whole)


# --- export, round trips, the mission key and the commands ----------------------------------------------


@pytest.mark.parametrize("mission", sorted(p.name for p in MISSIONS.glob("*.yaml")))
def test_export_then_import_is_the_same_grid(tmp_path, mission):
    """Every shipped mission's grid written as a ROS map reads back cell for cell, as map_server would read it."""
    m = load_mission(MISSIONS / mission)
    image = write_ros_map(m.grid, m.cell_size_cm, tmp_path / "out.yaml")
    assert image == tmp_path / "out.pgm"
    ros = read_ros_map(tmp_path / "out.yaml")
    assert ros.meta.resolution * 100 == pytest.approx(m.cell_size_cm) and ros.meta.origin == (0.0, 0.0, 0.0)
    assert ros.classes.shape == m.grid.shape and set(np.unique(ros.classes)) <= {FREE, OCCUPIED}
    grid, _ = load_ros_grid(tmp_path / "out.yaml", m.cell_size_cm)
    np.testing.assert_array_equal(grid.blocked, m.grid.blocked)
    pixels = decode_image(image.read_bytes()).colour[..., 0]
    assert set(np.unique(pixels)) <= {0, 254}


ROS_MISSION = """\
name: ros-floor
map:
  ros: {ros}
  cell_size_cm: 20
keypoints:
  home: [0, 0]
  a: [0, 1]
start: home
bearings: {{forward: 0, right: 90, backward: 180, left: 270}}
"""


def test_mission_with_a_ros_map(tmp_path):
    """``map: {ros: ...}`` is read relative to the mission; the digest covers the image's bytes."""
    write_map(tmp_path / "maps", pgm(SAVED))
    path = tmp_path / "m.yaml"
    path.write_text(ROS_MISSION.format(ros="maps/map.yaml"))
    m = load_mission(path)
    assert rows_of(m.grid) == ["..##", "#..#", "####"] and m.cell_size_cm == 20
    changed = SAVED.copy()
    changed[4, 0] = 250  # still free: the grid stays, the digest does not
    write_map(tmp_path / "maps", pgm(changed))
    again = load_mission(path)
    assert rows_of(again.grid) == rows_of(m.grid) and again.digest != m.digest


def test_mission_ros_map_errors(tmp_path):
    """A missing ROS map, or a ROS map beside grid, is one line at the mission's map field."""
    path = tmp_path / "m.yaml"
    path.write_text(ROS_MISSION.format(ros="nope.yaml"))
    with pytest.raises(MissionError) as exc:
        load_mission(path)
    assert (exc.value.file, exc.value.line, exc.value.field) == (str(path), 3, "map.ros")
    assert "nope.yaml: no such file" in exc.value.message
    write_map(tmp_path, b"P6\n")
    path.write_text(ROS_MISSION.format(ros="map.yaml"))
    with pytest.raises(MissionError, match=r"m.yaml:3:8: error: map.ros: .*map.pgm: a P6"):
        load_mission(path)
    path.write_text(ROS_MISSION.format(ros="map.yaml").replace("  cell_size_cm: 20\n", "  grid: '..'\n"))
    with pytest.raises(MissionError, match="one of 'grid', 'file' or 'ros'"):
        load_mission(path)


def test_occupied_fraction_only_with_ros(tmp_path):
    """``occupied_fraction`` downsamples a ROS map; beside a text grid it is refused."""
    write_map(tmp_path, pgm(SAVED))
    path = tmp_path / "m.yaml"
    path.write_text(
        ROS_MISSION.format(ros="map.yaml").replace("cell_size_cm: 20", "cell_size_cm: 20\n  occupied_fraction: 0.5")
    )
    assert rows_of(load_mission(path).grid) == ["....", "....", "...#"]
    path.write_text(path.read_text().replace("  ros: map.yaml\n", "  grid: '....'\n"))
    with pytest.raises(MissionError, match="map.occupied_fraction: only a ROS map"):
        load_mission(path)


def test_schema_knows_the_ros_key(tmp_path):
    """The JSON Schema accepts ``map: {ros: ...}`` and still asks for exactly one map source."""
    jsonschema = pytest.importorskip("jsonschema")
    mission = {
        "map": {"ros": "map.yaml", "cell_size_cm": 20, "occupied_fraction": 0.2},
        "keypoints": {"home": [0, 0]},
        "start": "home",
        "bearings": {"forward": 0, "right": 90, "backward": 180, "left": 270},
    }
    jsonschema.validate(mission, mission_schema())
    mission["map"]["grid"] = "."
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(mission, mission_schema())


def test_import_map_command(tmp_path, capsys):
    """``btnav import-map`` writes the grid text a mission's ``map: {file: ...}`` reads and prints its size."""
    path = write_map(tmp_path, pgm(SAVED))
    out = tmp_path / "grid.txt"
    assert main(["import-map", str(path), "--cell-size-cm", "20", "-o", str(out)]) == 0
    assert "3 x 4 grid" in capsys.readouterr().out
    assert out.read_text() == "..##\n#..#\n####\n"
    assert main(["import-map", str(tmp_path / "none.yaml"), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no such file" in err


def test_export_map_command(tmp_path, capsys):
    """``btnav export-map`` writes MAP.yaml and MAP.pgm beside it."""
    assert main(["export-map", str(MISSIONS / "mall.yaml"), "-o", str(tmp_path / "mall.yaml")]) == 0
    assert "mall.pgm" in capsys.readouterr().out
    assert read_ros_map(tmp_path / "mall.yaml").classes.shape == load_mission(MISSIONS / "mall.yaml").grid.shape
    assert main(["export-map", str(MISSIONS / "mall.yaml"), "-o", str(tmp_path / "x.pgm")]) == 2
