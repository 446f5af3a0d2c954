"""What a run's MLflow record carries besides the config values (used by :mod:`grail.tracking.tracker`).

- MLflow's standard system tags, which ``MlflowClient.create_run`` does not set by itself (only
  ``mlflow.start_run`` does): the git commit of GRAIL's checkout and whether it had uncommitted
  changes, the entry point, the user;
- a run name that says what ran: the command's overrides (``transform=identity llm=openai``);
- long lists in the config (the 48 actuation segments) as one JSON artifact plus a one-line
  summary parameter, instead of one parameter per field of every item;
- a ``.txt`` copy of every PDDL domain in the run folder: MLflow's UI previews ``.txt`` files
  but shows ``.pddl`` ones only as a download.
"""

from __future__ import annotations

import getpass
import json
import os
import re
import subprocess
from pathlib import Path
from typing import Any, Mapping

from grail.config import REPO_ROOT

MAX_LIST_ITEMS = 8  # a config list longer than this becomes an artifact
MAX_RUN_NAME = 250
SWEEP_TAG = "grail.sweep"  # the sweep folder: on the parent run and on every job's run
SWEEP_JOB_TAG = "grail.sweep_job"  # the job number within the sweep
ROLE_TAG = "grail.role"  # "sweep" on a parent run
PARENT_TAG = "mlflow.parentRunId"  # MLflow's own nesting tag (the UI shows children under the parent)
KIND_TAG, KIND = "mlflow.experimentKind", "custom_model_development"  # MLflow 3's UI: the runs table, not traces
HOST_TAG, PID_TAG = "grail.host", "grail.pid"  # the tracked process: a run whose process died is closed as KILLED
NOISE_OVERRIDES = ("paths.", "progress=", "hydra.", "hydra/")  # where outputs go, not what ran
DOMAIN_START = re.compile(r"^\s*(;[^\n]*\n\s*)*\(\s*define\s*\(\s*domain\b", re.IGNORECASE)
_ITEM_KEY = re.compile(r"^(?P<prefix>.+?)\.(?P<index>\d+)\.(?P<field>.+)$")


def system_tags(argv0: str) -> dict[str, str]:
    """``mlflow.source.*`` and ``mlflow.user``, and ``grail.git_dirty`` / ``grail.version``, for the
    tracked process whose ``sys.argv[0]`` is ``argv0`` (it may be another process than this one)."""
    from grail import __version__

    entry = Path(argv0).name if argv0 else "grail"
    tags = {"mlflow.source.name": "grail" if entry in ("__main__.py", "-c", "") else entry,
            "mlflow.source.type": "LOCAL", "mlflow.user": _user(), "grail.version": __version__}
    commit = _git("rev-parse", "HEAD")
    if commit:  # an installed wheel has no checkout: the version tag says what ran
        tags["mlflow.source.git.commit"] = commit
        tags["grail.git_dirty"] = "true" if _git("status", "--porcelain", "--untracked-files=no") else "false"
        branch = _git("rev-parse", "--abbrev-ref", "HEAD")
        if branch and branch != "HEAD":
            tags["mlflow.source.git.branch"] = branch
    return tags


def run_name(overrides: list[str]) -> str:
    """The overrides that change what runs, in the order given; ``defaults`` when there are none."""
    chosen = [o for o in overrides if not o.lstrip("+~").startswith(NOISE_OVERRIDES)]
    return " ".join(chosen) if chosen else "defaults"


def collapse_lists(params: Mapping[str, str]) -> tuple[dict[str, str], dict[str, list[dict[str, Any]]]]:
    """Params with each long list (``a.b.<i>.<field>`` keys) replaced by one summary param, and
    those lists as plain data (key -> items) for an artifact each."""
    items: dict[str, dict[int, dict[str, str]]] = {}
    for key, value in params.items():
        match = _ITEM_KEY.match(key)
        if match:
            items.setdefault(match["prefix"], {}).setdefault(int(match["index"]), {})[match["field"]] = value
    long_lists = {prefix: [_typed(found[i]) for i in sorted(found)] for prefix, found in items.items()
                  if len(found) > MAX_LIST_ITEMS}
    kept = {k: v for k, v in params.items()
            if not (_ITEM_KEY.match(k) and _ITEM_KEY.match(k)["prefix"] in long_lists)}  # type: ignore[index]
    for prefix, values in long_lists.items():
        kept[prefix] = _summary(values, artifact_name(prefix))
    return kept, long_lists


def artifact_name(prefix: str) -> str:
    return f"params/{prefix}.json"


def write_lists(lists: Mapping[str, list[dict[str, Any]]], folder: Path) -> None:
    """One JSON file per collapsed list under ``folder/params/`` (logged as the run's artifacts)."""
    for prefix, values in lists.items():
        path = folder / artifact_name(prefix)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(values, indent=2))


def domain_text_copies(run_dir: Path, into: Path) -> list[Path]:
    """``<name>.pddl.txt`` copies (under ``into``, same relative folders) of the PDDL domains in
    ``run_dir``: the accepted one, the pruned one, every attempt. Problems are left out (25+)."""
    copies = []
    for path in sorted(Path(run_dir).rglob("*.pddl")):
        text = path.read_text(errors="replace")
        if DOMAIN_START.match(text):
            copy = into / path.relative_to(run_dir).with_name(path.name + ".txt")
            copy.parent.mkdir(parents=True, exist_ok=True)
            copy.write_text(text)
            copies.append(copy)
    return copies


def _summary(values: list[dict[str, Any]], where: str) -> str:
    seconds = [v["duration_s"] for v in values if isinstance(v.get("duration_s"), (int, float))]
    total = f", {sum(seconds):.1f} s in all" if len(seconds) == len(values) else ""
    return f"{len(values)} items{total} ({where})"


def _typed(item: dict[str, str]) -> dict[str, Any]:
    """Numbers back as numbers (flattened params are strings)."""
    out: dict[str, Any] = {}
    for key, value in item.items():
        try:
            out[key] = int(value) if re.fullmatch(r"-?\d+", value) else float(value)
        except ValueError:
            out[key] = value
    return out


def _user() -> str:
    try:
        return getpass.getuser()
    except (KeyError, OSError):  # a uid without a passwd entry (containers)
        return os.environ.get("USER", "unknown")


def _git(*args: str) -> str:
    """git's answer in GRAIL's checkout, '' when it is not one (an installed wheel) or git is absent."""
    if not (REPO_ROOT / ".git").exists():
        return ""
    try:
        out = subprocess.run(["git", "-C", str(REPO_ROOT), *args], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return ""
    return out.stdout.strip() if out.returncode == 0 else ""
