"""Data-parallel training with 2 processes (torchrun, gloo on the CPU)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from telecam.cli import main


def test_torchrun_two_processes(tmp_path: Path) -> None:
    data = tmp_path / "d.jsonl"
    assert main(["generate", "--n", "40", "--seed", "1", "--out", str(data)]) == 0
    out = tmp_path / "ddp"
    cmd = [sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node=2",
           "-m", "telecam", "train", "--data", str(data), "--epochs", "2", "--quiet", "--out", str(out)]  # fmt: skip
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=240, env=env)
    assert proc.returncode == 0, proc.stderr[-2000:]
    info = json.loads((out / "config.json").read_text())["info"]
    assert info["world_size"] == 2
    assert info["replicas_agree"] is True
    assert "2 process(es)" in proc.stdout
