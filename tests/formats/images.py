"""Test-side image writers: PNG (any colour type, bit depth, row filters, Adam7) and PGM, written from scratch.

They share nothing with btnav's reader, so a test of the reader against them checks two independent codes.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

ADAM7 = ((0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2))
CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}


def chunk(kind: bytes, body: bytes) -> bytes:
    """One PNG chunk with its length and CRC."""
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))


def _pack(samples: np.ndarray, depth: int) -> np.ndarray:
    """Rows of samples (h, w, c) as PNG bytes (h, stride): big-endian 16-bit, bytes, or packed bits."""
    h = samples.shape[0]
    flat = samples.reshape(h, -1)
    if depth == 16:
        return flat.astype(">u2").view(np.uint8).reshape(h, -1)
    if depth == 8:
        return flat.astype(np.uint8)
    bits = ((flat[:, :, None] >> np.arange(depth - 1, -1, -1)) & 1).astype(np.uint8).reshape(h, -1)
    return np.packbits(bits, axis=1)


def _filter(rows: np.ndarray, bpp: int, kinds: np.ndarray) -> bytes:
    """Filter each row with its own type (0 None, 1 Sub, 2 Up, 3 Average, 4 Paeth), from the spec's formulas."""
    x = rows.astype(np.int32)
    a = np.zeros_like(x)
    a[:, bpp:] = x[:, :-bpp]
    b = np.zeros_like(x)
    b[1:] = x[:-1]
    c = np.zeros_like(x)
    c[1:, bpp:] = x[:-1, :-bpp]
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    paeth = np.where((pa <= pb) & (pa <= pc), a, np.where(pb <= pc, b, c))
    guesses = [np.zeros_like(x), a, b, (a + b) // 2, paeth]
    out = bytearray()
    for i, kind in enumerate(kinds):
        out.append(int(kind))
        out += ((x[i] - guesses[kind][i]) % 256).astype(np.uint8).tobytes()
    return bytes(out)


def png(
    samples: np.ndarray,
    colour_type: int,
    depth: int,
    *,
    filters: np.random.Generator | int = 0,
    interlace: bool = False,
    extra: list[bytes] = (),
) -> bytes:
    """A PNG of ``samples`` (h, w, channels); ``filters`` is one row filter type or a generator drawing them."""
    h, w, channels = samples.shape
    assert channels == CHANNELS[colour_type]
    bpp = max(1, channels * depth // 8)
    data = b""
    for x0, y0, dx, dy in ADAM7 if interlace else ((0, 0, 1, 1),):
        part = samples[y0::dy, x0::dx]
        if part.size == 0:
            continue
        kinds = (
            filters.integers(0, 5, part.shape[0])
            if isinstance(filters, np.random.Generator)
            else [filters] * part.shape[0]
        )
        data += _filter(_pack(part, depth), bpp, np.asarray(kinds))
    header = struct.pack(">IIBBBBB", w, h, depth, colour_type, 0, 0, int(interlace))
    body = b"".join(extra)
    return (
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + body + chunk(b"IDAT", zlib.compress(data)) + chunk(b"IEND", b"")
    )


def pgm(
    grey: np.ndarray, maxval: int = 255, text: bool = False, comment: str = "CREATOR: map_saver.cpp 0.050 m/pix"
) -> bytes:
    """A P5 (binary, 8 or 16 bits) or P2 (text) greymap, with a comment line as map_saver writes one."""
    h, w = grey.shape
    header = f"{'P2' if text else 'P5'}\n# {comment}\n{w} {h}\n{maxval}\n".encode()
    if text:
        return header + "\n".join(" ".join(map(str, row)) for row in grey.tolist()).encode() + b"\n"
    return header + grey.astype(">u2" if maxval > 255 else np.uint8).tobytes()
