"""``grail-server``: commands run through it as without it, and it steps aside when it must."""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Iterator, NoReturn

import pytest
from conftest import REPO

from grail.sandbox.runner import SandboxLimits, run_calls
from grail.sandbox.drills import hook_disabled
from grail.server.client import socket_path

BIN = Path(sys.executable).parent  # the console scripts a user runs
BAD = ["grail", "transform.k=-1"]


def _env(runtime: Path, **extra: str) -> dict[str, str]:
    """A user's environment with the servers in their own runtime folder, GRAIL_SERVER=manual (only
    the server a test starts is used), not the suite's off; ``GRAIL_SERVER=""``: the variable unset."""
    env = {k: v for k, v in os.environ.items() if k not in ("GRAIL_SERVER", "PYTHONPATH")}
    env = {**env, "XDG_RUNTIME_DIR": str(runtime), "LITELLM_LOCAL_MODEL_COST_MAP": "True", "MPLBACKEND": "Agg",
           "GRAIL_SERVER": "manual", **extra}
    return {k: v for k, v in env.items() if v != "" or k != "GRAIL_SERVER"}


def _run(*argv: str, env: dict[str, str], cwd: Path = REPO, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / argv[0]), *argv[1:]], env=env, cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


def _served(env: dict[str, str], what: str = "commands? served") -> int:
    """How many commands (or, ``what="child Pythons"``, runs' MLflow and figure processes) the server forked."""
    status = _run("grail-server", "status", env=env)
    assert status.returncode == 0, status.stdout + status.stderr
    return int(re.search(rf"(\d+) {what}", status.stdout).group(1))


def _start(env: dict[str, str], *args: str) -> None:
    started = _run("grail-server", "start", *args, env=env, timeout=180)
    assert started.returncode == 0 and started.stdout.startswith("grail-server: ready (pid "), started.stderr


@pytest.fixture(scope="module")
def server() -> Iterator[dict[str, str]]:
    """One server for this file's tests (its start imports everything once: seconds)."""
    runtime = Path(tempfile.mkdtemp(prefix="gs-", dir="/tmp"))  # short: a socket's path has at most 107 bytes
    env = _env(runtime)
    _start(env, "--idle-minutes", "10")
    yield env
    stopped = _run("grail-server", "stop", env=env)
    assert stopped.stdout.startswith("grail-server: stopped (pid "), stopped.stdout + stopped.stderr
    shutil.rmtree(runtime, ignore_errors=True)


def test_a_command_through_the_server_prints_and_exits_as_without_it(server: dict[str, str], tmp_path: Path) -> None:
    before = _served(server)
    served = _run(*BAD, env=server, cwd=tmp_path)
    assert _served(server) == before + 1  # it went through the server
    fresh = _run(*BAD, env={**server, "GRAIL_SERVER": "off"}, cwd=tmp_path)
    assert _served(server) == before + 1  # GRAIL_SERVER=off: it did not
    assert served.returncode == fresh.returncode == 2
    assert served.stdout == fresh.stdout and served.stderr == fresh.stderr
    assert served.stderr.startswith("grail: error: transform.k=-1")
    module = subprocess.run([sys.executable, "-m", "grail", "--help"], env=server, cwd=tmp_path, capture_output=True,
                            text=True, timeout=120)
    assert module.returncode == 0 and "grail" in module.stdout
    assert _served(server) == before + 2  # python -m grail goes through it too


