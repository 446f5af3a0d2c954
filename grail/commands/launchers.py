"""Can a sweep's launcher start here? Checked before any folder or MLflow run is made.

Without it, ``grail -m hydra/launcher=slurm`` off a Slurm node, or ``hydra/launcher=ray_cluster``
with a head node that is not running (or without Ray's auth token), ends in a traceback from
submitit or Ray after the sweep's folder and its MLflow parent run were already made. Here each
becomes one line naming the value and what would work.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Sequence
from pathlib import Path

from hydra.core.override_parser.overrides_parser import OverridesParser

from grail.errors import ConfigError
from grail.llm.endpoint import connect_error

RAY_ADDRESS_KEY = "hydra.launcher.ray.init.address"


def check_launcher(overrides: Sequence[str]) -> None:
    """Raise ConfigError when the chosen launcher cannot start a sweep on this machine."""
    values = {o.get_key_element(): o.value() for o in OverridesParser.create().parse_overrides(list(overrides))}
    launcher = str(values.get("hydra/launcher", "basic"))
    if launcher == "slurm" and not shutil.which("srun"):
        raise ConfigError("hydra/launcher=slurm: this machine is not a Slurm node (no srun on PATH); submit the "
                          "sweep from a login node of the cluster, or run it here with hydra/launcher=joblib or "
                          "hydra/launcher=submitit_local")
    if launcher == "ray_cluster":
        _check_ray_head(str(values.get(RAY_ADDRESS_KEY, os.environ.get("RAY_ADDRESS", "auto"))))


def _check_ray_head(address: str) -> None:
    """A head node's HOST:PORT that answers, and the auth token Ray 2.61 asks of every client."""
    if address in ("auto", "local", "None", ""):  # Ray looks for a cluster started on this machine
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise ConfigError(f"{RAY_ADDRESS_KEY}={address}: not HOST:PORT with a port number; give the head node's "
                          "address and the --port of its `ray start --head` (e.g. 10.0.0.5:6380)")
    reason = connect_error(host, int(port))
    if reason:
        raise ConfigError(f"{RAY_ADDRESS_KEY}={address}: no Ray head node answers there ({reason}); start one "
                          f"(ray start --head --port={port}) or point {RAY_ADDRESS_KEY} at it")
    if os.environ.get("RAY_AUTH_MODE", "").lower() == "disabled":
        return
    token_file = Path(os.environ.get("RAY_AUTH_TOKEN_PATH") or Path.home() / ".ray" / "auth_token")
    if not os.environ.get("RAY_AUTH_TOKEN") and not token_file.is_file():
        raise ConfigError("hydra/launcher=ray_cluster: Ray's token authentication is on and this machine has no "
                          "token; export RAY_AUTH_TOKEN (`ray get-auth-token` on the head node prints it), or set "
                          "RAY_AUTH_MODE=disabled if the cluster was started without it")
