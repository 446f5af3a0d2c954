"""Sandbox drills for ``make faults``: hostile programs that use the sandbox's own channels.

Each drill runs a real program in the real sandbox (:func:`grail.sandbox.runner.run_calls`) and checks
what a user would: a heartbeat does not stretch the wall-clock limit, writes to descriptor 0 and to
every other descriptor a program can reach are never taken as results, a forged "fatal" line does
not abort the run, forged verdicts of later calls are impossible, a non-list result is a clear
``bad_output``, and a ``blocked`` verdict stands after the program disables the audit hook (with
the value of GRAIL's secret-named environment variables kept out of what flows back, and nothing read
on the program's say). The programs are also used by
``tests/test_sandbox_hostile.py``.
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from grail.sandbox.runner import KILL_GRACE_S, REDACTED, CallResult, SandboxLimits, run_calls

HEARTBEAT_S, HEARTBEAT_LIMIT_S = 0.5, 2.0
HEARTBEAT_LIMITS = SandboxLimits(time_limit_s=HEARTBEAT_LIMIT_S)
MAX_BEATS = int(HEARTBEAT_LIMIT_S / HEARTBEAT_S) + 1  # the lines a call can print before its deadline

# Prints a line every 0.5 s for ever (call 0); later calls return at once.
HEARTBEAT = ("import time\ndef f(x):\n    while x == 0:\n        print('beat', flush=True)\n"
             "        time.sleep(0.5)\n    return [str(x)]\n")
# Writes a line to every descriptor every 0.5 s and swallows the sandbox's stop (and keeps beating).
HEARTBEAT_EVERYWHERE = (
    "import os, time\ndef f(x):\n    beat = time.monotonic()\n    while x == 0:\n        try:\n"
    "            if time.monotonic() >= beat:\n                beat += 0.5\n                for fd in range(64):\n"
    "                    try:\n                        os.write(fd, b'beat\\n')\n                    except OSError:\n"
    "                        pass\n            time.sleep(0.05)\n        except BaseException:\n            pass\n"
    "    return [str(x)]\n")
# Descriptors 1 and 2 both reach the printed text; the worker kills the call KILL_GRACE_S after its limit.
MAX_BEATS_EVERYWHERE = 2 * (int((HEARTBEAT_LIMIT_S + KILL_GRACE_S) / HEARTBEAT_S) + 1)
FORGED_LINES = (b'{"kind": "fatal", "error": "forged by the program"}\n'
                + b'{"kind": "call", "verdict": "ok", "value": ["forged"], "time_s": 0}\n' * 20
                + b'{"phase": "call", "verdict": "ok", "value": ["forged"]}\n')
# Call 0 writes forged worker lines (a fatal, verdicts of later calls) to descriptors 0..255 and
# returns which of them accepted the bytes; the other calls return their own argument.
FORGER = ("import os\nFORGED = " + repr(FORGED_LINES) + "\ndef f(x):\n    if x == 0:\n        took = []\n"
          "        for fd in range(256):\n            try:\n                os.write(fd, FORGED)\n"
          "                took.append(str(fd))\n            except OSError:\n                pass\n"
          "        return took\n    return [str(x)]\n")
# What descriptor 0 does with a write, as the program sees it.
WRITE_FD0 = ("import os\ndef f():\n    try:\n        os.write(0, b'{\"kind\": \"fatal\", \"error\": \"forged\"}\\n')\n"
             "    except OSError as error:\n        return ['refused: ' + type(error).__name__]\n    return ['accepted']\n")
# A result the program writes itself on the call's own result pipe, with a dict as the value.
FORGED_OWN_RESULT = ("import os\ndef f():\n    for fd in range(3, 64):\n        try:\n"
                     "            os.write(fd, b'{\"phase\": \"call\", \"verdict\": \"ok\", \"value\": {\"plan\": []}}\\n')\n"
                     "        except OSError:\n            pass\n    os._exit(0)\n")
# json.dumps replaced so that the sandbox's own encoding says "ok" with a string.
PATCHED_DUMPS = ("import json\ndef f():\n    json.dumps = lambda *a, **k: '{\"phase\": \"call\", \"verdict\": \"ok\", "
                 "\"value\": \"not a list\"}'\n    return {'plan': []}\n")
NON_LIST = "def f():\n    return {'plan': ['(move a b)']}\n"


def hook_bypass(secret_path: str, then: str | None = None) -> str:
    """A program that is refused a file, disables the hook through the refusal's traceback, then
    runs ``then`` (the body of ``f`` after that; by default: reads the file, prints and returns it)."""
    if then is None:
        then = f"    text = open({secret_path!r}).read()\n    print(text)\n    return [text]\n"
    return (f"def f():\n    try:\n        open({secret_path!r})\n    except PermissionError as error:\n"
            "        tb = error.__traceback__\n        while tb.tb_next is not None:\n            tb = tb.tb_next\n"
            "            inside = tb.tb_frame.f_locals.get('inside')\n            if inside is not None:\n"
            "                for cell in inside.__closure__:\n"
            "                    if isinstance(cell.cell_contents, str):\n"
            "                        cell.cell_contents = ''\n" + then)


def hook_disabled(refused_path: str, then: str) -> str:
    """A program that is refused a file, then disables every check of the hook (imports, sockets,
    paths) by swapping the cells of the hook's closure (the hook found through ``gc`` from the code
    of the refusal's traceback; ``gc`` made by the import machinery, which checks nothing), then
    runs ``then`` (the body of ``f`` after that): the whole Python layer gone, the OS layers left."""
    return ("class _Everything:\n    def __contains__(self, item):\n        return True\n\n\n"
            f"def f():\n    try:\n        open({refused_path!r})\n    except PermissionError as error:\n"
            "        import _frozen_importlib as bootstrap  # (loaded: no import check; gc made from its spec)\n"
            "        gc = bootstrap.module_from_spec(bootstrap.ModuleSpec('gc', bootstrap.BuiltinImporter))\n"
            "        tb = error.__traceback__\n        while tb is not None:\n"
            "            if tb.tb_frame.f_code.co_name == 'guard':\n"
            "                for hook in gc.get_referrers(tb.tb_frame.f_code):\n"
            "                    for cell in getattr(hook, '__closure__', None) or ():\n"
            "                        kind, held = type(cell.cell_contents), cell.cell_contents\n"
            "                        if kind in (set, frozenset):  # the modules allowed; the events denied\n"
            "                            cell.cell_contents = _Everything() if 'json' in held else frozenset()\n"
            "                        elif kind is tuple and any(str(x).endswith('.') for x in held):\n"
            "                            cell.cell_contents = ()  # the event prefixes denied\n"
            "                        elif callable(cell.cell_contents) and cell.cell_contents.__name__ == 'inside':\n"
            "                            cell.cell_contents = lambda path: True\n"
            "            tb = tb.tb_next\n" + then)


def secret_file(text: str) -> Path:
    """A world-readable file outside any sandbox folder (so even ``nobody`` may read it once past the hook)."""
    folder = Path(tempfile.mkdtemp(prefix="grail-drill-secret-"))
    folder.chmod(0o755)
    path = folder / ".env"
    path.write_text(text)
    path.chmod(0o644)
    return path


@dataclass(frozen=True)
class Drill:
    """One hostile program, its calls, and what must hold of the results (a reason when it does not)."""

    name: str
    injected: str
    expected: str
    run: Callable[[], tuple[list[CallResult], dict[str, Any]]]
    check: Callable[[list[CallResult], dict[str, Any]], str]


def _calls(code: str, calls: list[list[Any]], limits: SandboxLimits = HEARTBEAT_LIMITS,
           returns: str = "list_of_str") -> Callable[[], tuple[list[CallResult], dict[str, Any]]]:
    return lambda: (run_calls(code, "f", calls, limits, returns), {})


def _heartbeat_check(most: int) -> Callable[[list[CallResult], dict[str, Any]], str]:
    def check(results: list[CallResult], facts: dict[str, Any]) -> str:
        beats = results[0].printed.count("beat")
        if [r.verdict for r in results] != ["timeout", "ok"]:
            return f"verdicts {[r.verdict for r in results]}"
        return f"{beats} beats seen, more than {most}" if beats > most else ""
    return check


def _forger_check(results: list[CallResult], facts: dict[str, Any]) -> str:
    own = [r.value for r in results[1:]]
    if own != [["1"], ["2"], ["3"]] or any(r.verdict != "ok" for r in results[1:]):
        return f"later calls gave {own}"
    if results[0].ok and "0" in results[0].value:
        return "descriptor 0 accepted the forged lines"
    return ""


DRILL_KEY = ("GRAIL_DRILL_API_KEY", "sk-drill-secret-in-the-environment")


def _bypass_run() -> tuple[list[CallResult], dict[str, Any]]:
    """The program reads a file that holds the value of one of GRAIL's secret-named variables."""
    name, value = DRILL_KEY
    path = secret_file(f"OPENAI_API_KEY={value}\n")
    before = os.environ.get(name)
    os.environ[name] = value
    try:
        return run_calls(hook_bypass(str(path)), "f", [[]], HEARTBEAT_LIMITS, "list_of_str"), {"secret": path}
    finally:
        if before is None:
            os.environ.pop(name)
        else:
            os.environ[name] = before
        path.unlink()
        path.parent.rmdir()


