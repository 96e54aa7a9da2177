"""ROS occupancy maps (map_server / nav2_map_server: a YAML plus a PGM or PNG image) in and out of btnav grids.

Reading follows nav2_map_server's ``loadMapFromFile``: a pixel's shade is the mean of its red, green
and blue samples (a grey sample counts three times), with the alpha sample averaged in as a fourth in
``trinary`` mode, divided by the largest sample value; ``occ = shade`` when ``negate`` else ``1 - shade``.
Then, per pixel:

- ``trinary``: occupied when ``occ > occupied_thresh``, free when ``occ < free_thresh``, else unknown;
- ``scale``: unknown when the pixel is not opaque, else occupied / free by the same two tests, and a
  value in between is a probability, which Nav2's static layer (``trinary_costmap``, its default) drives
  over as free: so does btnav;
- ``raw``: the grey value itself is the occupancy, 0..100, anything above unknown (``negate`` ignored,
  as Nav2 does); 100 is occupied, 0..99 free as above.

Downsampling to btnav cells (issue 15): row 0 is the image's top row, cells of ``cell_size_cm`` tile the
image from its top-left pixel corner, as many as it takes to cover every pixel, and the area of a cell
past the image's edge counts as unknown. A cell is blocked when more than ``occupied_fraction`` of its
area is occupied or unknown; a pixel straddling two cells counts in each by the part inside it, so when
the cell size is a whole number of pixels this is exactly "more than that fraction of its pixels".

Writing gives what ``map_saver`` writes in trinary mode: one pixel per cell, 0 for blocked and 254 for
free in an 8-bit binary PGM, and the YAML with its default thresholds. The map frame puts the image's
bottom-left corner at the origin, x along the columns and y up the image (towards row 0): cell
``(r, c)`` of an ``R``-row grid has its centre at ``((c + 0.5) s, (R - r - 0.5) s)`` metres for cells
of ``s`` metres, and btnav's clockwise heading ``theta`` (0 = map-forward = up) is the yaw ``90 - theta``.
"""

from __future__ import annotations

import math
import os
import stat
import struct
import zlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import yaml

from btnav.errors import MissionError
from btnav.formats.atomic import replacing
from btnav.formats.yamlspec import Document, build, is_null, kind_of, spec
from btnav.planning.grid import Grid

#: The largest image read, in pixels (a 5000 x 5000 map is 250 m square at 5 cm a pixel).
MAX_IMAGE_PIXELS = 25_000_000
#: The largest image file read, in bytes.
MAX_IMAGE_BYTES = 128 * 1024 * 1024

FREE, OCCUPIED, UNKNOWN = 0, 1, 2  # a pixel's class
_SNAP = 1e-6  # a cell edge this close to a pixel edge (in pixels) is on it: 0.6096 m cells of 0.6096 m pixels
_STRIP_PIXELS = 1 << 20  # pixels classified or summed per numpy pass, to keep the working memory small


@dataclass(frozen=True)
class RosMapYaml:
    """The fields of a map_server YAML file that btnav reads (others are ignored, as map_server does)."""

    image: str = spec(doc="the PGM or PNG image, relative to this YAML file", required=True)
    resolution: float = spec(doc="metres per pixel", required=True, exclusive_minimum=0)
    origin: tuple[float, float, float] = spec(
        doc="[x, y, yaw] of the image's bottom-left pixel in the map frame (metres, radians)", required=True
    )
    negate: bool = spec(doc="0: white is free and black occupied; 1: the reverse", required=True)
    occupied_thresh: float = spec(
        doc="pixels with an occupancy above this are occupied", required=True, minimum=0, maximum=1
    )
    free_thresh: float = spec(doc="pixels with an occupancy below this are free", required=True, minimum=0, maximum=1)
    mode: Literal["trinary", "scale", "raw"] = spec("trinary", doc="how pixel values become occupancy")


@dataclass(frozen=True)
class Image:
    """Decoded pixels: colour samples (H, W, 1 grey or 3 RGB), alpha (H, W) or None, and the full-scale value."""

    colour: np.ndarray
    alpha: np.ndarray | None
    maxval: int


@dataclass(frozen=True, eq=False)
class RosMap:
    """A ROS map read from disk: every pixel's class, the YAML's fields and the bytes both files hold."""

    classes: np.ndarray  # (H, W) uint8 of FREE, OCCUPIED, UNKNOWN; row 0 is the image's top row
    meta: RosMapYaml
    raw: bytes  # the YAML's bytes then the image's, for a mission's digest


