"""CleanRL's ppo_continuous_action.py trains on the newest ID as a user runs it.

The script (``benchmarks/clients/``) is CleanRL's own with only the gymnasium 1.x changes its
header lists; here it runs on a tiny budget, then drives its 5 deterministic episodes.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import tyrewear_gym

pytest.importorskip("tyro", reason="CleanRL's command line: pip install -e '.[cleanrl]'")

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "clients" / \
    "cleanrl_ppo_continuous_action.py"


def test_cleanrl_ppo_trains_on_the_newest_id_and_drives_its_episodes(tmp_path):
    run = subprocess.run(
        [sys.executable, str(SCRIPT), "--env-id", f"tyrewear_gym:{tyrewear_gym.LATEST_ENV_ID}",
         "--no-cuda",
         "--total-timesteps", "1024", "--num-envs", "2", "--num-steps", "256",
         "--num-minibatches", "4", "--update-epochs", "1", "--exp-name", "tiny"],
        cwd=tmp_path, env={**os.environ, "PYTHONUNBUFFERED": "1"}, capture_output=True,
        text=True, timeout=900)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert "SPS:" in run.stdout and "EVAL finished" in run.stdout
    (record,) = (tmp_path / "runs").glob("*/eval.json")
    episodes = json.loads(record.read_text())
    assert len(episodes) == 5 and all(e["time"] > 0.0 for e in episodes)
