"""Sweeps from the command line: Hydra multirun with the basic launcher (the joblib launcher's four jobs
at once are tests/test_faults.py's drill, the README's submitit and Optuna examples are run, and their
records checked the same way, by tests/test_readme.py).

Every sweep must become one MLflow parent run with a child run per job, and every job's run
folder must stay under ``outputs/multirun/<date>/<time>/<job>``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from conftest import REPO, check_sweep_record, children_with
import warm_python


SMALL = ("experiment=symbols_only", "symbols.candidates.policy=sample")  # 20 LLM prompts a job, no planning
CELL, TURN = "symbols.grounding.cell_size_m", "symbols.grounding.turn_angle_deg"
WARM_GRID = (f"{CELL}=1.0,0.5", f"{TURN}=90,45")  # the grounded steps change, not the prompts


def _multirun(*overrides: str, outputs: Path) -> subprocess.CompletedProcess:
    """``grail -m ...`` as a user types it, with every output under ``outputs``."""
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    return warm_python.run([sys.executable, "-m", "grail", "-m", f"paths.outputs={outputs}", "progress=false", *SMALL,
                           *overrides], cwd=REPO, env=env, timeout=600)


@pytest.mark.slow
def test_jobs_run_in_turn_by_one_process_share_one_mlflow_and_one_figure_process(warm_outputs: Path) -> None:
    """The basic launcher runs the jobs in the sweep's own process: one MLflow process (opened for the
    parent run) records every job, closes the sweep and makes its closing table (the sweep's process
    never imports mlflow), one figure process draws every job's figures."""
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    command = [sys.executable, "-X", "importtime", "-m", "grail", "-m", f"paths.outputs={warm_outputs}", "progress=false", *SMALL,
               f"{CELL}=1.0,0.5,2.0"]  # every answer in the warm store
    proc = subprocess.Popen(command, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen: dict[bytes, set[int]] = {b"grail.tracking.worker": set(), b"grail.report.drawer": set()}
    with ThreadPoolExecutor(1) as pool:
        output = pool.submit(proc.communicate, timeout=600)
        while proc.poll() is None:  # each of these processes lives for seconds: a sample every 50 ms sees each
            for marker, pids in seen.items():
                pids.update(children_with(proc.pid, marker))
            time.sleep(0.05)
        stdout, stderr = output.result()
    assert proc.returncode == 0, stderr[-3000:]
    sweep, parent, children = check_sweep_record(warm_outputs, 3)
    assert [c.data.params[CELL] for c in children] == ["1.0", "0.5", "2.0"]
    assert all((sweep / str(n) / "fig3bd_clustering.png").is_file() for n in range(3))
    assert len(seen[b"grail.tracking.worker"]) == 1 and len(seen[b"grail.report.drawer"]) == 1
    assert "sweep summary (" in stdout and "job 2: symbols.grounding.cell_size_m=2.0" in stdout
    imported = [line.rsplit("|", 1)[-1].strip() for line in stderr.splitlines() if line.startswith("import time:")]
    assert "hydra" in imported and not [m for m in imported if m.split(".")[0] == "mlflow"]  # the table too is the child's


def test_slurm_launcher_config_composes() -> None:
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.utils import get_class

    from grail.config import CONF_DIR, register_configs

    register_configs()
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose("config", overrides=["hydra/launcher=slurm", "hydra.launcher.partition=gpu"],
                          return_hydra_config=True)
    finally:
        GlobalHydra.instance().clear()
    launcher = cfg.hydra.launcher
    assert get_class(launcher._target_).__name__ == "SlurmLauncher"
    assert launcher.partition == "gpu" and launcher.cpus_per_task == 2 and launcher.timeout_min == 60
    assert launcher.submitit_folder == f"{cfg.hydra.sweep.dir}/.submitit/%j"  # job logs stay in the sweep folder
