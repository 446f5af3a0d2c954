"""``make bench`` section ``scale``: an hour of 50 Hz odometry through ``grail experiment=symbols_only``.

The hour is a real robot's: the Clearpath Jackal's 61 s of wheel odometry (50 Hz, 3,060 messages,
robot_localization's test bag in ``tests/data/real/jackal_rl_test2``) driven 59 times end to end,
each repeat turned and moved to start where the one before it stopped, cut at 180,000 rows. It
is written to the bench's temporary folder, never committed. The same command runs on the 61 s
bag itself, so the two columns show what the length costs and whether the symbols stay the same.

Each run is a ``grail`` process started by a fresh Python child of its own (``--scale-worker``),
which measures it: wall time, peak resident memory of the whole process tree (sampled from
``/proc``) and of its largest process (``RUSAGE_CHILDREN``), CPU time, and how long the process
lived after its last line of output (the summary).
"""

from __future__ import annotations

import json
import os
import re
import resource
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
JACKAL = REPO / "tests" / "data" / "real" / "jackal_rl_test2" / "jackal_rl_test2.bag"
JACKAL_TOPIC = "/jackal_velocity_controller/odom"
HOUR_ROWS = 180_000  # an hour at 50 Hz
LIMIT_WALL_S = 60.0
LIMIT_RSS_MB = 2048.0  # 2 GiB
LIMIT_EXIT_S = 5.0  # "within seconds of its summary"
SAMPLE_S = 0.2  # the process tree's memory is read this often (a read costs ~3 ms of CPU)
ENV = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True", "MPLBACKEND": "Agg", "GRAIL_SERVER": "off"}


