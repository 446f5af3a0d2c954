"""Run the Fast Downward build bundled with the ``up-fast-downward`` package on PDDL text.

Each problem is translated by Fast Downward's own translator in a long-lived worker process and
searched by its search binary on the translated task (:mod:`grail.pddl.fd_components`; argument
lists, never a shell, in a fresh temporary directory); the exit codes are the driver's
(``driver/returncodes.py``), mapped to one of four statuses:

- ``"solved"``: a plan was found;
- ``"unsolvable"``: the translator or the search proved there is no plan (or an incomplete
  search gave up, which ``error_text`` then says);
- ``"timeout"``: a resource limit (time, or memory, which ``error_text`` then says) was hit;
- ``"error"``: Fast Downward rejected the input or failed; ``error_text`` holds the relevant
  lines of its output, written to be sent back to an LLM that repairs the domain.

A time-out is a status, never an exception. Results and translations are remembered per domain
and problem in this process, so the domain check, the plan stage and the analysis plan each task
once, and an ablation only searches.
"""

from __future__ import annotations

import hashlib
import importlib.util
import logging
import os
import re
import signal
import tempfile
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from tqdm import tqdm

from grail.infra import temp_folders
from grail.pddl import fd_components
from grail.errors import ConfigError
from grail.pddl.planner import PlannerSession, PlanResult, Preparation, failure_reason  # noqa: F401 (re-exported)

log = logging.getLogger(__name__)

STATUSES: tuple[str, ...] = ("solved", "unsolvable", "timeout", "error")

# Exit codes of the Fast Downward driver (its driver/returncodes.py), by status.
_PLAN_FOUND = {0: "SUCCESS", 1: "SEARCH_PLAN_FOUND_AND_OUT_OF_MEMORY", 2: "SEARCH_PLAN_FOUND_AND_OUT_OF_TIME",
               3: "SEARCH_PLAN_FOUND_AND_OUT_OF_MEMORY_AND_TIME"}
_UNSOLVABLE = {10: "TRANSLATE_UNSOLVABLE", 11: "SEARCH_UNSOLVABLE", 12: "SEARCH_UNSOLVED_INCOMPLETE",
               13: "SEARCH_UNSOLVABLE_WITHIN_BOUND"}
_OUT_OF_TIME = {21: "TRANSLATE_OUT_OF_TIME", 23: "SEARCH_OUT_OF_TIME", 24: "SEARCH_OUT_OF_MEMORY_AND_TIME"}
_OUT_OF_MEMORY = {20: "TRANSLATE_OUT_OF_MEMORY", 22: "SEARCH_OUT_OF_MEMORY"}
_ERRORS = {30: "TRANSLATE_CRITICAL_ERROR", 31: "TRANSLATE_INPUT_ERROR", 32: "SEARCH_CRITICAL_ERROR",
           33: "SEARCH_INPUT_ERROR", 34: "SEARCH_UNSUPPORTED", 35: "DRIVER_CRITICAL_ERROR",
           36: "DRIVER_INPUT_ERROR", 37: "DRIVER_UNSUPPORTED"}
# The driver passes a component killed by a signal on as sys.exit(-signal), i.e. 256 - signal.
# SIGXCPU is the soft CPU-time limit, SIGKILL the hard one (or the kernel's out-of-memory killer).
_KILLED_BY_LIMIT = {256 - signal.SIGXCPU: "killed by SIGXCPU (CPU time limit)",
                    256 - signal.SIGKILL: "killed by SIGKILL (hard CPU time limit or out of memory)"}

_MAX_ERROR_LINES = 40
_MAX_ERROR_CHARS = 3000
_TIMING_LINE = re.compile(r"\[\d+\.\d+s CPU, \d+\.\d+s wall-clock\]$")
_TRANSLATE_DONE = re.compile(r"^Done! \[[\d.]+s CPU, ([\d.]+)s wall-clock\]", re.MULTILINE)
_SEARCH_TOTAL = re.compile(r"\] Total time: ([\d.]+)s", re.MULTILINE)
_OPERATORS = re.compile(r"^Translator operators: (\d+)", re.MULTILINE)
_COST = re.compile(r"^;\s*cost\s*=\s*(\d+)", re.MULTILINE)
_GAVE_UP = re.compile(r"^GRAIL's grounder gave up: (.*?); ", re.MULTILINE)  # translate_worker.GAVE_UP