class ImageError(ValueError):
    """An image btnav cannot read; the message says what is wrong or unsupported, without the file name."""


# --- reading ------------------------------------------------------------------------------------------


def read_ros_map(path: str | Path) -> RosMap:
    """Read a map_server YAML and its image; every problem is one :class:`MissionError` naming the file."""
    doc = Document(path, "ROS map")
    meta = _read_yaml(doc)
    image_path = Path(doc.file).parent / meta.image
    data = _read_bytes(image_path)
    try:
        image = decode_image(data)
    except ImageError as exc:
        raise MissionError(str(exc), file=str(image_path)) from None
    classes = classify(image, meta.negate, meta.occupied_thresh, meta.free_thresh, meta.mode)
    return RosMap(classes=classes, meta=meta, raw=doc.text.encode() + data)


def load_ros_grid(
    path: str | Path, cell_size_cm: float, occupied_fraction: float = 0.0, max_cells: int | None = None
) -> tuple[Grid, bytes]:
    """The btnav grid of a ROS map at ``cell_size_cm``, and the bytes it was read from (YAML then image)."""
    ros = read_ros_map(path)
    per_cell = cell_size_cm / (ros.meta.resolution * 100)
    rows, cols = (cells_along(n, per_cell) for n in ros.classes.shape)
    if max_cells is not None and rows * cols > max_cells:
        raise MissionError(
            f"{ros.classes.shape[1]} x {ros.classes.shape[0]} pixels of {ros.meta.resolution:g} m make "
            f"{rows} x {cols} = {rows * cols} cells of {cell_size_cm:g} cm, over the limit of {max_cells}; "
            "use larger cells",
            file=str(path),
        )
    return Grid(downsample(ros.classes != FREE, per_cell, occupied_fraction)), ros.raw


def _read_yaml(doc: Document) -> RosMapYaml:
    """The known fields of the YAML (a mapping), checked; unknown keys are left alone, as map_server does."""
    entries = doc.mapping(doc.root, "")
    known = {f: entries[f] for f in RosMapYaml.__dataclass_fields__ if f in entries}
    node = yaml.MappingNode("tag:yaml.org,2002:map", list(known.values()), doc.root.start_mark, doc.root.end_mark)
    return build(doc, RosMapYaml, node, "", custom={"negate": _negate})


def _negate(doc: Document, node: yaml.Node, path: str) -> bool:
    """``negate`` as map_server takes it: 0 / 1 or false / true."""
    value = None if is_null(node) else doc.scalar(node, path)
    if value not in (0, 1):  # True == 1 and False == 0, so booleans pass
        raise doc.error(f"expected 0 or 1, got {kind_of(node)}", node=node, field=path)
    return bool(value)


def _read_bytes(path: Path) -> bytes:
    """The bytes of a regular file of at most MAX_IMAGE_BYTES, or one MissionError saying why not."""
    label = str(path)
    try:
        mode = os.stat(path).st_mode
        if not stat.S_ISREG(mode):
            raise MissionError("is not a regular file; give the path of a PGM or PNG image", file=label)
        with open(path, "rb") as f:
            data = f.read(MAX_IMAGE_BYTES + 1)
    except FileNotFoundError:
        raise MissionError("no such file; the YAML's 'image' names the map's PGM or PNG image", file=label) from None
    except PermissionError:
        raise MissionError("cannot be read (permission denied)", file=label) from None
    except OSError as exc:
        raise MissionError(f"cannot be read: {exc.strerror or exc}", file=label) from None
    if len(data) > MAX_IMAGE_BYTES:
        raise MissionError(f"is over the {MAX_IMAGE_BYTES}-byte limit for a map image", file=label)
    return data


def decode_image(data: bytes) -> Image:
    """A PNG or a PGM (P5 binary or P2 text, 8 or 16 bits) from its bytes; ImageError for anything else."""
    if data.startswith(_PNG_SIGNATURE):
        return _decode_png(data)
    if data[:2] in (b"P5", b"P2"):
        return _decode_pgm(data)
    if data[:2] in (b"P1", b"P3", b"P4", b"P6", b"P7"):
        raise ImageError(f"a {data[:2].decode()} netpbm image is not supported; save the map as a PGM (P5 or P2)")
    raise ImageError("is neither a PGM (P5, P2) nor a PNG image")


