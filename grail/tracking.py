"""MLflow tracking: the one place that talks to MLflow.

Each run logs the resolved config as flat parameters, the stage metrics, and the run folder's
files as artifacts. The default store is a SQLite file under ``outputs/``; any tracking URI
(a server, a file store) is a config value.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Any, Mapping

log = logging.getLogger(__name__)

MAX_PARAM_LENGTH = 500  # MLflow's limit on a parameter value


def flatten(node: Any, prefix: str = "") -> dict[str, str]:
    """Nested dicts/lists as ``a.b.c`` → str, the way MLflow params and comparisons want them."""
    flat: dict[str, str] = {}
    if isinstance(node, Mapping):
        for key, value in node.items():
            flat.update(flatten(value, f"{prefix}.{key}" if prefix else str(key)))
    elif isinstance(node, list) and any(isinstance(v, (Mapping, list)) for v in node):
        for i, value in enumerate(node):
            flat.update(flatten(value, f"{prefix}.{i}"))
    else:
        flat[prefix] = str(node)[:MAX_PARAM_LENGTH]
    return flat


class MLflowTracker:
    """Start, log to and end one MLflow run; ``enabled=false`` makes every call a no-op."""

    def __init__(self, enabled: bool = True, tracking_uri: str = "", experiment: str = "grail",
                 run_name: str | None = None):
        self.enabled = enabled
        self.tracking_uri = tracking_uri
        self.experiment = experiment
        self.run_name = run_name
        self.run_id: str | None = None
        self._client = None

    def start(self, params: Mapping[str, str], tags: Mapping[str, str] | None = None) -> None:
        if not self.enabled:
            return
        import mlflow
        from mlflow.tracking import MlflowClient

        _prepare_sqlite_store(self.tracking_uri)
        mlflow.set_tracking_uri(self.tracking_uri)
        self._client = MlflowClient(self.tracking_uri)
        experiment = self._client.get_experiment_by_name(self.experiment)
        experiment_id = experiment.experiment_id if experiment else self._client.create_experiment(
            self.experiment, artifact_location=_artifact_location(self.tracking_uri, self.experiment))
        run = self._client.create_run(experiment_id, run_name=self.run_name, tags=dict(tags or {}))
        self.run_id = run.info.run_id
        from mlflow.entities import Param

        items = [Param(k, v) for k, v in params.items()]
        for i in range(0, len(items), 100):  # MLflow takes at most 100 params per batch
            self._client.log_batch(self.run_id, params=items[i:i + 100])

    def log_metrics(self, metrics: Mapping[str, float], step: int | None = None) -> None:
        if not self.run_id:
            return
        from mlflow.entities import Metric
        import time

        now = int(time.time() * 1000)
        batch = [Metric(k, float(v), now, step or 0) for k, v in metrics.items()
                 if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(float(v))]
        if batch:
            self._client.log_batch(self.run_id, metrics=batch)

    def log_artifacts(self, folder: Path) -> None:
        if self.run_id:
            self._client.log_artifacts(self.run_id, str(folder))

    def end(self, status: str = "FINISHED") -> None:
        if self.run_id:
            self._client.set_terminated(self.run_id, status=status)

    @property
    def link(self) -> str:
        """Where to find the run: the experiment and run id (``make ui`` opens the store)."""
        return f"{self.tracking_uri} run {self.run_id}" if self.run_id else "(tracking disabled)"


def _prepare_sqlite_store(uri: str) -> None:
    """Create the folder of a ``sqlite:///`` store; MLflow creates the database itself."""
    if uri.startswith("sqlite:///"):
        Path(uri[len("sqlite:///"):]).parent.mkdir(parents=True, exist_ok=True)


def _artifact_location(uri: str, experiment: str) -> str | None:
    """Keep a SQLite store's artifacts next to it (``outputs/mlartifacts``), not in the cwd."""
    if uri.startswith("sqlite:///"):
        return (Path(uri[len("sqlite:///"):]).parent / "mlartifacts" / experiment).resolve().as_uri()
    return None
