"""Shared fixtures: every test writes into its own temporary outputs folder."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
os.environ.setdefault("MPLBACKEND", "Agg")
REPO = Path(__file__).resolve().parents[1]


def run_grail(*overrides: str, outputs: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run ``python -m grail`` as a user would, with all outputs under ``outputs``."""
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    return subprocess.run([sys.executable, "-m", "grail", f"paths.outputs={outputs}", "progress=false", *overrides],
                          cwd=REPO, env=env, capture_output=True, text=True, timeout=timeout)


@pytest.fixture
def outputs(tmp_path: Path) -> Path:
    path = tmp_path / "outputs"
    path.mkdir()
    return path
