"""``grail-ui`` (and ``make ui``): the MLflow UI on a run store, opened on the runs of the grail experiment.

MLflow 3's defaults (4 server workers and its job-execution consumers) left the UI unanswered for
minutes on a 2-core machine; GRAIL submits no MLflow jobs, so this starts one worker without them.
The address it prints opens the runs table in MLflow 3's model-training view (``workflowType``),
not its GenAI screens (traces, prompts), which say nothing of a GRAIL run.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from pathlib import Path
from typing import Sequence


MODEL_TRAINING = "?workflowType=machine_learning"  # MLflow 3's UI: the model-training screens, not GenAI's


def runs_page(tracking_uri: str, experiment: str, host: str, port: int) -> str:
    """The address of the experiment's runs table (the UI's start page when the experiment does not exist yet)."""
    base = f"http://{host}:{port}"
    if tracking_uri.startswith("sqlite:///") and not Path(tracking_uri[len("sqlite:///"):]).is_file():
        return f"{base}/#/{MODEL_TRAINING}"
    from mlflow.tracking import MlflowClient

    found = MlflowClient(tracking_uri).get_experiment_by_name(experiment)
    return f"{base}/#/experiments/{found.experiment_id}/runs{MODEL_TRAINING}" if found else f"{base}/#/{MODEL_TRAINING}"


def main(argv: Sequence[str] | None = None) -> None:
    """The ``grail-ui`` command."""
    parser = argparse.ArgumentParser(prog="grail-ui", description=__doc__.split("\n\n")[0])
    parser.add_argument("--store", type=Path, default=Path("outputs/mlflow.db"),
                        help="the SQLite run store (default: outputs/mlflow.db, where grail run here writes it)")
    parser.add_argument("--experiment", default="grail")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=5000)
    args = parser.parse_args(argv)
    if not 0 < args.port < 65536:
        print(f"grail-ui: error: --port {args.port}: choose a port between 1 and 65535", file=sys.stderr)
        sys.exit(2)
    uri = f"sqlite:///{args.store.resolve()}"
    mlflow = shutil.which("mlflow", path=str(Path(sys.executable).parent)) or shutil.which("mlflow")
    if mlflow is None:
        print("grail-ui: error: the mlflow command is not installed next to this Python", file=sys.stderr)
        sys.exit(2)
    print(f"MLflow UI (Ctrl-C stops it): {runs_page(uri, args.experiment, args.host, args.port)}", flush=True)
    env = {**os.environ, "MLFLOW_SERVER_ENABLE_JOB_EXECUTION": "false"}
    os.execve(mlflow, [mlflow, "ui", "--backend-store-uri", uri, "--host", args.host, "--port", str(args.port),
                       "--workers", "1"], env)


if __name__ == "__main__":
    main()
