"""Scale-out through Lightning's strategies: the same recipe on 2 CPU processes with DDP."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from . import make_folder, tiny_overrides

RECIPE = Path(__file__).resolve().parents[2] / "recipes" / "mini_cheetah_contact" / "mihgnn.yaml"


def test_fit_with_ddp_on_two_cpu_processes(tmp_path: Path):
    data = make_folder(tmp_path / "data", steps=160)
    runs = tmp_path / "runs"
    cmd = [sys.executable, "-m", "morphgnn.cli.main", "fit", str(RECIPE),
           *tiny_overrides(data, runs, "model.hidden_channels=8", "model.num_layers=1",
                           "trainer.devices=2", "trainer.strategy=ddp")]
    env = {**os.environ, "PYTHONWARNINGS": "ignore", "OMP_NUM_THREADS": "1"}
    proc = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr[-3000:]
    versions = list((runs / "mini_cheetah_contact" / "mihgnn").iterdir())
    assert [v.name for v in versions] == ["version_0"]  # both processes share one run folder
    run = versions[0]
    summary = json.loads((run / "summary.json").read_text())
    assert summary["world_size"] == 2 and summary["status"] == "trained"
    metrics = json.loads((run / "test_metrics.json").read_text())
    test_windows = summary["windows"]["test"]
    assert metrics["overall"]["samples"] == test_windows  # tested once, on one process
    assert "test metrics of mini_cheetah_contact/mihgnn" in proc.stdout