def _decode_pgm(data: bytes) -> Image:
    """A P5 (binary) or P2 (text) greymap: header fields separated by whitespace and # comments."""
    fields: list[int] = []
    pos = 2
    while len(fields) < 3:
        while pos < len(data) and (data[pos : pos + 1].isspace() or data[pos : pos + 1] == b"#"):
            if data[pos : pos + 1] == b"#":
                end = data.find(b"\n", pos)
                pos = len(data) if end < 0 else end
            pos += 1
        start = pos
        while pos < len(data) and not data[pos : pos + 1].isspace() and data[pos : pos + 1] != b"#":
            pos += 1
        if start == pos or not data[start:pos].isdigit() or len(data[start:pos]) > 9:
            raise ImageError("the PGM header is damaged: expected width, height and maximum value")
        fields.append(int(data[start:pos]))
    width, height, maxval = fields
    _check_size(width, height)
    if not 0 < maxval < 65536:
        raise ImageError(f"the PGM's maximum value {maxval} is not in 1..65535")
    count = width * height
    if data[:2] == b"P5":
        body = data[pos + 1 :]  # exactly one whitespace byte after the maximum value
        size = 2 if maxval > 255 else 1
        if len(body) < count * size:
            raise ImageError(f"the PGM is truncated: {width} x {height} pixels need {count * size} bytes")
        samples = np.frombuffer(body, dtype=">u2" if size == 2 else np.uint8, count=count)
    else:
        words = data[pos:].split()
        if len(words) < count or not all(w.isdigit() for w in words[:count]):
            raise ImageError(f"the P2 PGM is damaged or truncated: {width} x {height} pixel values needed")
        samples = np.array([int(w) for w in words[:count]], dtype=np.int64)
    if int(samples.max()) > maxval:
        raise ImageError(f"a PGM pixel is over the maximum value {maxval}")
    return Image(samples.reshape(height, width, 1).astype(np.uint16 if maxval > 255 else np.uint8), None, maxval)


def _check_size(width: int, height: int) -> None:
    if width <= 0 or height <= 0:
        raise ImageError(f"the image is {width} x {height} pixels; a map needs at least one")
    if width * height > MAX_IMAGE_PIXELS:
        raise ImageError(f"the image is {width} x {height} pixels, over the limit of {MAX_IMAGE_PIXELS}")


_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PNG_DEPTHS = {0: (1, 2, 4, 8, 16), 2: (8, 16), 3: (1, 2, 4, 8), 4: (8, 16), 6: (8, 16)}
_PNG_CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}
_ADAM7 = ((0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2))


def _chunks(data: bytes) -> Iterator[tuple[bytes, bytes]]:
    """The (type, data) of every PNG chunk after the signature, each CRC checked, up to IEND."""
    pos = len(_PNG_SIGNATURE)
    while True:
        if pos + 8 > len(data):
            raise ImageError("the PNG is truncated (no IEND chunk)")
        length, kind = struct.unpack(">I4s", data[pos : pos + 8])
        body = data[pos + 8 : pos + 8 + length]
        crc = data[pos + 8 + length : pos + 12 + length]
        if len(body) < length or len(crc) < 4:
            raise ImageError(f"the PNG is truncated in its {kind.decode('latin-1')!r} chunk")
        if zlib.crc32(kind + body) != struct.unpack(">I", crc)[0]:
            raise ImageError(f"the PNG is damaged: the CRC of its {kind.decode('latin-1')!r} chunk is wrong")
        yield kind, body
        if kind == b"IEND":
            return
        pos += 12 + length


