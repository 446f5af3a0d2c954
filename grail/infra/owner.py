"""Who owns a run folder (or a lease): host, pid and start time of a process, and whether it still runs.

Runs started at once must never write into one folder: a run claims its folder by writing an
owner file there before anything else, and refuses a folder whose owner file names a process
that still runs. A process killed with ``kill -9`` leaves its owner file behind; the file names
a process that is gone (a pid that no longer runs, or runs a newer process), so the folder is
free again. An owner on another host cannot be checked from here and counts as alive.
"""

from __future__ import annotations

import json
import os
import socket
from pathlib import Path

from grail.errors import ConfigError

OWNER_FILE = ".grail-owner.json"


def pid_alive(pid: int) -> bool:
    """Whether a process of this host with that pid runs (someone else's process counts as alive)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return _state(pid) not in ("Z", "X")  # a zombie has exited: only its exit status waits to be collected


def _stat_fields(pid: int) -> list[str] | None:
    """The fields of ``/proc/<pid>/stat`` after the name (from field 3 on), or None where unknown (not Linux, gone)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()  # the name in parentheses may hold spaces


def _state(pid: int) -> str | None:
    """The process's state letter (R, S, D, Z for a zombie...), or None where unknown."""
    fields = _stat_fields(pid)
    return fields[0] if fields else None  # field 3


def _start_ticks(pid: int) -> int | None:
    """The process's start time in clock ticks since boot, or None where unknown."""
    fields = _stat_fields(pid)
    return int(fields[19]) if fields else None  # field 22


def this_process() -> dict:
    """The owner record of the calling process."""
    return process_record(os.getpid())


def process_record(pid: int) -> dict:
    """The owner record of a process of this host (:func:`is_gone` tells when it has ended)."""
    return {"host": socket.gethostname(), "pid": pid, "started": _start_ticks(pid)}


def is_gone(record: dict) -> bool:
    """True when ``record`` names a process of this host that no longer runs (pid reuse included)."""
    if record.get("host") != socket.gethostname():
        return False
    pid = int(record.get("pid") or 0)
    if not pid_alive(pid):
        return True
    started = record.get("started")
    return started is not None and _start_ticks(pid) not in (None, started)


def claim_folder(folder: Path, what: str = "run folder") -> None:
    """Make ``folder`` this process's: raise ConfigError when a live process of another run owns it."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / OWNER_FILE
    me = this_process()
    for _ in range(3):
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            try:
                owner = json.loads(path.read_text() or "{}")
            except (OSError, ValueError):
                owner = {}  # half-written by a process killed at that moment: nobody owns it
            if owner.get("host") == me["host"] and owner.get("pid") == me["pid"]:
                return
            if owner and not is_gone(owner):
                raise ConfigError(f"{what} {folder} belongs to another run that is still going (pid {owner.get('pid')} "
                                  f"on {owner.get('host')}); choose another folder (hydra.run.dir=...), or wait for it")
            path.unlink(missing_ok=True)
            continue
        with os.fdopen(fd, "w") as handle:
            json.dump(me, handle)
        return
    raise ConfigError(f"{what} {folder}: other runs keep claiming it; choose another folder")


def release_folder(folder: Path) -> None:
    """Remove the owner file if this process owns ``folder`` (at the end of a run)."""
    path = Path(folder) / OWNER_FILE
    try:
        owner = json.loads(path.read_text())
    except (OSError, ValueError):
        return
    me = this_process()
    if owner.get("host") == me["host"] and owner.get("pid") == me["pid"]:
        path.unlink(missing_ok=True)
