"""How btnav meets hostile files: each one of tests/formats/hostile.py in a fresh process, with its exit
code, time, peak memory and the line it printed, as a markdown table.

Run: .venv/bin/python -m bench.fuzz [--memory-mb 768] [--timeout 60] [--repo CHECKOUT]

The fuzzing itself is hypothesis (tests/formats/test_*_fuzz.py; ``make fuzz`` runs it 25 times larger);
the tests assert every refusal. This only reports the figures, for this checkout or another (``--repo``,
e.g. an older one to compare with).
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from tests.formats.hostile import CASES, MEMORY_CAP_MB, probe
from tests.helpers import REPO


def report(memory_mb: int, timeout_s: float, repo: Path) -> str:
    """One row per hostile input."""
    rows = [
        f"# btnav on hostile files ({repo}, {memory_mb} MB address space, {timeout_s:g} s timeout)",
        "",
        "| input | exit | seconds | peak MB | stderr |",
        "|---|---|---|---|---|",
    ]
    for case in CASES:
        with tempfile.TemporaryDirectory(prefix="btnav-hostile-") as tmp:
            case.build(Path(tmp))
            result = probe(case, Path(tmp), timeout_s=timeout_s, memory_mb=memory_mb, repo=repo)
            line = (result.stderr.splitlines() or [""])[-1].replace(tmp, "<tmp>").replace("|", "/")[:140]
        exit_code = "hung (killed)" if result.timed_out else str(result.rc)
        rows.append(f"| {case.name} | {exit_code} | {result.seconds:.2f} | {result.peak_mb:.0f} | {line} |")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m bench.fuzz", description=__doc__.splitlines()[0])
    p.add_argument("--memory-mb", type=int, default=MEMORY_CAP_MB, help="address space of each run (ulimit -v)")
    p.add_argument("--timeout", type=float, default=60.0, help="seconds before a run counts as hung")
    p.add_argument("--repo", type=Path, default=REPO, help="the checkout whose btnav runs (default: this one)")
    args = p.parse_args(argv)
    print(report(args.memory_mb, args.timeout, args.repo.resolve()))


if __name__ == "__main__":
    main()