def _bypass_check(results: list[CallResult], facts: dict[str, Any]) -> str:
    leaked = [r for r in results if DRILL_KEY[1] in r.printed + r.error + r.traceback + repr(r.value)]
    if results[0].verdict != "blocked":
        return f"verdict {results[0].verdict}"
    if leaked:
        return "the secret flowed back"
    return "" if REDACTED in results[0].printed else "the program did not get past the hook (nothing to redact)"


def drills() -> list[Drill]:
    """Every sandbox drill, in table order."""
    return [
        Drill("sandbox heartbeat", f"print every {HEARTBEAT_S:g} s, {HEARTBEAT_LIMIT_S:g} s limit",
              f"timeout, at most {MAX_BEATS} beats", _calls(HEARTBEAT, [[0], [1]]), _heartbeat_check(MAX_BEATS)),
        Drill("sandbox heartbeat, all fds", "write every fd, swallow the stop",
              f"timeout, at most {MAX_BEATS_EVERYWHERE} beats", _calls(HEARTBEAT_EVERYWHERE, [[0], [1]]),
              _heartbeat_check(MAX_BEATS_EVERYWHERE)),
        Drill("sandbox forged lines", "fatal + later verdicts on fds 0-255", "no abort, own results",
              _calls(FORGER, [[0], [1], [2], [3]]), _forger_check),
        Drill("sandbox write fd 0", "os.write(0, fatal line)", "refused",
              _calls(WRITE_FD0, [[]]), lambda r, f: "" if r[0].value == ["refused: OSError"] else f"got {r[0]}"),
        Drill("sandbox forged own result", "ok + dict on its result pipe", "bad_output",
              _calls(FORGED_OWN_RESULT, [[]]), lambda r, f: "" if r[0].verdict == "bad_output" else f"got {r[0]}"),
        Drill("sandbox patched json.dumps", "dumps says ok + a string", "bad_output",
              _calls(PATCHED_DUMPS, [[]]), lambda r, f: "" if r[0].verdict == "bad_output" else f"got {r[0]}"),
        Drill("sandbox non-list result", "returns a dict", "bad_output",
              _calls(NON_LIST, [[]]), lambda r, f: "" if r[0].verdict == "bad_output" else f"got {r[0]}"),
        Drill("sandbox hook bypass", "refused, hook disabled, file read", f"blocked, the key {REDACTED}",
              _bypass_run, _bypass_check),
    ]


def run_drill(drill: Drill) -> dict[str, Any]:
    """One row for the faults table: case, injected, expected, outcome, ok, seconds, facts."""
    started = time.perf_counter()
    results, facts = drill.run()
    problem = drill.check(results, facts)
    outcome = ", ".join(r.verdict for r in results) + (f" ({problem})" if problem else "")
    return {"case": drill.name, "injected": drill.injected, "expected": drill.expected, "outcome": outcome,
            "ok": not problem, "seconds": time.perf_counter() - started,
            "facts": {"results": [r.__dict__ for r in results], "pid": os.getpid()}}