def hour_log(path: Path, rows: int = HOUR_ROWS) -> Path:
    """Write the Jackal's drive, repeated end to end to ``rows`` rows, as a CSV ``simulator=replay`` reads.

    Each repeat is the drive as GRAIL reads the bag (body-frame velocities as measured), its poses
    turned and moved so that it starts at the last pose of the repeat before, its times following on.
    """
    import pandas as pd

    from grail.config import build
    from grail.tools.compose import compose

    drive = build(compose("simulator=replay", f"simulator.path={JACKAL}", f"simulator.odometry_topic={JACKAL_TOPIC}",
                          "progress=false").simulator).run()
    step = float(np.median(np.diff(drive["t"])))
    span = float(drive["t"].iloc[-1] - drive["t"].iloc[0]) + step
    x0, y0, yaw0 = (float(drive[c].iloc[0]) for c in ("x", "y", "yaw"))
    repeats, at = [], (x0, y0, yaw0)
    for k in range(-(-rows // len(drive))):
        turn = at[2] - yaw0
        dx, dy = drive["x"] - x0, drive["y"] - y0
        part = drive.assign(t=drive["t"] - drive["t"].iloc[0] + k * span,
                            x=at[0] + np.cos(turn) * dx - np.sin(turn) * dy,
                            y=at[1] + np.sin(turn) * dx + np.cos(turn) * dy,
                            yaw=np.arctan2(np.sin(drive["yaw"] + turn), np.cos(drive["yaw"] + turn)))
        repeats.append(part)
        at = tuple(float(part[c].iloc[-1]) for c in ("x", "y", "yaw"))
    columns = ["t", "x", "y", "z", "yaw", "u", "v", "w", "wx", "wy", "wz"]
    pd.concat(repeats, ignore_index=True)[columns].iloc[:rows].to_csv(path, index=False, float_format="%.6f")
    return path


def _tree_rss_mb(root: int) -> float:
    """Resident memory of ``root`` and every process below it, in MiB (Linux ``/proc``)."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            ppid = int(stat.read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue  # the process ended while read
        children.setdefault(ppid, []).append(int(stat.parent.name))
    pages, todo = 0, [root]
    while todo:
        pid = todo.pop()
        todo.extend(children.get(pid, []))
        try:
            pages += int(Path(f"/proc/{pid}/statm").read_text().split()[1])
        except (OSError, IndexError, ValueError):
            pass
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def _worker(outputs: str, *overrides: str) -> None:
    """Child process: run one ``grail experiment=symbols_only`` and print its figures as one JSON line."""
    command = [sys.executable, "-m", "grail", "experiment=symbols_only", f"paths.outputs={outputs}", *overrides]
    start = time.perf_counter()
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=ENV, cwd=outputs)
    peak, lines, last_line = [0.0], [], [start]

    def watch() -> None:
        while proc.poll() is None:
            peak[0] = max(peak[0], _tree_rss_mb(proc.pid))
            time.sleep(SAMPLE_S)

    watcher = threading.Thread(target=watch, daemon=True)
    watcher.start()
    assert proc.stdout is not None
    for line in proc.stdout:  # progress bars redraw with \r: each redraw is a line here
        lines.append(line.rstrip())
        last_line[0] = time.perf_counter()
    code = proc.wait()
    end = time.perf_counter()
    watcher.join()
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    text = "\n".join(lines)
    if code != 0:
        raise SystemExit(f"grail exited with {code}:\n{text[-3000:]}")
    run_dir = Path(re.search(r"run folder: (\S+)", text).group(1))
    symbols = json.loads((run_dir / "symbols.json").read_text())["symbols"]
    calls = re.search(r"LLM: (\d+) calls", text)
    fitted = re.search(r"fitted on a sample of ([\d,]+) of", text)
    print(json.dumps({
        "wall_s": end - start, "exit_s": end - last_line[0], "cpu_s": usage.ru_utime + usage.ru_stime,
        "tree_rss_mb": peak[0], "max_rss_mb": usage.ru_maxrss / 1024,
        "rows": int(sum(1 for _ in open(run_dir / "clusters.csv")) - 1),
        "fitted": int(fitted.group(1).replace(",", "")) if fitted else None, "calls": int(calls.group(1)) if calls else None,
        "bars": sum("HDBSCAN assign" in line for line in lines),
        "symbols": [s["name"] for s in symbols],
        "time_to_summary_s": last_line[0] - start,
    }))


def _measure(outputs: Path, *overrides: str) -> dict:
    outputs.mkdir(parents=True, exist_ok=True)
    out = subprocess.run([sys.executable, "-m", "grail.tools.scale", str(outputs), *overrides],
                         capture_output=True, text=True, env=ENV, check=False)
    if out.returncode != 0:
        raise SystemExit(f"scale worker failed:\n{(out.stderr or out.stdout)[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def scale_bench(tmp: Path) -> None:
    """Print the hour's figures next to the 61 s drive's, and the limits."""
    hour = hour_log(tmp / "jackal_hour.csv")
    load = os.getloadavg()[0]
    minute = _measure(tmp / "scale_minute", "simulator=replay", f"simulator.path={JACKAL}",
                      f"simulator.odometry_topic={JACKAL_TOPIC}", "progress=true")
    hourly = _measure(tmp / "scale_hour", "simulator=replay", f"simulator.path={hour}", "progress=true")
    print(f"\nScale: `grail experiment=symbols_only simulator=replay` (defaults: MLflow on, progress bars on), "
          f"each in a fresh process; load average {load:.1f} on {os.cpu_count()} cores when it started")
    print(f"  the hour: the Jackal's real 61 s of 50 Hz wheel odometry ({JACKAL.relative_to(REPO)}) driven "
          f"{-(-HOUR_ROWS // minute['rows'])} times end to end, {HOUR_ROWS:,} rows = 1 h at 50 Hz (written at bench time)")
    print(f"  {'figure':<42}{'61 s drive':>12}{'the hour':>12}{'limit':>10}")

    def row(name: str, key: str, fmt: str, limit: float | None = None) -> None:
        verdict = "" if limit is None else ("   met" if hourly[key] <= limit else "   MISSED")
        shown = "" if limit is None else f"{limit:>10.0f}"
        print(f"  {name:<42}{minute[key]:>12{fmt}}{hourly[key]:>12{fmt}}{shown}{verdict}")

    row("rows", "rows", ",d")
    print(f"  {'rows fitted (clustering.max_fit_rows)':<42}{minute['fitted'] or minute['rows']:>12,d}"
          f"{hourly['fitted'] or hourly['rows']:>12,d}")
    row("LLM requests (rows labelled / 25)", "calls", ",d")
    row("wall time [s]", "wall_s", ".1f", LIMIT_WALL_S)
    row("CPU time of the process tree [s]", "cpu_s", ".1f")
    row("peak memory, whole process tree [MiB]", "tree_rss_mb", ".0f", LIMIT_RSS_MB)
    row("peak memory, largest process [MiB]", "max_rss_mb", ".0f", LIMIT_RSS_MB)
    row("exit after the summary [s]", "exit_s", ".2f", LIMIT_EXIT_S)
    if load > (os.cpu_count() or 1):
        print(f"  the machine was busy (load {load:.1f} on {os.cpu_count()} cores): the wall times include waiting "
              "for other processes' turns; the CPU time is the run's own")
    print(f"  progress bar while assigning rows: {'shown' if hourly['bars'] else 'NOT shown'}; symbols "
          f"{'the same' if hourly['symbols'] == minute['symbols'] else 'DIFFER'}:\n"
          f"    61 s drive: {minute['symbols']}\n    the hour:   {hourly['symbols']}")


if __name__ == "__main__":
    _worker(*sys.argv[1:])
