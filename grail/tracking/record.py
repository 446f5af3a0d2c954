"""What a run's MLflow record carries besides the config values (used by :mod:`grail.tracking.tracker`).

- MLflow's standard system tags, which ``MlflowClient.create_run`` does not set by itself (only
  ``mlflow.start_run`` does): the git commit of GRAIL's checkout and whether it had uncommitted
  changes, the entry point, the user;
- a run name that says what ran and tells runs apart: the command's overrides (``transform=identity
  llm=openai``, else ``defaults``) and the run folder's time and token (``[05:32:04 6964ed]``);
- long lists in the config (the 48 actuation segments) as one JSON artifact plus a one-line
  summary parameter, instead of one parameter per field of every item;
- a ``.txt`` copy of every PDDL file and plan in the run folder: MLflow's UI chooses its preview by
  the file's extension alone, and shows ``.pddl`` and ``.plan`` files only as a download.
"""

from __future__ import annotations

import getpass
import json
import os
import re
import shutil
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


_RUN_FOLDER = re.compile(r"^(?P<h>\d\d)-(?P<m>\d\d)-(?P<s>\d\d)(\.\d+)?-(?P<token>\w+)$")  # conf/config.yaml's hydra.run.dir


def run_name(overrides: list[str], run_dir: str | None = None) -> str:
    """The overrides that change what runs, in the order given (``defaults`` when there are none), and
    the time and token of the run folder, so that two runs of one command are told apart."""
    chosen = [o for o in overrides if not o.lstrip("+~").startswith(NOISE_OVERRIDES)]
    what = " ".join(chosen) if chosen else "defaults"
    if not run_dir:
        return what
    folder = Path(run_dir).name
    match = _RUN_FOLDER.match(folder)
    return f"{what} [{match['h']}:{match['m']}:{match['s']} {match['token']}]" if match else f"{what} [{folder}]"


def short_override(override: str) -> str:
    """``key=value`` with a float value of more than four significant digits at four (an Optuna trial's
    ``transform.k=22.216758141503806`` reads ``transform.k=22.22``); anything else as typed (``k=2.0``)."""
    key, sep, value = override.partition("=")
    try:
        number = float(value)
    except ValueError:
        return override
    short = f"{number:.4g}"
    return override if not sep or float(short) == number else f"{key}={short}"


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


PREVIEWED_AS_TEXT = (".pddl", ".plan")  # text files whose extension MLflow's UI does not preview


def text_copies(run_dir: Path, into: Path) -> list[Path]:
    """``<name>.pddl.txt`` and ``<name>.plan.txt`` copies (under ``into``, same relative folders) of the
    domains, problems and plans in ``run_dir``, for MLflow's UI to preview."""
    copies = []
    for path in sorted(p for p in Path(run_dir).rglob("*") if p.suffix in PREVIEWED_AS_TEXT and p.is_file()):
        copy = into / path.relative_to(run_dir).with_name(path.name + ".txt")
        copy.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(path, copy)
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
