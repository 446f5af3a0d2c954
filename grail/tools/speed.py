"""``make bench`` section ``speed``: issue 14's table, the code before the speed work and today's, side by side.

The code before is a git worktree of :data:`BASELINE` (the last commit before the speed work)
made next to this checkout for the duration of the bench; both run with the same Python, on the
same machine, in the same minutes, each from its own folder (``python -m grail`` imports the
``grail`` of the working folder). Every figure is measured here, none is quoted, except the
``make test`` row, which no bench can measure inside itself: it says so and where it comes from.
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path


BASELINE = "46dabe8"  # "Simulator worlds share WorldBase ...": the code the issue measured
REPO = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True", "MPLBACKEND": "Agg",
       "GRAIL_SERVER": "off"}  # the plain rows: a fresh interpreter per command, whatever server the user runs

# Run in each version's folder: 25 (sensitivity) or 200 (validation) random 10x10 mazes, the
# domain the offline responder wrote, and the same steps the stage takes. Both versions have
# these functions under these names.
_MAZES = """
import sys, time
try:
    from grail.tasks.maze import generate_mazes, to_problem_pddl
except ImportError:
    from grail.pddl.maze import generate_mazes, to_problem_pddl
from grail.pddl.fast_downward import FastDownward
from grail.pddl.validate import declared_constants, parse_domain_text, parse_problem_text, validate_plan
import dataclasses
if any(f.default is dataclasses.MISSING for f in dataclasses.fields(FastDownward)):  # its values only in YAML
    from grail.tools.compose import fast_downward as configured
else:  # the code before: its constructor's defaults
    configured = FastDownward
domain = open(sys.argv[1]).read()
def problems(n):
    mazes = generate_mazes(n=n, rows=10, cols=10, seed=0, min_distance=18)
    typed, constants = "(:types" in domain, declared_constants(domain)
    return [to_problem_pddl(m, "grail_maze", f"maze{i:03d}", typed, constants) for i, m in enumerate(mazes)]
"""
SENSITIVITY = _MAZES + """
from grail.analysis.rules import domain_rules
from grail.analysis.sensitivity import sensitivity_analysis
tasks = problems(25)
planner = configured()
baseline = planner.solve_many(domain, tasks, progress=False)  # the domain stage's plans, as in a run
rules = domain_rules(domain)
start = time.perf_counter()
sensitivity_analysis(domain, tasks, [f"maze{i:03d}" for i in range(25)], rules, rules, baseline, planner, 500.0)
print(time.perf_counter() - start)
"""
VALIDATION = _MAZES + """
import resource
import inspect
overlapped = "on_result" in inspect.signature(FastDownward.solve_many).parameters
if overlapped:  # the domain check's own step, where the version has it: each plan replayed as it comes in
    # (not an ImportError test: the editable install's finder would find the module in this checkout)
    from grail.domain.generation import plan_and_validate
options = {"grounder": sys.argv[2]} if len(sys.argv) > 2 else {}  # today's code only: which grounder
start = time.perf_counter()
tasks = problems(200)
parsed = parse_domain_text(domain)
if overlapped:
    results, checks = plan_and_validate(parsed, domain, tasks, configured(**options))
    valid = sum(1 for check in checks if check is not None and check.valid)
else:
    results = configured().solve_many(domain, tasks, progress=False)
    valid = sum(validate_plan(parsed, parse_problem_text(p), r.plan).valid for p, r in zip(tasks, results) if r.solved)
rate = valid / (time.perf_counter() - start)
try:  # the translator workers, when there are any: reaped, their CPU (and their searches') is counted below
    from grail.pddl.fd_components import _close_pools
    _close_pools()
except ImportError:
    pass
