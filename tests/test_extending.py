"""A stage and a task family of one's own: one module and one YAML file each, nothing else touched.

The two live in ``tests/data/extension/`` (``hello_stage.py`` + ``conf/hello/default.yaml``,
``open_room.py`` + ``conf/task/open_room.yaml``), outside ``grail/`` and ``conf/``; the ``grail``
command finds the modules on ``PYTHONPATH`` and the YAML files on Hydra's search path, and checks
their settings against the schemas the modules declare before any folder is made.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO

pytestmark = pytest.mark.slow
EXTENSION = REPO / "tests" / "data" / "extension"
QUICK = ("symbols.candidates.policy=sample", "tracking.enabled=false")


def grail(outputs: Path, *overrides: str) -> subprocess.CompletedProcess:
    """``grail`` as a user runs it, in a fresh interpreter with the extension's folder on PYTHONPATH and
    its conf/ on Hydra's search path."""
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True", "PYTHONPATH": str(EXTENSION), "GRAIL_SERVER": "off"}
    return subprocess.run([sys.executable, "-m", "grail", f"paths.outputs={outputs}", "progress=false",
                           f"hydra.searchpath=[file://{EXTENSION / 'conf'}]", *overrides],
                          cwd=REPO, env=env, capture_output=True, text=True, timeout=600, stdin=subprocess.DEVNULL)


def test_each_extension_is_one_module_and_one_yaml_that_nothing_else_names() -> None:
    files = sorted(p.relative_to(EXTENSION).as_posix() for p in EXTENSION.rglob("*") if p.is_file()
                   and "__pycache__" not in p.parts)
    assert files == ["conf/hello/default.yaml", "conf/task/open_room.yaml", "hello_stage.py", "open_room.py"]
    for path in [*(REPO / "grail").rglob("*.py"), *(REPO / "conf").rglob("*.yaml")]:
        text = path.read_text()
        assert "hello_stage" not in text and "open_room" not in text and "OpenRoom" not in text, path


def test_a_stage_of_ones_own_runs_after_the_stages_it_needs(warm_outputs: Path) -> None:
    run = grail(warm_outputs, "+hello=default", "stages=[simulate,symbols,hello_stage.HelloStage]", *QUICK)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "hello: greeted 4 symbols" in run.stdout
    (run_dir,) = [p for p in (warm_outputs / "runs").glob("*/*") if p.is_dir()]
    assert (run_dir / "hello.txt").read_text().splitlines() == [
        "hello hello, stand still", "hello hello, move forward", "hello hello, turn left", "hello hello, turn right"]


def test_a_stage_of_ones_own_has_its_settings_checked_before_any_folder(tmp_path: Path) -> None:
    run = grail(tmp_path / "outputs", "+hello=default", "hello.repeat=0", "stages=[simulate,symbols,hello_stage.HelloStage]")
    assert run.returncode == 2, run.stderr[-3000:]
    assert run.stderr.strip() == "grail: error: hello.repeat=0: must be >= 1"
    assert not (tmp_path / "outputs").exists()


def test_a_task_family_of_ones_own_is_planned_and_validated(warm_outputs: Path) -> None:
    run = grail(warm_outputs, "task=open_room", "stages=[simulate,symbols,domain,plan]", *QUICK)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "tasks: 3/3 solved by Fast Downward with validated plans" in run.stdout
    (run_dir,) = [p for p in (warm_outputs / "runs").glob("*/*") if p.is_dir()]
    room = json.loads((run_dir / "problems" / "room001.json").read_text())
    assert (room["rows"], room["cols"], room["blocked"]) == (4, 4, [])
    assert (run_dir / "problems" / "room003.plan").is_file() and (run_dir / "fig6d_mazes.png").is_file()


def test_a_task_family_of_ones_own_has_its_settings_checked_before_any_folder(tmp_path: Path) -> None:
    run = grail(tmp_path / "outputs", "task=open_room", "task.side=1", "stages=[simulate,symbols,domain,plan]")
    assert run.returncode == 2, run.stderr[-3000:]
    assert run.stderr.strip() == "grail: error: task.side=1: must be >= 2"
    assert not (tmp_path / "outputs").exists()
