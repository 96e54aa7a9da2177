"""A small reader of TSPLIB 95 symmetric instances: the distance matrix by the TSPLIB conventions."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: The shared benchmark data, beside the repository: ../shared/data from the repository root.
DATA_DIR = Path(__file__).resolve().parents[1].parent / "shared" / "data"
TSPLIB_DIR = DATA_DIR / "tsplib"


@dataclass(frozen=True)
class Instance:
    """One TSPLIB instance: its name, integer distance matrix and known optimal tour length."""

    name: str
    dist: np.ndarray
    optimum: int | None


def read_instance(path: Path) -> Instance:
    """Parse a ``.tsp`` file (EUC_2D, ATT, GEO or EXPLICIT) into its distance matrix."""
    header: dict[str, str] = {}
    sections: dict[str, list[str]] = {}
    current = None
    for line in path.read_text().splitlines():
        line = line.strip()
        if not line or line == "EOF":
            continue
        key, colon, value = line.partition(":")
        if colon and re.fullmatch(r"[A-Z_ ]+", key.strip()):
            header[key.strip()] = value.strip()
            current = None
        elif re.fullmatch(r"[A-Z_]+_SECTION", line):
            current = sections.setdefault(line, [])
        elif current is not None:
            current.append(line)
    n = int(header["DIMENSION"])
    kind = header["EDGE_WEIGHT_TYPE"]
    if kind == "EXPLICIT":
        dist = _explicit(header["EDGE_WEIGHT_FORMAT"], sections["EDGE_WEIGHT_SECTION"], n)
    else:
        coords = np.array([[float(v) for v in row.split()[1:3]] for row in sections["NODE_COORD_SECTION"]])
        dist = _from_coords(kind, coords)
    name = header["NAME"].removesuffix(".tsp")
    return Instance(name, dist, best_solutions().get(name))


def read_all() -> list[Instance]:
    """Every instance in the shared TSPLIB folder, smallest first."""
    instances = [read_instance(p) for p in TSPLIB_DIR.glob("*.tsp")]
    return sorted(instances, key=lambda i: (len(i.dist), i.name))


def best_solutions() -> dict[str, int]:
    """The known optimal tour lengths from ``bestSolutions.txt``."""
    out = {}
    for line in (TSPLIB_DIR / "bestSolutions.txt").read_text().splitlines():
        name, _, value = line.partition(":")
        if value.strip():
            out[name.strip()] = int(value)
    return out


def _explicit(form: str, rows: list[str], n: int) -> np.ndarray:
    """A matrix given by its numbers in one of the TSPLIB explicit formats."""
    values = [int(float(v)) for row in rows for v in row.split()]
    dist = np.zeros((n, n), dtype=np.int64)
    if form == "FULL_MATRIX":
        return np.array(values[: n * n], dtype=np.int64).reshape(n, n)
    it = iter(values)
    for i in range(n):
        if form == "LOWER_DIAG_ROW":
            cols = range(i + 1)
        elif form == "UPPER_ROW":
            cols = range(i + 1, n)
        elif form == "UPPER_DIAG_ROW":
            cols = range(i, n)
        elif form == "LOWER_ROW":
            cols = range(i)
        else:
            raise ValueError(f"unsupported EDGE_WEIGHT_FORMAT {form}")
        for j in cols:
            dist[i, j] = dist[j, i] = next(it)
    return dist


def _from_coords(kind: str, xy: np.ndarray) -> np.ndarray:
    """The TSPLIB distance function ``kind`` between all pairs of coordinates."""
    dx = xy[:, None, 0] - xy[None, :, 0]
    dy = xy[:, None, 1] - xy[None, :, 1]
    if kind == "EUC_2D":
        return np.floor(np.sqrt(dx * dx + dy * dy) + 0.5).astype(np.int64)
    if kind == "ATT":
        r = np.sqrt((dx * dx + dy * dy) / 10.0)
        t = np.floor(r + 0.5)
        return np.where(t < r, t + 1, t).astype(np.int64)
    if kind == "GEO":
        deg = np.trunc(xy)
        rad = math.pi * (deg + 5.0 * (xy - deg) / 3.0) / 180.0
        lat, lon = rad[:, 0], rad[:, 1]
        q1 = np.cos(lon[:, None] - lon[None, :])
        q2 = np.cos(lat[:, None] - lat[None, :])
        q3 = np.cos(lat[:, None] + lat[None, :])
        dist = np.trunc(6378.388 * np.arccos(0.5 * ((1 + q1) * q2 - (1 - q1) * q3)) + 1.0).astype(np.int64)
        np.fill_diagonal(dist, 0)
        return dist
    raise ValueError(f"unsupported EDGE_WEIGHT_TYPE {kind}")
