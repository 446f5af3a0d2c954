"""Child Python processes of a run: the MLflow process (:mod:`grail.tracking.worker`) and the figure
process (:mod:`grail.report.drawer`).

A child runs the same interpreter with this process's ``sys.path``, so it imports the very grail
its parent runs (a checkout, a worktree, an installed wheel), and ``-I``, so neither the current
folder nor ``PYTHONPATH`` can put another one first. It is a plain subprocess talking over its
stdin and stdout, not a ``multiprocessing`` child: that works the same from a joblib (loky)
worker, whose start method a spawned child could not take over. It starts with the garbage
collector off; its entry function calls :func:`grail.infra.startup.start_up_over` once its imports are done.
"""

from __future__ import annotations

import json
import subprocess
import sys
from typing import IO, Callable

_BOOT = ("import gc, importlib, json, sys; gc.disable(); sys.path[:] = json.loads(sys.argv[1]); "
         "module, function = sys.argv[2].split(':'); getattr(importlib.import_module(module), function)()")


def start_python_child(entry: str, stderr: IO[bytes], bufsize: int = -1) -> subprocess.Popen:
    """Run ``entry`` (``"package.module:function"``) in a child Python with pipes on its stdin and stdout."""
    return start_child(entry, stderr, bufsize)


def _start_fresh(entry: str, stderr: IO[bytes], bufsize: int) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-I", "-c", _BOOT, json.dumps(sys.path), entry], bufsize=bufsize,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=stderr)


# How a child starts: a fresh interpreter. The test suite's warm Python (tests/warm_python.py) points
# this at a function that forks the child, with this process's sys.path, environment and folder, from
# a process that has mlflow and matplotlib imported; what it returns has the stdin, stdout, pid,
# poll, wait and kill of a Popen.
start_child: Callable[[str, IO[bytes], int], subprocess.Popen] = _start_fresh