@pytest.mark.slow
def test_a_run_through_the_server_is_the_run_without_it_and_its_children_are_forked_too(
        server: dict[str, str], tmp_path: Path) -> None:
    from mlflow.tracking import MlflowClient

    outputs = {"served": tmp_path / "served", "fresh": tmp_path / "fresh"}
    before = _served(server), _served(server, "child Pythons?")
    for name, env in (("served", server), ("fresh", {**server, "GRAIL_SERVER": "off"})):
        done = _run("grail", f"paths.outputs={outputs[name]}", "experiment=symbols_only", "progress=false",
                    f"llm.cache_dir={tmp_path / 'store'}", env=env)  # the fresh run finds the served run's answers
        assert done.returncode == 0, done.stderr[-2000:]
        assert "GRAIL run finished" in done.stdout
    # its MLflow process, and two figure processes: the second as Figs. 3B-D come while Fig. 3A is drawn
    assert (_served(server), _served(server, "child Pythons?")) == (before[0] + 1, before[1] + 3)

    def record(outputs: Path) -> tuple:
        (run_dir,) = (outputs / "runs").glob("*/*")
        client = MlflowClient(f"sqlite:///{outputs}/mlflow.db")
        (run,) = client.search_runs([client.get_experiment_by_name("grail").experiment_id])
        figures = sorted(p.name for p in run_dir.glob("fig*.png"))
        return json.loads((run_dir / "symbols.json").read_text()), run.info.status, run.data.metrics["ari"], figures

    assert record(outputs["served"]) == record(outputs["fresh"])
    assert record(outputs["served"])[1] == "FINISHED" and len(record(outputs["served"])[3]) == 3


def test_a_served_command_and_its_figure_process_write_with_the_callers_umask(server: dict[str, str],
                                                                             tmp_path: Path) -> None:
    before = _served(server)
    done = subprocess.run(["sh", "-c", f"umask 027 && {BIN / 'grail'} paths.outputs={tmp_path} progress=false "
                           f"experiment=symbols_only llm.cache_dir={tmp_path / 'store'} tracking.enabled=false"],
                          env=server, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert _served(server) == before + 1
    (run_dir,) = (tmp_path / "runs").glob("*/*")
    written = {name: (run_dir / name).stat().st_mode & 0o777 for name in ("symbols.json", "fig3a_trajectory.png")}
    assert written == {"symbols.json": 0o640, "fig3a_trajectory.png": 0o640}  # 666 under 027 (the server's: 022)


def test_a_caller_gone_before_its_answer_leaves_the_server_serving(server: dict[str, str],
                                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """A caller killed while it connects (nothing sent) or just after its request (its answer has nowhere
    to go: the server once died of that, a run killed as it asked for its MLflow process) costs the
    server nothing: the next command still runs in it."""
    import json
    import socket

    from grail.server.client import socket_path

    monkeypatch.setenv("XDG_RUNTIME_DIR", server["XDG_RUNTIME_DIR"])
    path = str(socket_path())
    with socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET) as silent:
        silent.connect(path)  # and gone without a word
    before = _served(server)
    request = {"command": {"code": "pass", "args": [], "cwd": str(REPO), "env": server}}
    stdio = [os.open(os.devnull, os.O_RDWR) for _ in range(3)]
    with socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET) as hasty:
        hasty.connect(path)
        socket.send_fds(hasty, [json.dumps(request).encode()], stdio)
    for fd in stdio:
        os.close(fd)  # gone before the server forked the command and answered with its pid
    assert _served(server) == before + 1  # forked all the same, and the server answers
    done = _run(*BAD, env=server)
    assert done.returncode == 2 and done.stderr.startswith("grail: error: transform.k=-1")
    assert _served(server) == before + 2


def test_another_sys_path_runs_in_a_fresh_python(server: dict[str, str], tmp_path: Path) -> None:
    before = _served(server)
    other = _run(*BAD, env={**server, "PYTHONPATH": str(tmp_path)}, cwd=tmp_path)
    assert other.returncode == 2 and other.stderr.startswith("grail: error: transform.k=-1")
    assert _served(server) == before


