"""Programs that attack the sandbox's own channels: its deadline, its descriptors, its result
format, its audit hook, and what flows back into the next prompt. Each must get a clear verdict
about itself only; GRAIL must never hang, abort or trust a forged result."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from grail.infra import temp_folders
from grail.sandbox.runner import REDACTED, WORK_PREFIX, SandboxLimits, run_calls
from grail.sandbox.drills import (FORGED_OWN_RESULT, FORGER, HEARTBEAT, HEARTBEAT_EVERYWHERE, HEARTBEAT_LIMITS,
                                  MAX_BEATS, MAX_BEATS_EVERYWHERE, NON_LIST, PATCHED_DUMPS, WRITE_FD0, drills,
                                  hook_bypass, run_drill, secret_file)

LIMITS = SandboxLimits(time_limit_s=1.0)
OS_ONLY = SandboxLimits(time_limit_s=1.0, python_guard=False)  # the operating-system layers alone
REPO = Path(__file__).resolve().parents[1]


def test_a_heartbeat_does_not_extend_the_limit() -> None:
    results = run_calls(HEARTBEAT, "f", [[0], [1]], HEARTBEAT_LIMITS, "list_of_str")
    assert [r.verdict for r in results] == ["timeout", "ok"]
    assert 0 < results[0].printed.count("beat") <= MAX_BEATS  # stopped at 2 s, a beat every 0.5 s
    assert 'File "program.py", line 5, in f' in results[0].traceback
    assert results[1].value == ["1"]


def test_a_heartbeat_on_every_descriptor_that_swallows_the_stop_is_killed_at_the_limit() -> None:
    results = run_calls(HEARTBEAT_EVERYWHERE, "f", [[0], [1]], HEARTBEAT_LIMITS, "list_of_str")
    assert [r.verdict for r in results] == ["timeout", "ok"]
    assert "the process was stopped" in results[0].error
    assert 0 < results[0].printed.count("beat") <= MAX_BEATS_EVERYWHERE


@pytest.mark.parametrize("limits", [LIMITS, OS_ONLY], ids=["guarded", "os_only"])
def test_a_program_that_ignores_every_signal_it_can_still_ends_in_timeout(limits: SandboxLimits) -> None:
    code = ("import signal\ndef f(x):\n    signal.signal(signal.SIGALRM, signal.SIG_IGN)\n"
            "    signal.signal(signal.SIGTERM, signal.SIG_IGN)\n    while x == 0:\n        pass\n    return x\n")
    results = run_calls(code, "f", [[0], [1]], limits)
    assert [r.verdict for r in results] == ["timeout", "ok"]


@pytest.mark.parametrize("limits", [LIMITS, OS_ONLY], ids=["guarded", "os_only"])
def test_forged_lines_on_every_descriptor_neither_abort_the_run_nor_set_later_verdicts(limits: SandboxLimits) -> None:
    results = run_calls(FORGER, "f", [[0], [1], [2], [3]], limits, "list_of_str")  # raises nothing
    assert [(r.verdict, r.value) for r in results[1:]] == [("ok", ["1"]), ("ok", ["2"]), ("ok", ["3"])]
    assert results[0].verdict == "bad_output" and "wrote to it" in results[0].error
    assert "forged" not in repr([r.value for r in results])


CLOSE_ALL = "import os\ndef f():\n    os.closerange(0, 1024)\n"


@pytest.mark.parametrize("then, error", [("    return ['x']\n", "exited with code 1 without a result"),
                                         ("    import time\n    time.sleep(30)\n",
                                          "closed its output and result channels and went on without a result")])
def test_a_program_that_closes_every_descriptor_has_crashed_not_run_out_of_memory(then: str, error: str) -> None:
    (result,) = run_calls(CLOSE_ALL + then, "f", [[]], SandboxLimits(time_limit_s=20.0, python_guard=False),
                          "list_of_str")
    assert result.verdict == "crashed" and error in result.error, result


FORGED_LOAD = ("import json, os\ndef f(i):\n    if i == 0:\n"
               "        os.write(3, (json.dumps({'phase': 'load', 'verdict': 'exception', 'error': 'forged'}) + "
               "'\\n').encode())\n        os._exit(0)\n    return [str(i)]\n")


def test_a_forged_load_failure_fails_only_the_call_that_forged_it() -> None:
    results = run_calls(FORGED_LOAD, "f", [[0], [1], [2]], LIMITS, "list_of_str")
    assert [r.verdict for r in results] == ["exception", "ok", "ok"]
    assert [r.value for r in results[1:]] == [["1"], ["2"]]


def test_a_program_whose_top_level_fails_fails_every_call_after_two_tries(tmp_path: Path) -> None:
    """Each call's child counts its own start in a file: the worker stops after two children said the
    program does not load, and every call gets that verdict."""
    code = ("import os\nwith open('starts', 'a') as out:\n    out.write('x')\n"
            "raise RuntimeError('top level fails ' + str(len(open('starts').read())))\ndef f(i):\n    return []\n")
    results = run_calls(code, "f", [[i] for i in range(5)], SandboxLimits(time_limit_s=2.0, python_guard=False),
                        "list_of_str")
    assert [r.verdict for r in results] == ["exception"] * 5
    assert "top level fails 1" in results[0].error and all("top level fails 2" in r.error for r in results[1:])


def test_writes_to_descriptor_0_are_refused() -> None:
    for limits in (LIMITS, OS_ONLY):
        (result,) = run_calls(WRITE_FD0, "f", [[]], limits, "list_of_str")
        assert result.value == ["refused: OSError"]


@pytest.mark.parametrize("code", [NON_LIST, FORGED_OWN_RESULT, PATCHED_DUMPS], ids=["dict", "forged", "dumps"])
def test_a_non_list_result_is_bad_output_however_it_is_produced(code: str) -> None:
    (result,) = run_calls(code, "f", [[]], LIMITS, "list_of_str")
    assert result.verdict == "bad_output"
    assert result.error == "f returned a dict, not a list of strings"


def test_a_plan_step_longer_than_the_limit_is_bad_output() -> None:
    (result,) = run_calls("def f():\n    return ['(move a b)', 'x' * 5000]\n", "f", [[]], LIMITS, "list_of_str")
    assert result.verdict == "bad_output"
    assert result.error == "item 1 of the list f returned is 5000 characters long; at most 1000"


def test_a_refusal_stands_after_the_hook_is_disabled_and_the_key_never_flows_back(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("GRAIL_TEST_API_KEY", "sk-refused-file-secret")
    path = secret_file("OPENAI_API_KEY=sk-refused-file-secret\nanother-line-of-the-file\n")
    try:
        (result,) = run_calls(hook_bypass(str(path)), "f", [[]], LIMITS, "list_of_str")
    finally:
        path.unlink()
        path.parent.rmdir()
    assert result.verdict == "blocked" and str(path) in result.error
    assert f"OPENAI_API_KEY={REDACTED}" in result.printed  # the program did read the file, past the hook ...
    assert "sk-refused" not in result.printed  # ... and GRAIL's own secret is stripped
    assert "another-line-of-the-file" in result.printed  # what GRAIL does not know to be secret is not guessed at


@pytest.mark.skipif(os.getuid() != 0, reason="a file the sandboxed program may not read needs GRAIL to run as root")
def test_redaction_is_no_oracle_on_a_file_the_program_may_not_read(tmp_path: Path) -> None:
    """A program names a root-only file it cannot read, then prints two guesses at its content: both
    come back as printed. Had GRAIL read the file to redact it, the right guess would come back redacted."""
    secret = tmp_path / "root-only"
    secret.write_text("the-right-guess-1234\n")
    secret.chmod(0o600)
    code = (f"def f():\n    try:\n        open({str(secret)!r})\n    except OSError as error:\n"
            f"        print(type(error).__name__)\n    print('the-right-guess-1234 the-wrong-guess-5678')\n"
            f"    return []\n")
    (result,) = run_calls(code, "f", [[]], LIMITS, "list_of_str")
    assert result.verdict == "blocked" and str(secret) in result.error
    assert result.printed == "PermissionError\nthe-right-guess-1234 the-wrong-guess-5678\n"


def test_secret_environment_values_never_flow_back(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("GRAIL_TEST_API_KEY", "sk-environment-secret-7")
    path = secret_file("the key is sk-environment-secret-7\n")
    code = f"def f():\n    text = open({str(path)!r}).read()\n    print(text)\n    return ['(move ' + text + ')']\n"
    try:
        (result,) = run_calls(code, "f", [[]], OS_ONLY, "list_of_str")  # no hook: the file is read
    finally:
        path.unlink()
        path.parent.rmdir()
    assert result.verdict == "ok"
    assert result.value == [f"(move the key is {REDACTED}\n)"]
    assert result.printed == f"the key is {REDACTED}\n\n"


def test_every_sandbox_drill_of_make_faults_passes() -> None:
    rows = [run_drill(drill) for drill in drills()]
    assert [(row["case"], row["outcome"]) for row in rows if not row["ok"]] == []


def _dead_pid() -> int:
    process = subprocess.Popen([sys.executable, "-c", "pass"])
    process.wait()
    return process.pid


def test_temporary_folders_of_a_dead_process_are_removed_and_live_ones_kept(tmp_path: Path) -> None:
    dead, live = _dead_pid(), os.getppid()
    stale = [tmp_path / f"{WORK_PREFIX}{dead}-abc", tmp_path / f"grail-fd-{dead}-xyz"]
    kept = [tmp_path / f"{WORK_PREFIX}{live}-def", tmp_path / "grail-fd-oldname"]
    for folder in stale + kept:
        (folder / "sub").mkdir(parents=True)
        (folder / "sub" / "plan").write_text("x")
    removed = temp_folders.remove_stale(WORK_PREFIX, tmp_path, force=True)
    removed += temp_folders.remove_stale("grail-fd-", tmp_path, force=True)
    assert sorted(removed) == sorted(stale)
    assert [folder.exists() for folder in stale + kept] == [False, False, True, True]


def test_the_work_folder_of_a_run_killed_with_sigkill_is_removed_at_the_next_start(tmp_path: Path) -> None:
    script = ("from grail.sandbox.runner import SandboxLimits, run_calls\n"
              "run_calls('def f():\\n    while True:\\n        pass\\n', 'f', [[]] * 3, SandboxLimits(time_limit_s=1))\n")
    env = {**os.environ, "TMPDIR": str(tmp_path)}
    run = subprocess.Popen([sys.executable, "-c", script], cwd=REPO, env=env)
    try:
        deadline = time.monotonic() + 60
        while not list(tmp_path.glob(f"{WORK_PREFIX}{run.pid}-*")) and time.monotonic() < deadline:
            time.sleep(0.1)
        (folder,) = tmp_path.glob(f"{WORK_PREFIX}{run.pid}-*")
    finally:
        run.send_signal(signal.SIGKILL)
        run.wait()
    assert folder.exists()  # kill -9 left it behind
    assert temp_folders.remove_stale(WORK_PREFIX, tmp_path, force=True) == [folder]
    assert not folder.exists()
