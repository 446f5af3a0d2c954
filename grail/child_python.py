"""Child Python processes of a run: the MLflow process (:mod:`grail.tracking_worker`) and the figure
process (:mod:`grail.report.drawer`).

A child runs the same interpreter with this process's ``sys.path``, so it imports the very grail
its parent runs (a checkout, a worktree, an installed wheel), and ``-I``, so neither the current
folder nor ``PYTHONPATH`` can put another one first. It is a plain subprocess talking over its
stdin and stdout, not a ``multiprocessing`` child: that works the same from a joblib (loky)
worker, whose start method a spawned child could not take over. It starts with the garbage
collector off; its entry function calls :func:`grail.startup.start_up_over` once its imports are done.
"""

from __future__ import annotations

import json
import subprocess
import sys
from typing import IO

_BOOT = ("import gc, importlib, json, sys; gc.disable(); sys.path[:] = json.loads(sys.argv[1]); "
         "module, function = sys.argv[2].split(':'); getattr(importlib.import_module(module), function)()")


def start_python_child(entry: str, stderr: IO[bytes], bufsize: int = -1) -> subprocess.Popen:
    """Run ``entry`` (``"package.module:function"``) in a child Python with pipes on its stdin and stdout."""
    return subprocess.Popen([sys.executable, "-I", "-c", _BOOT, json.dumps(sys.path), entry], bufsize=bufsize,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=stderr)