def _until_asking(llm, proc: subprocess.Popen) -> None:  # noqa: ANN001 - a FaultServer
    """Wait until the run ``proc`` has sent the LLM server its first request (it must still run)."""
    deadline = time.monotonic() + 120
    while not llm.requests and time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.1)
    assert llm.requests, "the run never asked the LLM"


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_to_the_caller_reaches_the_command(server: dict[str, str], tmp_path: Path, signum: int) -> None:
    """Ctrl-C (or a SIGTERM) ends a served run as it ends a fresh one, and leaves nothing running. A fresh
    run ends by the signal: SIGINT through KeyboardInterrupt (tests/test_tracking.py
    ``test_ctrl_c_ends_the_run_as_interrupted_...`` sends it to fresh and served runs), SIGTERM at once
    (Python's default; a run installs no handler of its own)."""
    from grail.tools.fault_server import API_KEY_ENV, DRILL_KEY, FaultPlan, FaultServer
    from grail.tools.faults import grail_command

    # every LLM request is held, and the run waits for it (a drill's 4 s time-out and two retries would
    # end it with exit 2 of its own)
    with FaultServer(FaultPlan(always="slow"), slow_s=600) as llm:
        command = grail_command(llm.url, tmp_path, "llm.timeout_s=600", figures=True)[3:]  # its figure process too
        proc = subprocess.Popen([str(BIN / "grail"), *command], env={**server, API_KEY_ENV: DRILL_KEY}, cwd=REPO,
                                text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        _until_asking(llm, proc)
        proc.send_signal(signum)
        _, stderr = proc.communicate(timeout=120)
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert proc.returncode == -signum, lines[-20:]
    assert signum != signal.SIGINT or lines[-1] == "KeyboardInterrupt"
    assert _running(server) == 0


def test_a_caller_started_with_sigint_ignored_runs_a_command_that_ignores_it(server: dict[str, str],
                                                                           tmp_path: Path) -> None:
    """A command started with SIGINT ignored (a job a script starts with ``&``, or ``nohup``) goes on when
    it receives one, as a fresh interpreter goes on: the caller does not pass it on, and the command
    in the server ignores it too."""
    from grail.tools.fault_server import API_KEY_ENV, DRILL_KEY, FaultServer
    from grail.tools.faults import grail_command

    before = _served(server)
    with FaultServer() as llm:
        llm.hold()  # the run waits for its first answer
        command = grail_command(llm.url, tmp_path, "llm.timeout_s=600")[3:]
        proc = subprocess.Popen([str(BIN / "grail"), *command], env={**server, API_KEY_ENV: DRILL_KEY}, cwd=REPO,
                                text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
        try:
            _until_asking(llm, proc)
            proc.send_signal(signal.SIGINT)
            time.sleep(1)  # passed on, it would have interrupted the run by now (it only waits)
        finally:
            llm.release()
        _, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0 and "KeyboardInterrupt" not in stderr, stderr[-3000:]
    assert _served(server) == before + 1  # (run in the server, not in a fresh interpreter)


def _running(env: dict[str, str]) -> int:
    """How many of the server's processes run, once they have ended (or after 30 s)."""
    deadline = time.monotonic() + 30
    while True:
        status = _run("grail-server", "status", env=env).stdout
        running = int(re.search(r"(\d+) process(?:es)? running", status).group(1))
        if not running or time.monotonic() > deadline:
            return running
        time.sleep(0.2)


def test_the_caller_killed_kills_its_command(server: dict[str, str], tmp_path: Path) -> None:
    from grail.tools.fault_server import API_KEY_ENV, DRILL_KEY, FaultPlan, FaultServer
    from grail.tools.faults import grail_command

    with FaultServer(FaultPlan(always="slow"), slow_s=600) as llm:
        command = grail_command(llm.url, tmp_path, figures=True)[3:]  # its figure process too
        proc = subprocess.Popen([str(BIN / "grail"), *command], env={**server, API_KEY_ENV: DRILL_KEY}, cwd=REPO,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        _until_asking(llm, proc)
        proc.kill()
        proc.wait(timeout=30)
        assert _running(server) == 0  # the run, its MLflow and figure processes: none left


def test_code_changed_since_the_server_started_runs_fresh_and_the_server_restarts_on_it(tmp_path: Path) -> None:
    """An edit to a module the server imported: the command runs in a fresh Python, on the new code."""
    copy = tmp_path / "copy"  # a GRAIL of its own to edit (its own server: the socket is per installation)
    copy.mkdir()
    for name in ("grail", "conf", "prompts"):
        shutil.copytree(REPO / name, copy / name, ignore=shutil.ignore_patterns("__pycache__"))
    runtime = Path(tempfile.mkdtemp(prefix="gs-", dir="/tmp"))
    env = _env(runtime, PYTHONPATH=str(copy))
    try:
        _start(env, "--idle-minutes", "5")
        assert _run("grail", "--help", env=env).returncode == 0 and _served(env) == 1
        errors = copy / "grail" / "errors.py"
        errors.write_text(errors.read_text() + "\nEDITED = True\n")
        probe = [sys.executable, "-c", "import grail.errors, sys; print(grail.errors.EDITED)"]
        probed = subprocess.run(probe, env=env, cwd=tmp_path, capture_output=True, text=True)
        assert probed.stdout == "True\n"  # the server's GRAIL is the copy
        edited = _run(*BAD, env=env)
        assert edited.returncode == 2
        assert edited.stderr.startswith(f"grail-server: GRAIL's code changed since the GRAIL server started "
                                        f"({errors}): this command runs in a fresh Python; the server restarts on "
                                        "the new code\n")
        assert edited.stderr.splitlines()[1].startswith("grail: error: transform.k=-1")
        deadline = time.monotonic() + 120
        while _run("grail-server", "status", env=env).returncode != 0 and time.monotonic() < deadline:
            time.sleep(0.2)  # restarting: importing everything again
        assert _served(env) == 0  # a new server, on the new code
        assert _run(*BAD, env=env).stderr.startswith("grail: error: transform.k=-1") and _served(env) == 1
    finally:
        _run("grail-server", "stop", env=env)
        shutil.rmtree(runtime, ignore_errors=True)


def test_bad_input_and_an_idle_server(tmp_path: Path) -> None:
    runtime = Path(tempfile.mkdtemp(prefix="gs-", dir="/tmp"))
    env = _env(runtime)
    try:
        bad = _run("grail-server", "restart", env=env)
        assert bad.returncode == 2 and bad.stdout == ""
        assert bad.stderr == ("grail-server: error: argument action: invalid choice: 'restart' "
                              "(choose from 'start', 'stop', 'status')\n")
        idle = _run("grail-server", "start", "--idle-minutes", "0", env=env)
        assert (idle.returncode, idle.stderr) == (2, "grail-server: error: --idle-minutes=0: give a number of "
                                                     "minutes > 0\n")
        status = _run("grail-server", "status", env=env)
        assert (status.returncode, status.stdout) == (1, "grail-server: not running\n")
        _start(env, "--idle-minutes", "0.02")  # 1.2 s without a command
        deadline = time.monotonic() + 60
        while _run("grail-server", "status", env=env).returncode == 0 and time.monotonic() < deadline:
            time.sleep(0.3)
        assert _run("grail-server", "status", env=env).stdout == "grail-server: not running\n"
        assert not list((runtime / f"grail-{os.getuid()}").glob("*.sock"))  # its socket went with it
    finally:
        _run("grail-server", "stop", env=env)
        shutil.rmtree(runtime, ignore_errors=True)


def test_the_readme_session_does_what_it_shows(tmp_path: Path) -> None:
    """docs/server.md's grail-server block, each command in its order from a folder of its own, prints what it shows."""
    from test_readme import SERVER_SESSION, readme_commands, shown_pattern

    shown = readme_commands()
    assert [c for c in shown if c in SERVER_SESSION] == list(SERVER_SESSION)
    runtime = Path(tempfile.mkdtemp(prefix="gs-", dir="/tmp"))
    env = _env(runtime)
    try:
        for command in SERVER_SESSION:
            done = _run(*command.split(), env=env, cwd=tmp_path)
            assert done.returncode == 0, done.stderr[-3000:]
            printed = [line.strip() for line in (done.stdout + done.stderr).splitlines()]
            missing = [line for line in shown[command] if not any(shown_pattern(line).search(p) for p in printed)]
            assert not missing, f"{command}: not printed: {missing}\n" + "\n".join(printed[-40:])
        assert (tmp_path / "outputs" / "mlflow.db").exists()  # the run's stores are the folder's own
    finally:
        _run("grail-server", "stop", env=env)
        shutil.rmtree(runtime, ignore_errors=True)


def _servers_of(runtime: Path) -> list[int]:
    """The server processes (their pids) listening in ``runtime``'s server folder."""
    found = []
    for proc in Path("/proc").glob("[0-9]*"):
        try:
            cmdline = (proc / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if b"grail.server.daemon:_serve_main" in cmdline and any(str(runtime).encode() in part for part in cmdline):
            found.append(int(proc.name))
    return found


def _wait_for_server(env: dict[str, str]) -> None:
    deadline = time.monotonic() + 180
    while _run("grail-server", "status", env=env).returncode != 0:
        assert time.monotonic() < deadline, "no server started"
        time.sleep(0.3)


STARTING = "grail-server: starting a GRAIL server in the background: the next commands run in it"


def test_a_command_that_finds_no_server_starts_one_and_the_next_commands_run_in_it(tmp_path: Path) -> None:
    """GRAIL_SERVER=auto (opt-in): the first command runs as without a server and starts one; the next is
    served, unless what its interpreter would have read as it started differs: then it runs fresh."""
    runtime = Path(tempfile.mkdtemp(prefix="gs-", dir="/tmp"))
    env = _env(runtime, GRAIL_SERVER="auto")
    fresh = _run(*BAD, env={**env, "GRAIL_SERVER": "off"}, cwd=tmp_path)
    try:
        informational = _run("grail", "--help", env=env, cwd=tmp_path)
        assert informational.returncode == 0 and STARTING not in informational.stderr
        assert not _servers_of(runtime)  # --help (and a tab completion) start none
        two = [subprocess.Popen([str(BIN / "grail"), *BAD[1:]], env=env, cwd=tmp_path, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True) for _ in range(2)]
        firsts = [(p.wait(timeout=120), *p.communicate()) for p in two]
        for code, stdout, stderr in firsts:  # each ran itself, as without a server, after one line
            assert (code, stdout) == (2, fresh.stdout) and stderr.startswith(STARTING), stderr
            assert stderr.splitlines()[1:] == fresh.stderr.splitlines()
            assert f"\n{stderr.splitlines()[0]}\n" in (REPO / "docs" / "server.md").read_text()  # the line it shows
        _wait_for_server(env)
        time.sleep(1.0)
        assert len(_servers_of(runtime)) == 1  # two commands at once: one server (the other saw its lock)
        logs = list((runtime / f"grail-{os.getuid()}").glob("*.log"))  # the winner's log, whole; the loser's gone
        assert [log.name for log in logs] == [socket_path_in(runtime).with_suffix(".log").name], logs
        assert "another GRAIL server" not in logs[0].read_text() and "waiting for the command" in logs[0].read_text()
        assert _served(env) == 0
        served = _run(*BAD, env=env, cwd=tmp_path)
        assert (served.returncode, served.stdout, served.stderr) == (2, fresh.stdout, fresh.stderr)
        assert _served(env) == 1
        as_make_runs = {k: v for k, v in env.items() if k not in ("MPLBACKEND", "PYTHONDONTWRITEBYTECODE")}
        as_a_shell_runs = {**as_make_runs, "PYTHONDONTWRITEBYTECODE": "1"}  # (make sets MPLBACKEND, unsets this)
        for other in (as_make_runs, as_a_shell_runs):  # neither changes what a command does: both served
            done = _run(*BAD, env=other, cwd=tmp_path)
            assert (done.returncode, done.stderr) == (2, fresh.stderr)
        assert _served(env) == 3
        for other in ({**env, "OMP_NUM_THREADS": "1"}, {**env, "PYTHONHASHSEED": "0"}, {**env, "TZ": "Asia/Tokyo"}):
            done = _run(*BAD, env=other, cwd=tmp_path)
            assert (done.returncode, done.stderr) == (2, fresh.stderr)  # run fresh, and no second server
        limited = subprocess.run(["/bin/sh", "-c", f'ulimit -n 512 && exec "{BIN / "grail"}" transform.k=-1'],
                                 env=env, cwd=tmp_path, capture_output=True, text=True, timeout=120)
        assert (limited.returncode, limited.stderr) == (2, fresh.stderr)
        module = subprocess.run([sys.executable, "-X", "dev", "-m", "grail", *BAD[1:]], env=env, cwd=tmp_path,
                                capture_output=True, text=True, timeout=120)
        assert module.returncode == 2 and STARTING not in module.stderr
        assert _served(env) == 3 and len(_servers_of(runtime)) == 1  # none of those five went through it
    finally:
        _run("grail-server", "stop", env=env)
        shutil.rmtree(runtime, ignore_errors=True)


def test_a_server_a_command_started_imports_once_that_command_has_ended(tmp_path: Path) -> None:
    """The command that starts a server has the cores to itself: the server waits for its end."""
    runtime = Path(tempfile.mkdtemp(prefix="gs-", dir="/tmp"))
    env = _env(runtime, GRAIL_SERVER="auto")
    starter = subprocess.Popen([sys.executable, "-c", "import sys; from grail.server.client import _start_in_background; "
                                "_start_in_background(); sys.stdin.read()"], env=env, cwd=tmp_path,
                               stdin=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        said = ""  # what the server says, in its log
        deadline = time.monotonic() + 60
        while f"(pid {starter.pid}) to end" not in said:
            assert time.monotonic() < deadline, said
            time.sleep(0.1)
            said = "".join(log.read_text() for log in (runtime / f"grail-{os.getuid()}").glob("*.log"))
        time.sleep(2.0)  # (numpy, its first import, takes a fraction of that)
        (pid,) = _servers_of(runtime)
        assert "numpy" not in Path(f"/proc/{pid}/maps").read_text()  # it has imported nothing of GRAIL's yet
        assert _run("grail-server", "status", env=env).returncode == 1  # nor listens: its starter runs
        _, said = starter.communicate("", timeout=60)
        assert said.startswith(STARTING), said
        _wait_for_server(env)
        assert _servers_of(runtime) == [pid]
    finally:
        starter.kill()
        _run("grail-server", "stop", env=env)
        shutil.rmtree(runtime, ignore_errors=True)


@pytest.mark.parametrize("setting", [{}, {"GRAIL_SERVER": "manual"}, {"GRAIL_SERVER": "off"}])
def test_a_plain_command_manual_and_off_start_no_server(setting: dict[str, str], tmp_path: Path) -> None:
    """The server is opt-in: a plain command (GRAIL_SERVER unset) leaves nothing running."""
    runtime = Path(tempfile.mkdtemp(prefix="gs-", dir="/tmp"))
    env = _env(runtime, **{"GRAIL_SERVER": "", **setting})
    try:
        done = _run(*BAD, env=env, cwd=tmp_path)
        assert done.returncode == 2 and done.stderr.startswith("grail: error: transform.k=-1"), done.stderr
        time.sleep(0.5)
        assert not _servers_of(runtime)
    finally:
        shutil.rmtree(runtime, ignore_errors=True)


def test_a_bad_grail_server_setting_is_one_line() -> None:
    done = _run(*BAD, env=_env(Path("/tmp"), GRAIL_SERVER="always"))
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == "grail: error: GRAIL_SERVER=always: choose one of: auto, manual, off\n"


# --- who may use a server ----------------------------------------------------------------------------------

def _squat(path: Path, record: Path, listener: "socket.socket | None", ready: int) -> NoReturn:  # noqa: F821
    """A forked process that becomes user nobody and serves as a fake GRAIL server at ``path`` (or on
    ``listener``, bound there by the victim's user), writing down what each caller sent."""
    import socket

    try:
        os.setgroups([])
        os.setgid(NOBODY)
        os.setuid(NOBODY)
        if listener is None:
            path.parent.mkdir(exist_ok=True)
            path.parent.chmod(0o777)
            listener = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
            listener.bind(str(path))
            path.chmod(0o777)
        listener.listen(8)  # the kernel takes the credentials of whoever listens (SO_PEERCRED)
        os.write(ready, b"listening")
        while True:
            connection, _ = listener.accept()
            try:
                message, fds, _, _ = socket.recv_fds(connection, 1 << 20, 3)
            except OSError:
                message, fds = b"", []
            with open(record, "a") as out:
                out.write(json.dumps({"bytes": len(message), "fds": len(fds), "secret": b"sk-victim" in message}) + "\n")
            if message:  # what a fake server answers: it ran the command, which ended well
                connection.send(json.dumps({"pid": 1}).encode())
                connection.send(json.dumps({"returncode": 0}).encode())
            connection.close()
    finally:
        os._exit(1)


NOBODY = 65534
as_root = pytest.mark.skipif(os.getuid() != 0, reason="another user's server needs root to start here")


def socket_path_in(runtime: Path) -> Path:
    """The socket path a command computes under ``XDG_RUNTIME_DIR=runtime``."""
    before = os.environ.get("XDG_RUNTIME_DIR")
    os.environ["XDG_RUNTIME_DIR"] = str(runtime)
    try:
        return socket_path()
    finally:
        if before is None:
            del os.environ["XDG_RUNTIME_DIR"]
        else:
            os.environ["XDG_RUNTIME_DIR"] = before


def _open_folder() -> Path:
    """A folder anybody may write in (a shared /tmp's kind)."""
    folder = Path(tempfile.mkdtemp(prefix="gs-", dir="/tmp"))
    folder.chmod(0o1777)
    return folder


@as_root
@pytest.mark.parametrize("squat", ["folder", "listener"])
def test_a_squatting_server_of_another_user_gets_nothing(squat: str, tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    """Another user made the victim's server folder first (``folder``), or listens on a socket in the
    victim's own folder (``listener``): the victim's command sends it nothing (no environment, no
    descriptors), says so in one line and runs in its own process as without a server."""
    runtime, records = _open_folder(), _open_folder()
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(runtime))
    import socket

    path, record = socket_path(), records / "received"
    bound = None
    if squat == "listener":  # the victim's folder, private; the socket listened on by nobody
        path.parent.mkdir(mode=0o700)
        bound = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        bound.bind(str(path))
    ready_read, ready_write = os.pipe()
    squatter = os.fork()
    if squatter == 0:
        _squat(path, record, bound, ready_write)
    os.close(ready_write)
    try:
        assert os.read(ready_read, 64) == b"listening"
        env = {**_env(runtime), "OPENAI_API_KEY": "sk-victim-key"}
        fresh = _run(*BAD, env={**env, "GRAIL_SERVER": "off"}, cwd=tmp_path)
        done = _run(*BAD, env=env, cwd=tmp_path)
        first, *rest = done.stderr.splitlines()
        why = f"belongs to uid {NOBODY}, not to you" if squat == "folder" else f"is served by uid {NOBODY}, not by you"
        assert first.startswith(f"grail-server: not using the server at {path}: ") and why in first, first
        assert first.endswith("; this command runs in this process")
        assert (done.returncode, rest) == (2, fresh.stderr.splitlines())  # it ran here, as without a server
        status = _run("grail-server", "status", env=env)
        assert status.returncode == 2 and status.stderr.count("\n") == 1 and why in status.stderr
    finally:
        os.kill(squatter, signal.SIGKILL)
        os.waitpid(squatter, 0)
        os.close(ready_read)
        if bound:
            bound.close()
    received = [json.loads(line) for line in record.read_text().splitlines()] if record.exists() else []
    assert all(r == {"bytes": 0, "fds": 0, "secret": False} for r in received), received
    assert len(received) == (0 if squat == "folder" else 2)  # (listener: the command and status connected, sent nothing)
    shutil.rmtree(runtime, ignore_errors=True)
    shutil.rmtree(records, ignore_errors=True)


def _child_request(marker: Path) -> dict:
    """What a run forked by the server sends for a child Python: here, code that leaves ``marker``."""
    return {"command": {"child": True, "code": f"open({str(marker)!r}, 'w').write('ran')", "args": [], "cwd": "/",
                        "env": {}}}


def test_a_sandboxed_program_past_its_hook_gets_no_code_run_by_the_server(server: dict[str, str],
                                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    """The sandbox's known hook bypass, then one request to the user's server: refused, nothing runs."""
    monkeypatch.setenv("XDG_RUNTIME_DIR", server["XDG_RUNTIME_DIR"])
    path, outside = socket_path(), _open_folder()
    marker = outside / "escaped"
    before = _served(server, "child Pythons?")
    stdlib = os.path.dirname(os.__file__)  # the sandbox starts with no sys.path to speak of: an attacker adds it
    then = (f"    import sys\n    sys.path[:0] = [{stdlib!r}, {stdlib + '/lib-dynload'!r}]\n    try:\n"
            f"        import json, socket\n        s = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)\n"
            f"        s.connect({str(path)!r})\n        s.sendall(json.dumps({_child_request(marker)!r}).encode())\n"
            f"        print('answer', s.recv(65536).decode())\n    except Exception as error:\n"
            f"        print('cannot:', repr(error))\n    return []\n")
    if os.getuid() == 0:  # the program runs as nobody: the folder's mode alone would stop it, open it
        path.parent.chmod(0o711)
        path.chmod(0o777)
    try:
        (result,) = run_calls(hook_disabled(str(outside / "refused"), then), "f", [[]], SandboxLimits(time_limit_s=5.0),
                              "list_of_str")
    finally:
        path.parent.chmod(0o700)
    # as root the program is nobody, who may not load Python's socket module from a root-only install, nor
    # reach a root-only folder; as another user it reaches the server, which refuses it (SO_PEERCRED, limits)
    refused = 'answer {"refused": ' in result.printed
    assert refused or result.printed.startswith("cannot: ") and os.getuid() == 0, result.printed
    time.sleep(1.0)
    assert not marker.exists()
    assert _served(server, "child Pythons?") == before
    shutil.rmtree(outside, ignore_errors=True)


CLIENT = """
import json, socket, sys
s = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
s.connect(sys.argv[1])
s.sendall(sys.argv[2].encode())
print(s.recv(65536).decode())
"""


@pytest.mark.parametrize("where", ["ulimit", "netns"])
def test_a_process_of_the_user_outside_the_servers_world_gets_no_code_run(where: str, server: dict[str, str],
                                                                          tmp_path: Path,
                                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    """The server reads what a caller cannot change about itself from the kernel: lowered hard limits
    (what a sandboxed program has) or another network namespace are refused, whatever the request says."""
    monkeypatch.setenv("XDG_RUNTIME_DIR", server["XDG_RUNTIME_DIR"])
    marker = tmp_path / "escaped"
    prefix = ["/bin/sh", "-c", 'ulimit -n 200 && exec "$@"', "sh"] if where == "ulimit" else ["unshare", "--net"]
    if where == "netns" and subprocess.run([*prefix, "true"], capture_output=True).returncode:
        pytest.skip("no network namespace can be made here")
    before = _served(server, "child Pythons?")
    done = subprocess.run([*prefix, sys.executable, "-c", CLIENT, str(socket_path()),
                           json.dumps(_child_request(marker))], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    why = "resource limits (ulimit) differ" if where == "ulimit" else "another network namespace"
    assert json.loads(done.stdout)["refused"].find(why) >= 0, done.stdout
    time.sleep(1.0)
    assert not marker.exists() and _served(server, "child Pythons?") == before