cpu = sum(u.ru_utime + u.ru_stime for u in map(resource.getrusage, (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)))
print(cpu / 200 * 1000)
print(rate)
"""
ONE_CALL = _MAZES + """
task = problems(1)[0]
start = time.perf_counter()
assert configured(workers=1).solve(domain, task).solved
print(time.perf_counter() - start)
"""


SWEEP_K = ("3", "10", "30", "100")  # transform.k of the sweep row: every job finds its answers in the store
SYMBOL_MODULES = ("pandas", "sklearn.metrics", "hdbscan", "pybullet", "hydra")  # imported in a fresh interpreter


def _timed(cmd: list[str], cwd: Path, env: dict | None = None) -> tuple[float, float, str]:
    """Wall seconds, the largest finished child's peak memory so far (MiB), and stdout."""
    start = time.perf_counter()
    process = subprocess.Popen(cmd, cwd=cwd, env=env or ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
    stdout, stderr = process.communicate()
    wall = time.perf_counter() - start
    if process.returncode != 0:
        raise SystemExit(f"bench: {' '.join(cmd[:4])} ... in {cwd} failed:\n{stderr[-3000:]}")
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    return wall, peak, stdout


def _grail(folder: Path, outputs: Path, *overrides: str, env: dict | None = None) -> float:
    wall, _, _ = _timed([sys.executable, "-m", "grail", f"paths.outputs={outputs}", "progress=false", *overrides],
                        folder, env)
    return wall


def _served_rows(outputs: Path, runtime: Path) -> dict[str, float]:
    """Commands with the opt-in server (``GRAIL_SERVER=auto``): the first starts a ``grail-server``
    in the background, the next run in it (its start, and its memory, measured too)."""
    env = {**ENV, "GRAIL_SERVER": "auto"}
    env["XDG_RUNTIME_DIR"] = str(runtime)
    runtime.mkdir(parents=True, exist_ok=True)
    server = [sys.executable, "-m", "grail.server.daemon"]
    begun = time.perf_counter()
    _grail(REPO, outputs, "experiment=symbols_only", env=env)  # a fresh interpreter, which starts the server
    while (status := subprocess.run([*server, "status"], cwd=REPO, env=env, capture_output=True, text=True)).returncode:
        if time.perf_counter() - begun > 300:
            raise SystemExit("bench: the server the first command started did not answer within 300 s")
        time.sleep(0.05)
    start = time.perf_counter() - begun
    pid = int(status.stdout.split("(pid ", 1)[1].split(",", 1)[0])
    try:
        rss = int(Path(f"/proc/{pid}/status").read_text().split("VmRSS:", 1)[1].split()[0]) / 1024
        rows = {"served_warm": _grail(REPO, outputs, env=env),  # every answer is in the store: the plain rows ran
                "served_symbols": _grail(REPO, outputs, "experiment=symbols_only", env=env),
                "served_help": _timed([sys.executable, "-m", "grail", "--help"], REPO, env)[0]}
        served = _timed([*server, "status"], REPO, env)[2]
        assert " 3 commands served" in served, served  # the rows above went through it
    finally:
        _timed([*server, "stop"], REPO, env)
    return {**rows, "server_start": start, "server_rss": rss}


def _peak_of_one(folder: Path, outputs: Path) -> float:
    """Peak memory of one default run, in a process of its own (RUSAGE_CHILDREN is the largest child so far)."""
    script = ("import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, capture_output=True); "
              "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)")
    _, _, out = _timed([sys.executable, "-c", script, sys.executable, "-m", "grail", f"paths.outputs={outputs}",
                        "progress=false", "tracking.enabled=false"], folder)
    return float(out.strip().splitlines()[-1])


def _script(folder: Path, source: str, domain: Path) -> float:
    return _script_lines(folder, source, domain)[-1]


def _script_lines(folder: Path, source: str, domain: Path, *args: str) -> list[float]:
    _, _, out = _timed([sys.executable, "-c", source, str(domain), *args], folder)
    return [float(line) for line in out.strip().splitlines()[-2:]]


def speed_bench(symbols_json: Path, tmp: Path) -> None:
    """Every row of issue 14's table: the code before the speed work and today's, in one run."""
    before = tmp / "baseline"
    made = subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-q", str(before), BASELINE],
                          capture_output=True, text=True)
    if made.returncode != 0:
        print(f"\nspeed: no git worktree of {BASELINE} ({made.stderr.strip()[:200]}): this section needs the git checkout")
        return
    try:
        _speed_rows(before, tmp)
    finally:
        subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(before)], capture_output=True)


NOW_ROUNDS = 3  # today's rows are each the median of this many rounds (the code before: one round, minutes long)


def _speed_rows(before: Path, tmp: Path) -> None:
    rounds = {"before": [_one_round(before, before, tmp / "speed_before")],
              "now": [_one_round(REPO, before, tmp / f"speed_now_{i}") for i in range(NOW_ROUNDS)]}
    rows = {name: {key: statistics.median(r[key] for r in measured) for key in measured[0]}
            for name, measured in rounds.items()}
    spread = {key: (min(r[key] for r in rounds["now"]), max(r[key] for r in rounds["now"])) for key in rows["now"]}
    _print_rows(rows, spread)


def _one_round(folder: Path, before: Path, outputs: Path) -> dict[str, float]:
    """Every figure of one version, measured once; ``outputs`` starts empty (the cold run's store)."""
    cold = _grail(folder, outputs)
    warm = _grail(folder, outputs)
    symbols = _grail(folder, outputs, "experiment=symbols_only")
    untracked = _grail(folder, outputs, "experiment=symbols_only", "tracking.enabled=false")
    sweep, _, _ = _timed([sys.executable, "-m", "grail", "-m", f"paths.outputs={outputs}", "progress=false",
                          "experiment=symbols_only", f"transform.k={','.join(SWEEP_K)}"], folder)
    imports, _, _ = _timed([sys.executable, "-c", "import " + ", ".join(SYMBOL_MODULES)], folder)
    help_s, _, _ = _timed([sys.executable, "-m", "grail", "--help"], folder)
    completion, _, _ = _timed([sys.executable, "-m", "grail", "-sc", "query=bash"], folder,
                              {**ENV, "COMP_LINE": "grail tra"})
    domain = next((outputs / "runs").glob("*/*/domain.pddl"))
    served = _served_rows(outputs, outputs / "server") if folder == REPO else {}
    if folder == REPO:  # the same validation with GRAIL's STRIPS grounder grounding every maze it covers
        served["validation_grail"] = _script_lines(folder, VALIDATION, domain, "grail")[-1]
    return {**served, "cold": cold, "warm": warm, "symbols": symbols, "untracked": untracked, "help": help_s,
            "sweep_job": sweep / len(SWEEP_K), "imports": imports,
            "completion": completion,
            "sensitivity": _script(folder, SENSITIVITY, domain),
            **dict(zip(("maze_cpu_ms", "validation"), _script_lines(folder, VALIDATION, domain))),
            "one_call": _script(before, ONE_CALL, domain),  # the unit: one driver call
            "peak": _peak_of_one(folder, outputs)}


