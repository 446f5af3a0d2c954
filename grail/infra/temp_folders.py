"""Temporary folders that name their owning process, so a later start can remove those of a killed one.

A process killed with SIGKILL cannot remove its own temporary folders (Fast Downward's
``grail-fd-*``, the sandbox's ``grail-sandbox-*``). Each folder is named
``<prefix><pid>-<random>``; :func:`remove_stale` removes the folders of a prefix whose process
no longer exists, once per process and prefix. A folder whose pid belongs to a live process is
kept, even if that process is not GRAIL (pid reuse): a leak is better than removing a live run's
files. Processes in another pid namespace sharing the same /tmp look dead; do not share /tmp
between containers that run GRAIL.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import threading
from pathlib import Path

_cleaned: set[str] = set()
_lock = threading.Lock()


def make(prefix: str) -> Path:
    """A new folder ``<tmp>/<prefix><pid>-<random>``; stale ones of the same prefix are removed first."""
    remove_stale(prefix)
    return Path(tempfile.mkdtemp(prefix=f"{prefix}{os.getpid()}-"))


def remove_stale(prefix: str, folder: Path | None = None, force: bool = False) -> list[Path]:
    """Remove ``prefix<pid>-*`` folders in ``folder`` (default the temp folder) whose process is dead.

    Runs once per process and prefix unless ``force``. Returns the folders removed.
    """
    with _lock:
        if prefix in _cleaned and not force:
            return []
        _cleaned.add(prefix)
    removed = []
    root = Path(folder or tempfile.gettempdir())
    try:
        entries = list(root.glob(f"{prefix}*"))
    except OSError:
        return []
    for entry in entries:
        pid_text = entry.name[len(prefix):].split("-", 1)[0]
        if not pid_text.isdigit() or int(pid_text) == os.getpid() or not entry.is_dir() or entry.is_symlink():
            continue
        if _alive(int(pid_text)):
            continue
        shutil.rmtree(entry, ignore_errors=True)
        if not entry.exists():
            removed.append(entry)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # it exists, under another user
    return True
