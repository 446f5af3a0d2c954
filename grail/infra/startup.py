"""The end of a process's start-up, for the garbage collector.

A GRAIL process (a run, its MLflow child, its figure child) starts with the collector off: its
imports (sklearn, pandas, mlflow, matplotlib) allocate hundreds of thousands of objects that live as
long as the process, and every full collection meanwhile would scan them all again (about 0.35 s of
CPU in a run's process, 0.75 s in an MLflow child). :func:`start_up_over` then freezes what exists
(``gc.freeze``: never scanned again) and turns the collector on for the work itself. The price: the
few cyclic leftovers of start-up (some MB) are never freed.
"""

from __future__ import annotations

import gc


def start_up_over() -> None:
    """Freeze what start-up allocated and collect garbage from now on (a no-op when the collector is on)."""
    if not gc.isenabled():
        gc.freeze()
        gc.enable()
