"""``make bench`` section ``fresh_test``: issue 14's last row, ``make test`` from a fresh clone.

CI runs ``make test`` in a clean clone of main, so this does the same: ``git clone`` of this
checkout's HEAD (committed work only) into a temporary folder, then, there, the install (venv,
the test extras, Debian's chromium and redis-server if missing) and the tests, timed apart. The
machine's package caches are used as they are, as CI finds them. Not in the default sections: it
takes minutes and keeps both cores busy.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
TARGET_S = 600.0  # issue 14: a fresh clone's make test within 10 minutes on the idle 2-core machine
LOG = REPO / "outputs" / "bench" / "fresh_test.log"  # the clone's whole pytest output, kept after the clone is gone
# An outer make's and venv's variables would steer the clone's make (MAKEFLAGS) or its Python.
DROPPED = ("MAKEFLAGS", "MAKELEVEL", "MFLAGS", "VIRTUAL_ENV", "PYTHONPATH", "PYTEST_ADDOPTS")


def _timed_make(clone: Path, *targets: str) -> tuple[float, subprocess.CompletedProcess]:
    env = {k: v for k, v in os.environ.items() if k not in DROPPED}
    start = time.perf_counter()
    done = subprocess.run(["make", *targets, f"PYTHON={sys._base_executable}"], cwd=clone, env=env,
                          capture_output=True, text=True, check=False)
    return time.perf_counter() - start, done


def fresh_test_bench(symbols_json: Path, tmp: Path) -> None:
    """Clone, install, test; print the three times and pytest's closing line."""
    with tempfile.TemporaryDirectory(prefix="grail-fresh-") as folder:
        clone = Path(folder) / "grail"
        subprocess.run(["git", "clone", "--quiet", str(REPO), str(clone)], check=True)
        head = subprocess.run(["git", "log", "-1", "--format=%h %s"], cwd=clone, capture_output=True, text=True,
                              check=True).stdout.strip()
        install_s, install = _timed_make(clone, ".venv/.installed-test", "chromium", "redis")
        if install.returncode != 0:
            raise SystemExit(f"bench fresh_test: the install failed:\n{install.stdout[-2000:]}{install.stderr[-3000:]}")
        tests_s, tests = _timed_make(clone, "test")
    LOG.parent.mkdir(parents=True, exist_ok=True)
    LOG.write_text(tests.stdout + tests.stderr)  # a failure's traceback, readable once the clone is gone
    lines = tests.stdout.splitlines()
    summary = [line.strip("= ") for line in lines if re.search(r"\d+ (passed|failed)", line)]
    slowest = [line for line in lines if re.match(r"[\d.]+s (call|setup|teardown) ", line)]
    failed = [line for line in lines if line.startswith(("FAILED ", "ERROR "))]
    total = install_s + tests_s
    print(f"\nFresh clone `make test` ({head[:60]}), {os.cpu_count()} cores, this machine's package caches")
    print(f"  {'install (venv, uv, test extras, chromium, redis-server) [s]':<62}{install_s:>8.0f}")
    print(f"  {'tests (pytest, as make test runs it) [s]':<62}{tests_s:>8.0f}   {summary[-1] if summary else 'no pytest summary'}")
    print(f"  {'= make test from nothing [s]':<62}{total:>8.0f}   target <= {TARGET_S:.0f} s: "
          f"{'met' if total <= TARGET_S else 'MISSED'}{'' if tests.returncode == 0 else '; make test FAILED'}")
    for line in failed:
        print(f"  {line}")
    print(f"  the whole output of its make test: {LOG}")
    if slowest:  # PYTEST_ARGS=--durations=N in the environment reaches the clone's make test
        print("  slowest tests:\n" + "\n".join(f"    {line}" for line in slowest))