def driver_path() -> Path:
    """Path of the bundled ``fast-downward.py`` (found without importing the package)."""
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise ConfigError("package up-fast-downward is not installed; it provides the Fast Downward planner")
    path = Path(list(spec.submodule_search_locations)[0]) / "downward" / "fast-downward.py"
    if not path.is_file():
        raise ConfigError(f"Fast Downward driver not found at {path}")
    return path


GROUNDERS = ("grail", "fast_downward")  # FastDownward.grounder


@dataclass(frozen=True)
class FastDownward:
    """The Fast Downward planner with one search configuration and resource limits.

    Its values are stated once, in conf/validator/fast_downward.yaml (no defaults here): a run builds it
    from its config, tests and benchmarks with :func:`grail.tools.compose.fast_downward`.

    ``search`` is a Fast Downward search string. The default, ``astar(hmax())``, is optimal
    (plan cost = number of actions, which the sensitivity analysis compares) and, unlike
    ``astar(lmcut())``, supports conditional effects, which the paper's turn actions use.
    ``time_limit_s`` is the CPU-time limit of each component (translator, search) as Fast
    Downward enforces it, rounded up to whole seconds because its driver only takes integers;
    a wall-clock backstop kills the whole process group after ``backstop_s = 2 * time_limit_s + 10`` s.
    ``memory_limit_mb`` is the overall address-space limit; ``workers`` is the number of
    parallel planner processes in :meth:`solve_many` (0 = one more than the cores this process may
    use: a worker waits while its search process starts, and the extra one keeps the cores busy).
    ``grounder`` is what turns a problem into the task the search reads: ``"grail"``, GRAIL's
    STRIPS grounder (:mod:`grail.pddl.strips_grounder`) for the tasks it covers and Fast Downward's
    translator for the others, or ``"fast_downward"``, the translator always. ``grounder_bound`` is
    the number of bindings GRAIL's grounder may test on one task; past it (counted before they are
    made) the translator grounds the task, and a warning says so.
    """

    search: str
    time_limit_s: float
    memory_limit_mb: int
    workers: int
    grounder: str
    grounder_bound: int

    def __post_init__(self) -> None:
        if not self.search.strip():
            raise ConfigError("Fast Downward search string is empty")
        if not self.time_limit_s > 0:
            raise ConfigError(f"time_limit_s must be > 0, got {self.time_limit_s}")
        if self.memory_limit_mb <= 0:
            raise ConfigError(f"memory_limit_mb must be > 0, got {self.memory_limit_mb}")
        if self.workers < 0:
            raise ConfigError(f"workers must be >= 0 (0 = one more than the cores), got {self.workers}")
        if self.grounder not in GROUNDERS:
            raise ConfigError(f"grounder must be one of {', '.join(GROUNDERS)}, got {self.grounder!r}")
        if self.grounder_bound < 1:
            raise ConfigError(f"grounder_bound must be >= 1 (bindings), got {self.grounder_bound}")

    name = "Fast Downward"
    n_training = 0  # nothing to learn: :meth:`prepare` does nothing

    def prepare(self, domain_text: str, training_problems: Sequence[str], session: PlannerSession) -> Preparation:
        """Fast Downward needs no preparation (the planner interface of :mod:`grail.pddl.planner`)."""
        return Preparation()

    @property
    def n_workers(self) -> int:
        """The number of parallel planner processes :meth:`solve_many` uses."""
        if self.workers > 0:
            return self.workers
        cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
        return max(1, cores) + 1

    @property
    def backstop_s(self) -> float:
        """Wall-clock seconds after which a call's whole process group is killed."""
        return 2 * self.time_limit_s + 10

    def solve(self, domain_text: str, problem_text: str) -> PlanResult:
        """Plan for one problem; never raises for what the planner reports (see the statuses)."""
        return self._solve(domain_text, problem_text)

    def solve_many(self, domain_text: str, problems: Sequence[str], progress: bool = True,
                   without: Sequence[str] = (), on_result: Callable[[int, PlanResult], None] | None = None
                   ) -> list[PlanResult]:
        """Plan for many problems with one domain in parallel (``n_workers``), order preserved.

        Threads suffice: each one only waits on its translator worker and its search process.
        ``without`` removes these actions' operators from each translated task (see :meth:`_solve`).
        ``on_result(index, result)`` is called in the calling thread as each result comes in (in
        no particular order), so the caller's own work on a plan overlaps the planning of the others.
        """
        removed = frozenset(a.lower() for a in without)
        keys = [_memo_key(domain_text, p) + ("-without:" + ",".join(sorted(removed)) if removed else "") for p in problems]
        results: list[PlanResult | None] = [self._memo.get(k) for k in keys]
        todo = [i for i, result in enumerate(results) if result is None]
        if on_result is not None:
            for i, result in enumerate(results):
                if result is not None:
                    on_result(i, result)
        with ThreadPoolExecutor(max_workers=self.n_workers) as pool:
            futures = {pool.submit(self._solve, domain_text, problems[i], removed): i for i in todo}
            try:
                with tqdm(total=len(problems), initial=len(problems) - len(todo), desc="Fast Downward",
                          unit="problem", disable=not progress) as bar:
                    for future in as_completed(futures):
                        i = futures[future]
                        results[i] = future.result()
                        if results[i].status != "timeout":  # a time-out may not recur: ask again next time
                            self._memo[keys[i]] = results[i]
                        if on_result is not None:
                            on_result(i, results[i])
                        bar.update(1)
            except BaseException:  # interrupted: pending problems are dropped, running searches end at their limits
                pool.shutdown(wait=False, cancel_futures=True)
                raise
        return [result for result in results if result is not None]

    @property
    def _memo(self) -> dict[str, PlanResult]:
        """Results of this configuration (same search and limits) in this process, by domain and problem.

        The domain stage checks a domain on every task, the plan stage asks for the same plans
        and the analysis replans the full domain: each pair is planned once.
        """
        return _MEMO.setdefault((self.search, self.time_limit_s, self.memory_limit_mb, self._grounding), {})

    @property
    def _grounding(self) -> str:
        """What decides how a task is translated (the grounder, and GRAIL's grounder's bound)."""
        return self.grounder if self.grounder != "grail" else f"grail<={self.grounder_bound}"

    def _solve(self, domain_text: str, problem_text: str, without: frozenset[str] = frozenset()) -> PlanResult:
        """Translate (once per domain and problem: the task is remembered), then search.

        ``without`` names actions whose ground operators are removed from the translated task
        before the search: the same as planning with those actions removed from the domain.
        """
        temp_folders.remove_stale("grail-fd-")  # left by a run killed with SIGKILL (once per process)
        key = _memo_key(domain_text, problem_text) + self._grounding
        started = time.perf_counter()
        pool = fd_components.translator_pool(_bin_folder(), self.memory_limit_mb)
        call = fd_components.SearchCall(_bin_folder() / "downward", self.search, self.time_limit_s,
                                        self.memory_limit_mb, self.backstop_s)
        with tempfile.TemporaryDirectory(prefix=f"grail-fd-{os.getpid()}-") as tmp:
            workdir = Path(tmp)
            translated = _TASKS.get(key)
            translate_out = ""
            searched: fd_components.Outcome | None = fd_components.NOT_SEARCHED
            if translated is None:
                (workdir / "domain.pddl").write_text(domain_text)
                (workdir / "problem.pddl").write_text(problem_text)
                # The full task is searched by the worker right away; a reduced one (without) below.
                outcome, searched = pool.translate(workdir / "domain.pddl", workdir / "problem.pddl",
                                                   workdir / "output.sas", self.time_limit_s, self.backstop_s,
                                                   self.grounder, self.grounder_bound, None if without else call)
                if outcome is None:
                    return self._killed(started)
                _warn_if_handed_over(domain_text, outcome.stdout)
                if outcome.code != 0:
                    return _result(outcome.code, outcome.stdout, "", None, time.perf_counter() - started)
                translated = ((workdir / "output.sas").read_text(), outcome.stdout)
                _TASKS[key] = translated
                translate_out = outcome.stdout
            sas_text, translate_log = translated
            if without:
                sas_text, left = fd_components.without_operators(sas_text, set(without))
                translate_log = re.sub(r"^Translator operators: \d+", f"Translator operators: {left}", translate_log,
                                       flags=re.MULTILINE)
            elif not translate_out:  # a remembered translation costs nothing now
                translate_log = _TRANSLATE_DONE.sub("Done! [0.000s CPU, 0.000s wall-clock]", translate_log)
            outcome = searched
            if searched is fd_components.NOT_SEARCHED:
                (workdir / "output.sas").write_text(sas_text)
                outcome = pool.search(workdir / "output.sas", call)
            if outcome is None:
                return self._killed(started)
            plan_text = _read_plan(workdir)
        return _result(outcome.code, translate_log + outcome.stdout, outcome.stderr, plan_text,
                       time.perf_counter() - started)

    def _killed(self, started: float) -> PlanResult:
        return PlanResult(status="timeout", wall_time_s=time.perf_counter() - started,
                          error_text=f"Fast Downward killed after {self.backstop_s:g} s wall clock (the backstop "
                          f"of its {self.time_limit_s:g} s time limit)")


