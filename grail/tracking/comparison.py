"""The runs of an experiment, or of one sweep, as one table read from MLflow's client API (the same
on the SQLite store under ``outputs/`` and on a tracking server): what ``grail-compare`` prints and
what a sweep's closing table shows (made in the MLflow process, where mlflow is imported already)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import pandas as pd

from grail.errors import InputError
from grail.tracking.tracker import ROLE_TAG, SWEEP_TAG, sweep_runs

DEFAULT_METRICS = ("ari", "dbcv", "n_clusters", "noise_fraction")


def _client(uri: str) -> Any:
    from mlflow.tracking import MlflowClient

    if uri.startswith("sqlite:///") and not Path(uri[len("sqlite:///"):]).is_file():
        raise InputError(f"no MLflow store at {uri[len('sqlite:///'):]}; run grail first, or pass --tracking-uri")
    return MlflowClient(uri)


def _experiment_id(client: Any, name: str, uri: str) -> str:
    experiment = client.get_experiment_by_name(name)
    if experiment is None:
        names = ", ".join(sorted(e.name for e in client.search_experiments())) or "none"
        raise InputError(f"--experiment={name}: no such experiment in {uri}; experiments there: {names}")
    return experiment.experiment_id


def resolve_sweep(client: Any, experiment_id: str, sweep: str) -> str:
    """The ``grail.sweep`` tag value that ``sweep`` names: ``latest``, a parent run id, or the sweep folder."""
    if sweep == "latest":
        parents = client.search_runs([experiment_id], filter_string=f"tags.`{ROLE_TAG}` = 'sweep'",
                                     order_by=["attributes.start_time DESC"], max_results=1)
        if not parents:
            raise InputError("--sweep=latest: this experiment has no sweep; run one with grail -m ...")
        return parents[0].data.tags[SWEEP_TAG]
    if len(sweep) == 32 and all(c in "0123456789abcdef" for c in sweep):
        from mlflow.exceptions import MlflowException

        try:
            tags = client.get_run(sweep).data.tags
        except MlflowException:
            raise InputError(f"--sweep={sweep}: no run with that id") from None
        if SWEEP_TAG not in tags:
            raise InputError(f"--sweep={sweep}: that run is not part of a sweep")
        return tags[SWEEP_TAG]
    return str(Path(sweep).expanduser().resolve())


def runs_table(runs: list, metrics: Sequence[str] | None = None, params: Sequence[str] | None = None,
               all_params: bool = False) -> pd.DataFrame:
    """One row per run: name, id, status, the parameters that differ (or those asked for), metrics.

    ``metrics=None`` shows the default metrics that some run has; a named metric no run has is an error.
    """
    if not runs:
        raise InputError("no runs to compare")
    all_param_keys = sorted({k for r in runs for k in r.data.params})
    if params:
        unknown = [p for p in params if p not in all_param_keys]
        if unknown:
            raise InputError(f"--params: {unknown[0]!r} is in none of the runs; e.g. {', '.join(all_param_keys[:8])}")
        shown_params = list(params)
    elif all_params:
        shown_params = all_param_keys
    else:
        shown_params = [k for k in all_param_keys if len({r.data.params.get(k, "") for r in runs}) > 1]
    metric_keys = sorted({k for r in runs for k in r.data.metrics})
    if metrics is None:
        shown_metrics = [m for m in DEFAULT_METRICS if m in metric_keys]
    else:
        unknown = [m for m in metrics if m not in metric_keys]
        if unknown:
            raise InputError(f"--metrics: {unknown[0]!r} is in none of the runs; metrics there: {', '.join(metric_keys)}")
        shown_metrics = list(metrics)
    rows = []
    for r in runs:
        row: dict[str, Any] = {"run": r.info.run_name, "run_id": r.info.run_id, "status": r.info.status}
        row.update({k: r.data.params.get(k, "") for k in shown_params})
        row.update({m: r.data.metrics.get(m, float("nan")) for m in shown_metrics})
        rows.append(row)
    return pd.DataFrame(rows, columns=["run", "run_id", "status", *shown_params, *shown_metrics])


def compare(tracking_uri: str, experiment: str, sweep: str | None = None, metrics: Sequence[str] | None = None,
            params: Sequence[str] | None = None, all_params: bool = False, sort: str | None = None,
            max_runs: int = 1000) -> pd.DataFrame:
    """The comparison table of an experiment's runs (sweep parents left out) or of one sweep's jobs."""
    client = _client(tracking_uri)
    experiment_id = _experiment_id(client, experiment, tracking_uri)
    if sweep is not None:
        tag = resolve_sweep(client, experiment_id, sweep)
        runs = sweep_runs(client, experiment_id, tag)
        if not runs:
            raise InputError(f"--sweep={sweep}: no job runs tagged {SWEEP_TAG}={tag} in experiment {experiment}")
    else:
        runs = client.search_runs([experiment_id], order_by=["attributes.start_time ASC"], max_results=max_runs)
        runs = [r for r in runs if r.data.tags.get(ROLE_TAG) != "sweep"]
    table = runs_table(runs, metrics, params, all_params)
    if sort is not None:
        if sort not in table.columns:
            raise InputError(f"--sort={sort}: not a column of the table; columns: {', '.join(table.columns)}")
        table = table.sort_values(sort, ascending=False, kind="stable", na_position="last")
    return table.reset_index(drop=True)


def render(table: pd.DataFrame) -> str:
    """The table as text: short run ids, 4 significant digits."""
    shown = table.assign(run_id=table["run_id"].str[:8])
    return shown.to_string(index=False, float_format=lambda v: f"{v:.4g}")
