"""Hydra callbacks. :class:`ConfigCheckCallback` checks a run's composed config before its folder is made;
:class:`MLflowSweepCallback` gives every multirun one MLflow parent run;
:class:`RunFolderOwnerCallback` makes a run's (or a sweep's) folder its own before Hydra writes there.

The sweep callback runs in the process that starts the sweep (before and after all jobs, whatever the launcher),
so the parent exists before any job starts; the jobs attach to it through the sweep folder (see
:mod:`grail.tracking.tracker`). Creating it first also creates a SQLite store's schema once, before
parallel jobs could race to do it.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.utils import JobStatus
from hydra.experimental.callback import Callback
from hydra.types import RunMode
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from grail.errors import ConfigError, GrailError
from grail.infra.owner import claim_folder, release_folder

EXIT_BAD_INPUT = 2
JOB_RETURN_FILE = "job_return.json"  # in a sweep job's folder: its status and the value it returned


def swept_keys(config: DictConfig) -> list[str]:
    """The keys a multirun varies: sweep overrides (``k=1,3``, ``interval(...)``) and sweeper params."""
    overrides = [str(o) for o in config.hydra.overrides.task]
    keys = [o.get_key_element() for o in OverridesParser.create().parse_overrides(overrides) if o.is_sweep_override()]
    params = OmegaConf.select(config, "hydra.sweeper.params")
    keys += [str(k) for k in (params or {}) if str(k) not in keys]
    return keys


def sweep_summary(sweep_dir: Path, table: str) -> str:
    """The sweep's table (``grail-compare --sweep latest``, made by its MLflow process) with a heading line."""
    return f"\nsweep summary ({sweep_dir}; grail-compare --sweep latest):\n{table}"


def _sweep_dir(config: DictConfig) -> Path:
    return Path(str(config.hydra.sweep.dir)).resolve()


RUN_STARTED: list[bool] = []  # set once Hydra's main composed a run's config (what fails later is not the config's)


class ConfigCheckCallback(Callback):
    """Check a single run's config as Hydra composed it, before the run's folder is made (the first
    callback of ``conf/config.yaml``): a bad value ends in one line, exit 2, nothing on disk."""

    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        from omegaconf import open_dict, read_write

        from grail.commands.checks import check_config
        from grail.tracking import tracker

        RUN_STARTED.append(True)
        task_cfg = config.copy()
        with read_write(task_cfg), open_dict(task_cfg):
            del task_cfg["hydra"]
        if task_cfg.tracking.get("enabled") and str(task_cfg.tracking.get("_target_", "")).endswith(".MLflowTracker"):
            tracker.start_child_early()  # mlflow is imported on the other core beside the check's imports
        try:
            check_config(task_cfg)
        except GrailError as exc:
            tracker.drop_early_child()
            print(f"grail: error: {exc}", file=sys.stderr)
            sys.exit(EXIT_BAD_INPUT)


_OPEN_SWEEPS: list[tuple[Callback, DictConfig]] = []  # callbacks whose multirun started and has not ended


def end_failed_sweeps() -> None:
    """End, as failed, the multiruns whose sweeper raised: Hydra then calls no ``on_multirun_end``
    (Optuna raises once every trial has failed), and the parent run stayed RUNNING, its folder claimed."""
    while _OPEN_SWEEPS:
        callback, config = _OPEN_SWEEPS.pop()
        callback.on_multirun_end(config, failed=True)


def _ended(callback: Callback) -> None:
    _OPEN_SWEEPS[:] = [(c, k) for c, k in _OPEN_SWEEPS if c is not callback]


class MLflowSweepCallback(Callback):
    """Open a parent MLflow run when a multirun starts; summarise and close it when it ends."""

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        tracker = instantiate(config.tracking)
        keys = swept_keys(config)
        params = {  # the options chosen (hydra/sweeper=symbols_dbcv), as typed, not Hydra's class paths
            "sweeper": str(OmegaConf.select(config, "hydra.runtime.choices.hydra/sweeper")),
            "launcher": str(OmegaConf.select(config, "hydra.runtime.choices.hydra/launcher")),
            "sweep_metric": str(config.sweep_metric),
            "swept": ",".join(keys),
            "overrides": " ".join(str(o) for o in config.hydra.overrides.task)[:500],
        }
        tracker.start_sweep(_sweep_dir(config), params, keys)
        _OPEN_SWEEPS.append((self, config))

    def on_multirun_end(self, config: DictConfig, failed: bool = False, **kwargs: Any) -> None:
        """Close the parent run; ``failed``: the sweeper itself failed (FAILED whatever its jobs did)."""
        _ended(self)
        tracker = instantiate(config.tracking)
        table = tracker.end_sweep(_sweep_dir(config), str(config.sweep_metric), failed=failed)
        if table is not None:
            print(sweep_summary(_sweep_dir(config), table))

    def on_job_end(self, config: DictConfig, job_return: Any, **kwargs: Any) -> None:
        """Leave what a sweep job returned to the sweeper in its folder (``job_return.json``): the
        basic sweeper keeps nothing of it, and on a cluster it is the job's last word."""
        if config.hydra.mode != RunMode.MULTIRUN:
            return
        completed = job_return.status == JobStatus.COMPLETED
        value = job_return._return_value  # the property re-raises a failed job's exception
        number = isinstance(value, (int, float)) and math.isfinite(value)
        record = {"status": job_return.status.name, "sweep_metric": str(config.sweep_metric),
                  "return_value": float(value) if completed and number else None}
        if not completed:
            record["error"] = str(value)[:500]
        (Path(str(config.hydra.runtime.output_dir)) / JOB_RETURN_FILE).write_text(json.dumps(record, indent=2))


class RunFolderOwnerCallback(Callback):
    """Claim the run folder (``hydra.run.dir``) or the sweep folder before anything is written there.

    Folder names are unique per process already (``conf/config.yaml``); this catches a folder
    given by hand (``hydra.run.dir=...``) that another run still writes to: one line, exit 2.
    Runs before Hydra saves ``.hydra/`` and opens the log, so the other run's files stay intact.
    """

    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        _claim(Path(str(config.hydra.run.dir)), "run folder")

    def on_run_end(self, config: DictConfig, **kwargs: Any) -> None:
        release_folder(Path(str(config.hydra.run.dir)))

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        _claim(_sweep_dir(config), "sweep folder")
        _OPEN_SWEEPS.append((self, config))

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        _ended(self)
        release_folder(_sweep_dir(config))


def _claim(folder: Path, what: str) -> None:
    try:
        claim_folder(folder.resolve(), what)
    except ConfigError as exc:
        print(f"grail: error: {exc}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