def _decode_png(data: bytes) -> Image:
    """A PNG: any colour type and bit depth, Adam7 interlaced or not, with PLTE and tRNS applied."""
    chunks = _chunks(data)
    kind, header = next(chunks)
    if kind != b"IHDR" or len(header) != 13:
        raise ImageError("the PNG is damaged: it does not start with an IHDR chunk")
    width, height, depth, colour_type, compression, filtering, interlace = struct.unpack(">IIBBBBB", header)
    _check_size(width, height)
    if depth not in _PNG_DEPTHS.get(colour_type, ()) or compression != 0 or filtering != 0 or interlace > 1:
        raise ImageError(
            f"unsupported PNG: colour type {colour_type}, bit depth {depth}, compression {compression}, "
            f"filter method {filtering}, interlace {interlace}"
        )
    palette = transparency = None
    compressed = []
    for kind, body in chunks:
        if kind == b"IDAT":
            compressed.append(body)
        elif kind == b"PLTE":
            palette = np.frombuffer(body, dtype=np.uint8).reshape(-1, 3) if len(body) % 3 == 0 else None
        elif kind == b"tRNS":
            transparency = body
        elif kind[0] & 0x20 == 0 and kind != b"IEND":  # an unknown critical chunk: the image needs it
            raise ImageError(f"unsupported PNG: it needs the {kind.decode('latin-1')!r} chunk")
    channels = _PNG_CHANNELS[colour_type]
    passes = _ADAM7 if interlace else ((0, 0, 1, 1),)
    sizes = [(-(-(height - y0) // dy), -(-(width - x0) // dx)) for x0, y0, dx, dy in passes]
    strides = [-(-w * channels * depth // 8) for _, w in sizes]
    expected = sum(h * (1 + s) for (h, w), s in zip(sizes, strides) if h and w)
    raw = _inflate(b"".join(compressed), expected)
    samples = np.zeros((height, width, channels), dtype=np.uint16 if depth == 16 else np.uint8)
    offset = 0
    bpp = max(1, channels * depth // 8)
    for (x0, y0, dx, dy), (h, w), stride in zip(passes, sizes, strides):
        if not (h and w):
            continue
        rows = np.frombuffer(raw, dtype=np.uint8, count=h * (1 + stride), offset=offset).reshape(h, 1 + stride)
        offset += h * (1 + stride)
        samples[y0::dy, x0::dx] = _unpack(unfilter(rows, bpp), depth, w, channels)
    return _png_image(samples, colour_type, depth, palette, transparency)


def _inflate(compressed: bytes, expected: int) -> bytes:
    """The zlib stream's first ``expected`` bytes, refusing a stream that is damaged or falls short."""
    inflater = zlib.decompressobj()
    try:
        raw = inflater.decompress(compressed, expected)
    except zlib.error as exc:
        raise ImageError(f"the PNG's image data is damaged ({exc})") from None
    if len(raw) < expected:
        raise ImageError(f"the PNG's image data is truncated: {len(raw)} of {expected} bytes")
    return raw


def unfilter(rows: np.ndarray, bpp: int) -> np.ndarray:
    """Undo the PNG row filters (None, Sub, Up, Average, Paeth) of (h, 1 + stride) filtered rows.

    Rows filtered only by None, Sub and Up are undone row by row. Average and Paeth depend on the byte
    to the left in the same row, so then the image is undone along anti-diagonals of pixels: every
    pixel of a diagonal depends only on the diagonal before it, and numpy does the whole diagonal at once.
    """
    kinds, data = rows[:, 0], rows[:, 1:]
    if kinds.max(initial=0) > 4:
        bad = int(np.argmax(kinds > 4))
        raise ImageError(f"the PNG is damaged: row {bad} has the unknown filter type {int(kinds[bad])}")
    h, stride = data.shape
    if not np.isin(kinds, (3, 4)).any():
        out = np.empty_like(data)
        previous = np.zeros(stride, dtype=np.uint8)
        for i in range(h):
            if kinds[i] == 1:
                out[i] = np.cumsum(data[i].reshape(-1, bpp), axis=0, dtype=np.uint8).ravel()
            elif kinds[i] == 2:
                out[i] = data[i] + previous
            else:
                out[i] = data[i]
            previous = out[i]
        return out
    width = stride // bpp
    x = data.reshape(h, width, bpp)
    done = np.zeros((h + 1, width + 1, bpp), dtype=np.uint8)  # a zero row above and column to the left
    for diagonal in range(h + width - 1):
        row = np.arange(max(0, diagonal - width + 1), min(h - 1, diagonal) + 1)
        col = diagonal - row
        a = done[row + 1, col].astype(np.int16)
        b = done[row, col + 1].astype(np.int16)
        c = done[row, col].astype(np.int16)
        p = a + b - c
        pa, pb, pc = np.abs(p - a), np.abs(p - b), np.abs(p - c)
        paeth = np.where((pa <= pb) & (pa <= pc), a, np.where(pb <= pc, b, c))
        kind = kinds[row][:, None]
        guess = np.select([kind == 1, kind == 2, kind == 3, kind == 4], [a, b, (a + b) >> 1, paeth], 0)
        done[row + 1, col + 1] = (x[row, col] + guess) & 0xFF
    return done[1:, 1:].reshape(h, stride)


def _unpack(rows: np.ndarray, depth: int, width: int, channels: int) -> np.ndarray:
    """Unfiltered rows (h, stride) as samples (h, width, channels): big-endian 16 bits, or packed bits."""
    h = rows.shape[0]
    if depth == 16:
        return rows.view(">u2").reshape(h, width, channels)
    if depth == 8:
        return rows.reshape(h, width, channels)
    bits = np.unpackbits(rows, axis=1).reshape(h, -1, depth)
    values = bits @ (1 << np.arange(depth - 1, -1, -1)).astype(np.uint8)
    return values[:, :width, None]


def _png_image(
    samples: np.ndarray, colour_type: int, depth: int, palette: np.ndarray | None, transparency: bytes | None
) -> Image:
    """Samples of a colour type as colour + alpha, the palette looked up and tRNS turned into alpha."""
    maxval = (1 << depth) - 1
    if colour_type == 3:
        if palette is None or not 1 <= len(palette) <= 256:
            raise ImageError("the PNG is damaged: a palette image without a valid PLTE chunk")
        index = samples[..., 0]
        if int(index.max()) >= len(palette):
            raise ImageError(
                f"the PNG is damaged: a pixel uses colour {int(index.max())} of a {len(palette)}-colour palette"
            )
        alpha = None
        if transparency is not None:
            table = np.full(len(palette), 255, dtype=np.uint8)
            table[: len(transparency)] = np.frombuffer(transparency[: len(palette)], dtype=np.uint8)
            alpha = table[index]
        return Image(palette[index], alpha, 255)
    if colour_type in (4, 6):
        return Image(samples[..., :-1], samples[..., -1], maxval)
    alpha = None
    if transparency is not None and len(transparency) == 2 * samples.shape[2]:
        # One colour (grey or RGB, as 16-bit values) is wholly transparent.
        key = np.frombuffer(transparency, dtype=">u2")
        alpha = np.where((samples == key).all(axis=2), 0, maxval).astype(samples.dtype)
    return Image(samples, alpha, maxval)


def classify(image: Image, negate: bool, occupied_thresh: float, free_thresh: float, mode: str) -> np.ndarray:
    """Every pixel's class (FREE, OCCUPIED, UNKNOWN) by nav2_map_server's rules (see the module's docstring)."""
    height, width = image.colour.shape[:2]
    out = np.empty((height, width), dtype=np.uint8)
    step = max(1, _STRIP_PIXELS // width)
    for top in range(0, height, step):
        colour = image.colour[top : top + step].astype(np.float64)
        total = colour.sum(axis=2) * (3 / colour.shape[2])  # a grey sample stands for red, green and blue
        count = 3
        alpha = None if image.alpha is None else image.alpha[top : top + step]
        if mode == "trinary" and alpha is not None:
            total += alpha
            count = 4
        shade = total / count / image.maxval
        if mode == "raw":
            value = np.round(shade * 255)
            cls = np.where(value > 100, UNKNOWN, np.where(value >= 100, OCCUPIED, FREE))
        else:
            occ = shade if negate else 1.0 - shade
            cls = np.where(occ > occupied_thresh, OCCUPIED, np.where(occ < free_thresh, FREE, UNKNOWN))
            if mode == "scale":
                between = cls == UNKNOWN
                cls[between] = FREE  # a probability between the thresholds: free to Nav2's static layer
                if alpha is not None:
                    cls[alpha != image.maxval] = UNKNOWN
        out[top : top + step] = cls
    return out


# --- downsampling -------------------------------------------------------------------------------------


def cells_along(pixels: int, per_cell: float) -> int:
    """How many cells of ``per_cell`` pixels it takes to cover ``pixels`` from the first one on."""
    return max(1, math.ceil(pixels / per_cell - _SNAP))


def downsample(bad: np.ndarray, per_cell: float, occupied_fraction: float = 0.0) -> np.ndarray:
    """Blocked cells (rows, cols) of cells ``per_cell`` pixels wide over the (H, W) ``bad`` pixels.

    A cell is blocked when more than ``occupied_fraction`` of its area is bad pixels or lies past the
    image's edge. Works through the image in strips of rows, so the memory is a few bytes per pixel of
    one strip plus a float per pixel row and cell column.
    """
    height, width = bad.shape
    rows, cols = cells_along(height, per_cell), cells_along(width, per_cell)
    col_edges = _edges(cols, per_cell)
    row_edges = _edges(rows, per_cell)
    # Bad area in each pixel row and cell column: cell columns past the edge count their outside part.
    by_col = np.empty((height, cols), dtype=np.float64)
    padded_width = max(width, math.ceil(col_edges[-1])) + 1
    step = max(1, _STRIP_PIXELS // padded_width)
    for top in range(0, height, step):
        strip = np.ones((min(step, height - top), padded_width), dtype=np.int32)
        strip[:, :width] = bad[top : top + step]
        by_col[top : top + step] = _along(strip, col_edges)
    # Then each cell row over the pixel rows; rows past the edge are wholly bad.
    padded_height = max(height, math.ceil(row_edges[-1])) + 1
    tall = np.empty((padded_height, cols), dtype=np.float64)
    tall[:height] = by_col
    tall[height:] = np.diff(col_edges)
    area = _along(tall.T, row_edges).T
    cell_area = np.diff(row_edges)[:, None] * np.diff(col_edges)[None, :]
    # A little slack over rounding: areas are sums of pixel parts, exact only up to a few ulps.
    return area > cell_area * occupied_fraction + 1e-9 * np.maximum(cell_area, 1.0)


def _edges(cells: int, per_cell: float) -> np.ndarray:
    """The cell edges in pixel units, those within _SNAP of a pixel edge put on it."""
    edges = np.arange(cells + 1) * per_cell
    nearest = np.round(edges)
    return np.where(np.abs(edges - nearest) < _SNAP, nearest, edges)


def _along(values: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """The sums of ``values`` (n, m) over each span [edges[k], edges[k + 1]) of its columns, pixels weighted
    by the part of them inside the span (``m`` must exceed the last edge)."""
    cumulative = np.zeros((values.shape[0], values.shape[1] + 1), dtype=np.float64)
    np.cumsum(values, axis=1, out=cumulative[:, 1:])
    whole = np.floor(edges).astype(np.intp)
    part = edges - whole
    at = cumulative[:, whole] + part * values[:, whole]
    return np.diff(at, axis=1)


# --- writing ------------------------------------------------------------------------------------------

#: What map_saver writes for a free and an occupied pixel in trinary mode, and its default thresholds.
FREE_PIXEL, OCCUPIED_PIXEL = 254, 0
SAVED_OCCUPIED_THRESH, SAVED_FREE_THRESH = 0.65, 0.25


def write_ros_map(grid: Grid, cell_size_cm: float, yaml_path: str | Path) -> Path:
    """Write ``grid`` as a map_server map: ``yaml_path`` and a PGM beside it (same name); returns the PGM's path."""
    target = Path(yaml_path)
    image_path = target.with_suffix(".pgm")
    if image_path == target:
        raise MissionError("the map's YAML needs a name of its own, not .pgm (e.g. MAP.yaml)", file=str(target))
    pixels = np.where(grid.blocked, OCCUPIED_PIXEL, FREE_PIXEL).astype(np.uint8)
    header = f"P5\n# btnav grid, one pixel per {cell_size_cm:g} cm cell\n{grid.cols} {grid.rows}\n255\n".encode()
    text = (
        f"image: {image_path.name}\n"
        "mode: trinary\n"
        f"resolution: {cell_size_cm / 100!r}\n"
        "origin: [0.0, 0.0, 0.0]\n"
        "negate: 0\n"
        f"occupied_thresh: {SAVED_OCCUPIED_THRESH}\n"
        f"free_thresh: {SAVED_FREE_THRESH}\n"
    )
    try:
        with replacing(image_path, shared=True) as tmp:
            tmp.write_bytes(header + pixels.tobytes())
        with replacing(target, shared=True) as tmp:
            tmp.write_text(text)
    except OSError as exc:
        raise MissionError(f"cannot write: {exc.strerror or exc}", file=str(exc.filename or target)) from None
    return image_path


def cell_centre_m(rows: int, cell_size_cm: float, row: float, col: float) -> tuple[float, float]:
    """The map-frame (x, y) in metres of a point given in cell units (cell (r, c) centred at (r, c))."""
    size = cell_size_cm / 100
    return ((col + 0.5) * size, (rows - row - 0.5) * size)


def yaw_rad(theta_deg: float) -> float:
    """The map-frame yaw (anticlockwise from x) of btnav's heading (clockwise from map-forward)."""
    return math.radians(90.0 - theta_deg)
