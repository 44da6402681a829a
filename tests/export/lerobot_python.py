"""A separate Python with LeRobot 0.4.4 (``bash scripts/lerobot-env``), named by ``TELECAM_LEROBOT_PYTHON``:
the tests that load an export with LeRobot's own ``LeRobotDataset`` run there, and are skipped without it."""

from __future__ import annotations

import json
import os
import subprocess
import textwrap
from pathlib import Path
from typing import Any

import pytest

__all__ = ["needs_lerobot", "run_lerobot"]

needs_lerobot = pytest.mark.skipif(
    not os.environ.get("TELECAM_LEROBOT_PYTHON"),
    reason="no Python with lerobot 0.4.x (it pins torch < 2.11): bash scripts/lerobot-env makes one, "
    "TELECAM_LEROBOT_PYTHON=.venv-lerobot/bin/python runs this",
)


def run_lerobot(script: str, tmp_path: Path) -> Any:
    """Run ``script`` (dedented) in LeRobot's Python, offline; what its last line printed, as JSON."""
    python = Path(os.environ["TELECAM_LEROBOT_PYTHON"])
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HOME": str(tmp_path / "hf")}
    done = subprocess.run(
        [str(python), "-c", textwrap.dedent(script)], capture_output=True, text=True, timeout=300, env=env
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])