_HANDED_OVER: set[str] = set()  # domains whose hand-over was logged (once a domain: a task set may be large)


def _warn_if_handed_over(domain_text: str, translator_output: str) -> None:
    """Log that GRAIL's grounder handed a task to the translator (once per domain in this process)."""
    gave_up = _GAVE_UP.search(translator_output)
    domain = _memo_key(domain_text, "")
    if gave_up and domain not in _HANDED_OVER:
        _HANDED_OVER.add(domain)
        log.warning("GRAIL's grounder handed a task to Fast Downward's translator (%s; planner.grounder_bound / "
                    "validator.grounder_bound raise the bound); further tasks of this domain are not logged",
                    gave_up.group(1))


@lru_cache(maxsize=1)
def _bin_folder() -> Path:
    """The folder of Fast Downward's translator package and search binary (looked up once)."""
    return driver_path().parent / "builds" / "release" / "bin"


_MEMO: dict[tuple, dict[str, PlanResult]] = {}
_TASKS: dict[str, tuple[str, str]] = {}  # domain, problem and grounder -> (translated task, translator output)


def clear_memo(translations: bool = True) -> None:
    """Forget every remembered result and, unless ``translations`` is False, every translation
    (benchmarks that time the planner itself call this; with translations kept, the next call
    only searches, in this process)."""
    _MEMO.clear()
    if translations:
        _TASKS.clear()


