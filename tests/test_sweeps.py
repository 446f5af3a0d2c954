"""Sweeps from the command line: Hydra multirun with the joblib, submitit and Optuna plugins.

Every sweep must become one MLflow parent run with a child run per job, and every job's run
folder must stay under ``outputs/multirun/<date>/<time>/<job>``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import REPO

from grail.tracking import PARENT_FILE, PARENT_TAG, ROLE_TAG, SWEEP_TAG

SMALL = ("experiment=symbols_only", "symbols.candidates.policy=sample")  # 20 LLM prompts a job, no planning


def _multirun(*overrides: str, outputs: Path) -> subprocess.CompletedProcess:
    """``grail -m ...`` as a user types it, with every output under ``outputs``."""
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    return subprocess.run([sys.executable, "-m", "grail", "-m", f"paths.outputs={outputs}", "progress=false", *SMALL,
                           *overrides], cwd=REPO, env=env, capture_output=True, text=True, timeout=600)


def _sweep_dir(outputs: Path) -> Path:
    (folder,) = [p for p in (outputs / "multirun").glob("*/*") if p.is_dir()]
    return folder


def _runs(outputs: Path) -> tuple:
    """(parent run, child runs sorted by job number) from the sweep's MLflow store."""
    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{outputs}/mlflow.db")
    runs = client.search_runs([client.get_experiment_by_name("grail").experiment_id])
    (parent,) = [r for r in runs if r.data.tags.get(ROLE_TAG) == "sweep"]
    children = sorted((r for r in runs if r is not parent), key=lambda r: int(r.data.tags["grail.sweep_job"]))
    return parent, children


def _check_nesting(outputs: Path, jobs: int) -> tuple:
    sweep = _sweep_dir(outputs)
    parent, children = _runs(outputs)
    assert len(children) == jobs
    assert parent.data.tags[SWEEP_TAG] == str(sweep) and parent.info.status == "FINISHED"
    assert parent.data.metrics["jobs"] == jobs and parent.data.metrics["jobs_finished"] == jobs
    for number, child in enumerate(children):
        assert child.data.tags[PARENT_TAG] == parent.info.run_id and child.data.tags[SWEEP_TAG] == str(sweep)
        assert child.data.tags["run_dir"] == str(sweep / str(number)) and child.info.status == "FINISHED"
        assert (sweep / str(number) / "symbols.json").is_file()
    return sweep, parent, children


@pytest.mark.slow
def test_grid_in_parallel_with_joblib_is_one_parent_run_and_compares(outputs: Path) -> None:
    result = _multirun("hydra/launcher=joblib", "hydra.launcher.n_jobs=2",
                       "transform.k=1,10", "clustering.min_cluster_size=10,30", outputs=outputs)
    assert result.returncode == 0, result.stderr[-3000:]
    sweep, parent, children = _check_nesting(outputs, 4)
    grid = {(c.data.params["transform.k"], c.data.params["clustering.min_cluster_size"]) for c in children}
    assert grid == {("1.0", "10"), ("1.0", "30"), ("10.0", "10"), ("10.0", "30")}
    assert parent.data.params["launcher"].endswith("JoblibLauncher")
    assert parent.data.params["swept"] == "transform.k,clustering.min_cluster_size"
    assert children[3].info.run_name == "job 3: transform.k=10 clustering.min_cluster_size=30"
    assert parent.data.metrics["ari_max"] == max(c.data.metrics["ari"] for c in children)

    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    table = subprocess.run([sys.executable, "-m", "grail.compare", f"paths.outputs={outputs}", "--sweep", "latest",
                            "--metrics", "n_clusters,ari", "--csv", str(outputs / "sweep.csv")],
                           cwd=REPO, env=env, capture_output=True, text=True, timeout=120)
    assert table.returncode == 0, table.stderr
    header, *rows = table.stdout.splitlines()[:5]
    assert header.split()[3:] == ["clustering.min_cluster_size", "transform.k", "n_clusters", "ari"]
    assert len(rows) == 4 and (outputs / "sweep.csv").read_text().count("\n") == 5
    same = subprocess.run([sys.executable, "-m", "grail.compare", f"paths.outputs={outputs}", "--sweep", "latest"],
                          cwd=REPO, env=env, capture_output=True, text=True, timeout=120)
    assert same.stdout.strip() in result.stdout  # the sweep ended with that very table
    assert f"sweep summary ({sweep}; grail-compare --sweep latest):" in result.stdout


@pytest.mark.slow
def test_submitit_local_launcher_keeps_jobs_under_the_sweep_folder(warm_outputs: Path) -> None:
    outputs = warm_outputs  # job 1 (transform.k=10) is the warm store's run: its answers are there, it asks none
    result = _multirun("hydra/launcher=submitit_local", "transform.k=3,10", outputs=outputs)
    assert result.returncode == 0, result.stderr[-3000:]
    sweep, parent, children = _check_nesting(outputs, 2)
    assert parent.data.params["launcher"].endswith("LocalLauncher")
    assert list((sweep / ".submitit").glob("*/*_log.out"))  # submitit's own job logs, inside the sweep folder
    assert [c.data.params["transform.k"] for c in children] == ["3.0", "10.0"]


@pytest.mark.slow
def test_optuna_searches_k_and_min_cluster_size_on_dbcv(outputs: Path) -> None:
    result = _multirun("hydra/sweeper=symbols_dbcv", "hydra.sweeper.n_trials=2", "sweep_metric=dbcv",
                       outputs=outputs)
    assert result.returncode == 0, result.stderr[-3000:]
    sweep, parent, children = _check_nesting(outputs, 2)
    best = yaml.safe_load((sweep / "optimization_results.yaml").read_text())
    assert set(best["best_params"]) == {"transform.k", "clustering.min_cluster_size"}
    dbcv = [c.data.metrics["dbcv"] for c in children]
    assert best["best_value"] == pytest.approx(max(dbcv))  # the app returned dbcv to the sweeper
    assert parent.data.metrics["dbcv_max"] == pytest.approx(max(dbcv))
    from mlflow.tracking import MlflowClient

    logged = {a.path for a in MlflowClient(f"sqlite:///{outputs}/mlflow.db").list_artifacts(parent.info.run_id)}
    assert {"optimization_results.yaml", PARENT_FILE} <= logged  # the search result, on the parent run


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
