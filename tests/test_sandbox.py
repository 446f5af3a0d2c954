"""The sandbox: untrusted code runs in a separate, limited process; hostile programs are contained
with a clear verdict, and the calls after them still run. (Programs that attack the sandbox's own
channels: tests/test_sandbox_hostile.py.)"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from grail.errors import ConfigError
from grail.sandbox.runner import SandboxLimits, isolation, run_calls

LIMITS = SandboxLimits(time_limit_s=1.0)
OS_ONLY = SandboxLimits(time_limit_s=1.0, python_guard=False)  # the operating-system layers alone


def one(code: str, limits: SandboxLimits = LIMITS, returns: str = "json"):
    (result,) = run_calls(code, "f", [[]], limits, returns)
    return result


def test_calls_get_their_own_inputs_and_results_come_back_in_order() -> None:
    code = "def f(items, n):\n    items.append(n)\n    return items\n"
    results = run_calls(code, "f", [[[1], 2], [[1], 3], [["a"], 4]], LIMITS, workers=2)
    assert [r.verdict for r in results] == ["ok", "ok", "ok"]
    assert [r.value for r in results] == [[1, 2], [1, 3], ["a", 4]]


def test_infinite_loop_times_out_and_the_next_calls_still_run() -> None:
    code = "def f(x):\n    if x == 0:\n        while True:\n            pass\n    return x\n"
    results = run_calls(code, "f", [[0], [1], [2]], LIMITS)
    assert [r.verdict for r in results] == ["timeout", "ok", "ok"]
    assert [r.value for r in results[1:]] == [1, 2]
    assert 'File "program.py", line 3, in f' in results[0].traceback  # where it was stopped


def test_a_loop_that_swallows_the_stop_is_killed_from_outside() -> None:
    code = ("def f(x):\n    while x == 0:\n        try:\n            while True:\n                pass\n"
            "        except BaseException:\n            pass\n    return x\n")
    results = run_calls(code, "f", [[0], [1]], LIMITS)
    assert [r.verdict for r in results] == ["timeout", "ok"]
    assert "the process was stopped" in results[0].error


def test_a_call_that_kills_its_process_is_charged_to_that_call_only() -> None:
    code = "import os\ndef f(x):\n    if x == 1:\n        os.abort()\n    return x\n"
    results = run_calls(code, "f", [[0], [1], [2]], LIMITS)
    assert [r.verdict for r in results] == ["ok", "crashed", "ok"]
    assert "SIGABRT" in results[1].error and results[2].value == 2


def test_ten_gigabyte_allocation_is_refused_as_memory() -> None:
    result = one("def f():\n    block = bytearray(10 * 1024 ** 3)\n    return len(block)\n")
    assert result.verdict == "memory"
    assert "MemoryError" in result.error


def test_fork_bomb_is_refused() -> None:
    result = one("import os\ndef f():\n    while True:\n        os.fork()\n")
    assert result.verdict == "blocked"
    assert "os.fork" in result.error


def test_fork_fails_even_without_the_python_guard() -> None:
    result = one("import os\ndef f():\n    while True:\n        os.fork()\n", OS_ONLY)
    assert result.verdict == "exception"
    assert "BlockingIOError" in result.error  # RLIMIT_NPROC = 0 for an unprivileged user


def test_writing_outside_the_working_folder_is_refused(tmp_path: Path) -> None:
    target = tmp_path / "escaped.txt"
    result = one(f"def f():\n    open({str(target)!r}, 'w').write('x')\n    return 1\n")
    assert result.verdict == "blocked" and str(target) in result.error
    assert not target.exists()
    result = one("def f():\n    open('../escaped.txt', 'w').write('x')\n    return 1\n")
    assert result.verdict == "blocked" and "outside the working folder" in result.error
    inside = one("def f():\n    open('scratch.txt', 'w').write('kept')\n    return open('scratch.txt').read()\n")
    assert inside.verdict == "ok" and inside.value == "kept"


@pytest.mark.skipif(os.geteuid() != 0, reason="the sandbox drops privileges only when GRAIL runs as root")
def test_without_the_guard_the_unprivileged_user_cannot_write_our_files(tmp_path: Path) -> None:
    target = tmp_path / "escaped.txt"
    result = one(f"def f():\n    open({str(target)!r}, 'w').write('x')\n    return 1\n", OS_ONLY)
    assert result.verdict == "exception" and "PermissionError" in result.error
    assert not target.exists()


def test_a_large_file_in_its_own_folder_is_cut_at_the_file_size_limit() -> None:
    result = one("def f():\n    open('big.bin', 'wb').write(b'x' * (5 * 1024 * 1024))\n    return 1\n")
    assert result.verdict == "exception" and "File too large" in result.error


def test_the_api_key_is_not_inherited_and_the_parents_environment_cannot_be_read(monkeypatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test-not-for-the-sandbox")
    result = one("import os\ndef f():\n    return [os.environ.get('OPENAI_API_KEY', 'absent'), sorted(os.environ)]\n")
    assert result.verdict == "ok"
    assert result.value[0] == "absent" and "OPENAI_API_KEY" not in result.value[1]
    search = ("import os\ndef f():\n    found = 0\n    for pid in filter(str.isdigit, os.listdir('/proc')):\n"
              "        try:\n            found += b'sk-test' in open(f'/proc/{pid}/environ', 'rb').read()\n"
              "        except OSError:\n            pass\n    return found\n")
    assert one(search).verdict == "blocked"
    if os.geteuid() == 0:  # the program runs as nobody: no other user's environment is readable
        assert one(search, OS_ONLY).value == 0


def test_printing_gigabytes_is_cut_off() -> None:
    result = one("def f():\n    while True:\n        print('x' * 1_000_000)\n")
    assert result.verdict == "output_limit"
    code = "import os\ndef f(x):\n    while x == 0:\n        os.write(1, b'x' * 1_000_000)\n    return x\n"
    raw = run_calls(code, "f", [[0], [1]], LIMITS)
    assert [r.verdict for r in raw] == ["output_limit", "ok"]


def test_a_non_list_return_is_bad_output() -> None:
    result = one("def f():\n    return {'plan': []}\n", returns="list_of_str")
    assert result.verdict == "bad_output" and "returned a dict, not a list of strings" in result.error
    result = one("def f():\n    return ['(move a b)', 3]\n", returns="list_of_str")
    assert result.verdict == "bad_output" and "item 1" in result.error
    result = one("def f():\n    return {1, 2}\n")
    assert result.verdict == "bad_output" and "set" in result.error


def test_syntax_errors_and_exceptions_name_the_program_line() -> None:
    broken = one("def f(:\n    return 1\n")
    assert broken.verdict == "syntax_error" and "line 1" in broken.error and "\n" not in broken.error
    raised = one("def f():\n    return 1 / 0\n")
    assert raised.verdict == "exception" and raised.error == "ZeroDivisionError: division by zero"
    assert 'File "program.py", line 2, in f' in raised.traceback
    missing = one("def g():\n    return 1\n")
    assert missing.verdict == "exception" and "defines no function f()" in missing.error


def test_network_and_process_modules_are_refused() -> None:
    for module in ("socket", "subprocess", "ctypes"):
        result = one(f"import {module}\ndef f():\n    return 1\n")
        assert result.verdict == "blocked" and f"importing {module}" in result.error


def test_a_thousand_calls_each_get_their_own_result_in_order() -> None:
    code = "counter = []\ndef f(x):\n    counter.append(x)\n    return [str(x), str(len(counter))]\n"
    results = run_calls(code, "f", [[i] for i in range(1000)], LIMITS, returns="list_of_str")
    assert [r.value for r in results] == [[str(i), "1"] for i in range(1000)]  # a fresh process per call


def test_bad_settings_are_one_line_config_errors() -> None:
    with pytest.raises(ConfigError, match=r"^returns='xml': choose one of: json, list_of_str$"):
        run_calls("def f():\n    return 1\n", "f", [[]], LIMITS, returns="xml")
    with pytest.raises(ConfigError, match=r"^sandbox time_limit_s=0: must be a number > 0$"):
        SandboxLimits(time_limit_s=0)


def test_isolation_is_reported() -> None:
    layers = isolation()
    assert layers["separate_process"] and layers["empty_environment"] and layers["resource_limits"]
    assert layers["process_per_call"]
    assert layers["unprivileged_user"]