def _memo_key(domain_text: str, problem_text: str) -> str:
    return hashlib.sha256(f"{domain_text}\0{problem_text}".encode()).hexdigest()


def _read_plan(workdir: Path) -> str | None:
    """The plan file's text; anytime searches write plan.1, plan.2, ... (the last is best)."""
    single = workdir / "plan"
    if single.is_file():
        return single.read_text()
    numbered = sorted(
        (path for path in workdir.glob("plan.*") if path.suffix[1:].isdigit()),
        key=lambda path: int(path.suffix[1:]),
    )
    return numbered[-1].read_text() if numbered else None


def _normalise_step(line: str) -> str:
    """``"(turnleft )"`` -> ``"(turnleft)"``: lower case, single spaces, no padding in parentheses."""
    return "(" + " ".join(line.strip().lower().strip("()").split()) + ")"


def _result(code: int, stdout: str, stderr: str, plan_text: str | None, wall: float) -> PlanResult:
    """Turn the driver's exit code and output into a PlanResult."""
    translate = _TRANSLATE_DONE.search(stdout)
    search = _SEARCH_TOTAL.search(stdout)
    operators = _OPERATORS.search(stdout)
    common = dict(
        translate_time_s=float(translate.group(1)) if translate else None,
        search_time_s=float(search.group(1)) if search else None,
        wall_time_s=wall,
        ground_actions=int(operators.group(1)) if operators else None,
        exit_code=code,
    )
    if code in _PLAN_FOUND and plan_text is not None:
        steps = tuple(_normalise_step(line) for line in plan_text.splitlines() if line.strip().startswith("("))
        cost = _COST.search(plan_text)
        return PlanResult("solved", steps, int(cost.group(1)) if cost else len(steps), **common)
    if code in _UNSOLVABLE:
        note = "" if code != 12 else "the search is incomplete: it found no plan but did not prove there is none"
        return PlanResult("unsolvable", error_text=note, **common)
    if code in _OUT_OF_TIME:
        return PlanResult("timeout", error_text=f"Fast Downward hit its time limit ({_OUT_OF_TIME[code]})", **common)
    if code in _OUT_OF_MEMORY:
        return PlanResult("timeout", error_text=f"Fast Downward ran out of memory ({_OUT_OF_MEMORY[code]})", **common)
    if code in _KILLED_BY_LIMIT:
        return PlanResult("timeout", error_text=f"Fast Downward component {_KILLED_BY_LIMIT[code]}", **common)
    return PlanResult("error", error_text=_error_text(code, stdout, stderr, plan_text), **common)


