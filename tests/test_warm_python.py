"""The suite's warm Python (tests/warm_python.py) runs a command as a fresh interpreter would."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import warm_python
from conftest import REPO

BAD_OVERRIDE = [sys.executable, "-m", "grail", "transform.k=-1"]


@pytest.fixture(autouse=True)
def _served(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("GRAIL_TESTS_FRESH_PYTHON", raising=False)


def test_a_forked_command_prints_and_exits_as_a_fresh_interpreter_does(tmp_path: Path) -> None:
    fresh = subprocess.run(BAD_OVERRIDE, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    forked = warm_python.run(BAD_OVERRIDE, cwd=tmp_path, timeout=120)
    assert isinstance(warm_python.popen(["true"], cwd=tmp_path), subprocess.Popen)  # not python -m grail: as usual
    assert forked.returncode == fresh.returncode == 2
    assert forked.stdout == fresh.stdout and forked.stderr == fresh.stderr
    assert forked.stderr.startswith("grail: error: transform.k=-1")


def test_a_forked_command_runs_in_its_own_folder(tmp_path: Path) -> None:
    command = [sys.executable, "-m", "grail", "--cfg", "job", "--resolve", "--package", "paths"]
    forked = warm_python.run(command, cwd=tmp_path, timeout=120)  # paths.root is ${grail:cwd}
    fresh = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert forked.returncode == 0, forked.stderr
    assert f"root: {tmp_path}\n" in forked.stdout and forked.stdout == fresh.stdout


def test_a_forked_command_killed_reports_the_signal(tmp_path: Path) -> None:
    process = warm_python.popen([sys.executable, "-m", "grail", f"paths.outputs={tmp_path}", "progress=false",
                                 "tracking.enabled=false"], cwd=REPO, env=dict(os.environ))
    assert isinstance(process, warm_python.WarmProcess) and process.poll() is None
    assert Path(f"/proc/{process.pid}/cmdline").exists()  # the command's own process, not a client's
    time.sleep(0.5)
    os.kill(process.pid, signal.SIGKILL)
    process.communicate(timeout=60)
    assert process.returncode == -signal.SIGKILL


def test_fresh_python_on_request(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("GRAIL_TESTS_FRESH_PYTHON", "1")
    process = warm_python.popen(BAD_OVERRIDE, cwd=tmp_path)
    assert isinstance(process, subprocess.Popen)
    process.communicate(timeout=120)
    assert process.returncode == 2


PROBE = '''
import atexit, os
pipes = [os.pipe() for _ in range(8)]  # the lowest free numbers: those the fork left free are among them
def check():
    closed = [fd for pair in pipes for fd in pair if not _open(fd)]
    print("closed before exit:", closed, flush=True)
def _open(fd):
    try:
        os.fstat(fd)
        return True
    except OSError:
        return False
atexit.register(check)
'''


def test_a_forked_command_keeps_its_files_open_until_it_exits(tmp_path: Path) -> None:
    """The server's sockets are gone from the child for good: none is closed again while the command
    exits (a Fast Downward worker's pipe, open at that number, once lost its reader that way)."""
    (tmp_path / "probe.py").write_text(PROBE)
    command = [sys.executable, "-m", "probe"]
    process = warm_python.WarmProcess(command, "probe", warm_python._server_path(), tmp_path, None, True, False)
    out, err = process.communicate(timeout=60)
    assert process.returncode == 0, err
    assert out == "closed before exit: []\n"
