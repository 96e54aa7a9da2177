"""Make the repository root importable, so the planning tests can use ``bench.tsplib`` and ``tests.planning``."""

import sys
from pathlib import Path

ROOT = str(Path(__file__).resolve().parents[2])
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)