def _error_text(code: int, stdout: str, stderr: str, plan_text: str | None) -> str:
    """The lines of Fast Downward's output that say what is wrong, trimmed for an LLM.

    The translator prints parse errors (with the chain of what it was parsing) on stdout after
    "Parsing..."; the search and the driver print theirs on stderr. Timing, statistics and
    driver log lines are dropped.
    """
    if code in _PLAN_FOUND:
        name = f"{_PLAN_FOUND[code]}, but no plan file was written"
    else:
        name = _ERRORS.get(code, "unexpected exit code")
    component = "translator" if code in (30, 31) else "search" if code in (32, 33, 34) else "driver"
    lines = [f"Fast Downward {component} failed with exit code {code} ({name})."]
    if code in (30, 31):
        lines += _translator_lines(stdout)
    lines += [line.rstrip() for line in stderr.splitlines() if line.strip()]
    if len(lines) == 1:  # nothing specific found: keep the tail of stdout without log noise
        lines += [line for line in stdout.splitlines() if _is_message(line)][-_MAX_ERROR_LINES:]
    if len(lines) > _MAX_ERROR_LINES:
        # A Python traceback is longest at the top; its last lines name the error.
        lines = lines[:5] + ["..."] + lines[-(_MAX_ERROR_LINES - 6):]
    text = "\n".join(lines)
    if len(text) > _MAX_ERROR_CHARS:
        text = text[:_MAX_ERROR_CHARS] + "\n... (truncated)"
    return text


def _translator_lines(stdout: str) -> list[str]:
    """The translator's messages between "Parsing..." and its exit-code line."""
    lines = stdout.splitlines()
    begin = next((i + 1 for i, line in enumerate(lines) if line.strip() == "Parsing..."), 0)
    end = next((i for i, line in enumerate(lines) if line.startswith("translate exit code")), len(lines))
    return [line.strip().replace("->", "-> ") for line in lines[begin:end] if _is_message(line)]


def _is_message(line: str) -> bool:
    """False for blank, driver log, search log and timing lines."""
    text = line.strip()
    return bool(text) and not (
        text.startswith(("INFO ", "WARNING ", "[t=", "Driver aborting", "translate exit code", "search exit code"))
        or _TIMING_LINE.search(text)
    )
