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


def test_python_c_code_forked_on_request_runs_as_a_fresh_interpreter_runs_it(tmp_path: Path) -> None:
    code = "import os, sys; print(sys.argv, repr(sys.path[0]), __name__, os.getcwd()); raise SystemExit(4)"
    command = [sys.executable, "-c", code, "one", "two"]
    fresh = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert isinstance(warm_python.popen(command, cwd=tmp_path), subprocess.Popen)  # not asked for: as usual
    process = warm_python.popen(command, cwd=tmp_path, code=True)
    assert isinstance(process, warm_python.WarmProcess)
    out, err = process.communicate(timeout=120)
    assert (process.returncode, out, err) == (fresh.returncode, fresh.stdout, fresh.stderr) == (
        4, f"['-c', 'one', 'two'] '' __main__ {tmp_path}\n", "")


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


CHILD_PROBE = '''
import os, sys
from grail.infra.child_python import start_python_child
import tempfile
stderr = tempfile.TemporaryFile()
child = start_python_child("probe_child:main", stderr, bufsize=int(sys.argv[1]))
child.stdin.write(b"ping\\n")
child.stdin.flush()
print("child said", child.stdout.readline().decode().strip(), flush=True)
child.stdin.close()
print("child exit", child.wait(timeout=60), type(child).__name__, flush=True)
stderr.seek(0)
print("child stderr", stderr.read().decode().strip(), flush=True)
'''
CHILD = '''
import os, sys
def main():
    line = sys.stdin.readline().strip()
    print(f"{line} from {os.getcwd()} mlflow={'mlflow' in sys.modules} {os.environ.get('PROBE_MARK')}", flush=True)
    print("last words", file=sys.stderr, flush=True)
    assert sys.stdin.read() == ""
    sys.exit(3)
'''


@pytest.mark.parametrize("bufsize", [0, -1])
def test_a_forked_commands_child_python_is_forked_too_and_behaves_as_popen(tmp_path: Path, bufsize: int) -> None:
    """grail.infra.child_python's children of a forked command (its MLflow and figure processes) are forked
    from the server, which has mlflow imported: pipes, stderr, folder, environment and exit code as a Popen's."""
    (tmp_path / "probe.py").write_text(CHILD_PROBE)
    (tmp_path / "probe_child.py").write_text(CHILD)
    env = {**os.environ, "PROBE_MARK": "marked"}
    process = warm_python.WarmProcess([sys.executable, "-m", "probe", str(bufsize)], "probe",
                                      warm_python._server_path(), tmp_path, env, True, False)
    out, err = process.communicate(timeout=60)
    assert process.returncode == 0, err
    assert out == (f"child said ping from {tmp_path} mlflow=True marked\n"
                   "child exit 3 PythonChild\nchild stderr last words\n")


@pytest.mark.slow
def test_a_forked_run_killed_is_closed_as_killed_by_its_forked_mlflow_process(outputs: Path) -> None:
    """kill -9 of a forked run: its MLflow process, a sibling forked from the server, sees its stdin
    close and marks the run KILLED, as the run's own child does (test_tracking)."""
    from test_tracking import _running, _runs, _wait_for

    from grail.tracking.record import PID_TAG
    from grail.tools.fault_server import FaultPlan, FaultServer
    from grail.tools.faults import drill_env, grail_command

    with FaultServer(FaultPlan(always="slow"), slow_s=600) as server:  # every LLM request is held: the run waits
        proc = warm_python.popen(grail_command(server.url, outputs), cwd=REPO, env=drill_env())
        try:
            assert isinstance(proc, warm_python.WarmProcess)
            runs = _wait_for(lambda: _runs(outputs, "RUNNING"), proc)
            assert runs[0].data.tags[PID_TAG] == str(proc.pid)
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
            (killed,) = _wait_for(lambda: _runs(outputs, "KILLED"))
        finally:
            proc.kill()
    assert killed.info.run_id == runs[0].info.run_id and killed.info.end_time
    assert not _running(proc.pid)