BEFORE_KEY = {"served_symbols": "symbols"}  # the rows "as by default": the code before's default


def _print_rows(rows: dict[str, dict[str, float]], spread: dict[str, tuple[float, float]]) -> None:
    table = [("default run, every LLM answer cached (warm) [s]", "warm", "<= 8 s", lambda v: v <= 8),
             ("default run, empty response store (cold) [s]", "cold", "<= 20 s", lambda v: v <= 20),
             ("experiment=symbols_only, warm, in grail-server [s]", "served_symbols", "<= 2.5 s", lambda v: v <= 2.5),
             ("  the same, no server (the default) [s]", "symbols", "<= 2.5 s", lambda v: v <= 2.5),
             ("grail --help [s]", "help", "<= 1 s", lambda v: v <= 1),
             ("a tab completion [s]", "completion", "<= 0.5 s", lambda v: v <= 0.5),
             ("sensitivity analysis, 25 mazes x 3 rules [s]", "sensitivity", "<= 2 s", lambda v: v <= 2),
             ("validated 10x10 mazes per second (200 mazes)", "validation", ">= 60/s", lambda v: v >= 60),
             ("  the same, planner.grounder=grail", "validation_grail", ">= 60/s", lambda v: v >= 60),
             ("peak memory, default run, largest process [MiB]", "peak", "<= 1024", lambda v: v <= 1024)]
    print(f"\nIssue 14 side by side: the code of {BASELINE} (before) and this checkout (now), one run, "
          f"{os.cpu_count()} cores; now = the median of {NOW_ROUNDS} rounds (their range after it)")
    print(f"  {'figure':<50}{'before':>9}{'now':>9}{'target':>10}   met   {'now: range':>14}")
    for label, key, target, ok in table:
        low, high = spread[key]
        before_key = BEFORE_KEY.get(key, key)  # (the code before had no server: its default was a fresh interpreter)
        before = f"{rows['before'][before_key]:>9.2f}" if before_key in rows["before"] else f"{'-':>9}"
        print(f"  {label:<50}{before}{rows['now'][key]:>9.2f}{target:>10}   "
              f"{'yes' if ok(rows['now'][key]) else 'NO ':<3}   {low:>6.2f}-{high:<6.2f}")
    ratio = {name: rows[name]["warm"] / rows["now"]["one_call"] for name in rows}
    print(f"  {'warm default run / one Fast Downward call (driver)':<50}{ratio['before']:>8.0f}x{ratio['now']:>8.0f}x"
          f"{'<= 52x':>10}   {'yes' if ratio['now'] <= 52 else 'NO'}")
    print(f"  (one Fast Downward call through its driver on one 10x10 maze: {rows['now']['one_call']:.3f} s now)")
    print("  (in grail-server: GRAIL_SERVER=auto, the command runs in the server an earlier command started; "
          "the other rows: a fresh interpreter per command, the default)")
    print(f"  in that grail-server: the warm default run {rows['now']['served_warm']:.2f} s, grail --help "
          f"{rows['now']['served_help']:.2f} s; it answers {rows['now']['server_start']:.1f} s after the command that "
          f"starts it began, and holds {rows['now']['server_rss']:.0f} MiB")
    print(f"  (experiment=symbols_only, warm, tracking.enabled=false, i.e. without MLflow's process: "
          f"{rows['before']['untracked']:.2f} s before, {rows['now']['untracked']:.2f} s now)")
    print(f"  (the imports a symbols_only run cannot do without, {', '.join(SYMBOL_MODULES)}: "
          f"{rows['now']['imports']:.2f} s)")
    print(f"  a sweep of {len(SWEEP_K)} symbols_only jobs in one process (basic launcher), warm, per job [s]: "
          f"{rows['before']['sweep_job']:.2f} before, {rows['now']['sweep_job']:.2f} now")
    cpu = {name: rows[name]["maze_cpu_ms"] for name in rows}
    cores = os.cpu_count() or 1
    print(f"  CPU per validated maze (all processes: translate, search, replay): {cpu['before']:.1f} ms before, "
          f"{cpu['now']:.1f} ms now; on {cores} cores no schedule validates more than {cores * 1000 / cpu['now']:.0f}/s")
    print("  fresh clone `make test` (<= 10 min): a section of its own, `make bench SECTIONS=fresh_test`")

