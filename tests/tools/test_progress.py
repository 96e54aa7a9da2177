"""`btnav run --show-tree`: one line on standard output each time the running branch changes."""

from __future__ import annotations

import re
import subprocess
import sys

from tests.helpers import REPO


def test_show_tree_prints_the_running_branch(tmp_path):
    """Each line is the mission time and the branch down to the tip, with its feedback; not whole trees."""
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "btnav",
            "run",
            "missions/paper.yaml",
            "--show-tree",
            "--state",
            str(tmp_path / "s.json"),
        ],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert out.returncode == 0
    lines = out.stdout.splitlines()
    branch = [line for line in lines if re.match(r"^\s*\d+\.\d\d s  ", line)]
    assert branch[0].strip().split("  ", 1)[1].startswith("Visit c > Follow leg to c > ")
    assert "> Align heading: turning" in branch[0]
    assert len(branch) < 200 and not any("Visit a" in line and "Visit b" in line for line in branch)
    assert any(line.startswith("paper-figure: success") for line in lines[-8:])  # then the report
    assert out.stderr == ""
