"""``make bench SECTIONS=grounders``: GRAIL's STRIPS grounder against Fast Downward's translator.

The same tasks, the same search (the validator's), one planner process at a time: the project's
task families with the domains the offline responder writes, and PDDL written by others (the
test data's blocks and gripper, small IPC tasks, the fluent-only reproducer). Per task set it
prints whether both agree on every verdict and cost, how often GRAIL's grounder handed the task to
the translator (its bound), and the translate and total times of each (medians of interleaved
repeats) with their ratio: what ``grounder`` in conf/validator/fast_downward.yaml is chosen from.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from grail.config import REPO_ROOT
from grail.pddl.fast_downward import FastDownward

DATA = REPO_ROOT / "tests" / "data"
GROUNDERS = ("grail", "fast_downward")
REPEATS = 5


@dataclass(frozen=True)
class TaskSet:
    """Tasks of one domain, and who wrote them."""

    name: str
    author: str
    domain: str
    problems: list[str]


@dataclass(frozen=True)
class Row:
    tasks: TaskSet
    agree: int  # tasks with the same verdict and cost under both
    solved: dict[str, int]
    handed_over: int  # tasks GRAIL's grounder gave to the translator (over its bound)
    translate_s: dict[str, float]  # a task's mean, median of the repeats
    total_s: dict[str, float]


def project_sets(domains: dict[str, str], part: Callable[..., object]) -> list[TaskSet]:
    """The task families GRAIL runs (``domains``: the maze and colour-maze domains the offline responder
    writes; ``part(group, *overrides)`` builds a configured part)."""
    from grail.tasks.maze import generate_mazes

    maze, colour = domains["maze"], domains["color_maze"]
    task = part("task")
    big = generate_mazes(n=1, rows=50, cols=50, seed=0)
    return [TaskSet("maze 10x10 (task=maze)", "GRAIL (offline)", maze, task.problems(maze)),
            TaskSet("maze 50x50", "GRAIL (offline)", maze, task.problems(maze, big)),
            TaskSet("goal_facing 10x10", "GRAIL (offline)", maze, part("task", "task=goal_facing").problems(maze)),
            TaskSet("color_maze 10x10", "GRAIL (offline)", colour, part("task", "task=color_maze").problems(colour))]


def others_sets() -> list[TaskSet]:
    """PDDL that GRAIL did not write: the test data's families and the IPC tasks (tests/data/ipc/SOURCE.md)."""
    folders = [(DATA / "blocks", "others (test data)"), (DATA / "gripper", "others (test data)")]
    folders += [(folder, "IPC") for folder in sorted(path for path in (DATA / "ipc").iterdir() if path.is_dir())]
    folders.append((DATA / "fluent_product", "reproducer (tests)"))
    return [TaskSet(folder.name, author, (folder / "domain.pddl").read_text(),
                    [path.read_text() for path in sorted(folder.glob("p*.pddl"))]) for folder, author in folders]


def _handed_over(tasks: TaskSet, validator: FastDownward) -> int:
    """How many tasks GRAIL's grounder gives to the translator (what the worker printed, untimed)."""
    from grail.pddl import fd_components
    from grail.pddl.fast_downward import _bin_folder

    pool, count = fd_components.translator_pool(_bin_folder(), validator.memory_limit_mb), 0
    with tempfile.TemporaryDirectory(prefix="grail-grounders-") as tmp:
        folder = Path(tmp)
        (folder / "domain.pddl").write_text(tasks.domain)
        for problem in tasks.problems:
            (folder / "problem.pddl").write_text(problem)
            outcome, _ = pool.translate(folder / "domain.pddl", folder / "problem.pddl", folder / "output.sas",
                                        validator.time_limit_s, validator.backstop_s, "grail", validator.grounder_bound)
            count += outcome is not None and "GRAIL's grounder gave up" in outcome.stdout
    return count


def measure(sets: Sequence[TaskSet], planner: Callable[[str], FastDownward]) -> list[Row]:
    """Each set planned by both grounders, ``REPEATS`` times interleaved (translations forgotten each time);
    ``planner(grounder)`` is the validator with that grounder."""
    from grail.pddl.fast_downward import clear_memo

    rows = []
    for tasks in sets:
        translate: dict[str, list[float]] = {g: [] for g in GROUNDERS}
        total: dict[str, list[float]] = {g: [] for g in GROUNDERS}
        results: dict[str, list] = {}
        for _ in range(REPEATS):
            for grounder in GROUNDERS:
                clear_memo()
                started = time.perf_counter()
                results[grounder] = planner(grounder).solve_many(tasks.domain, tasks.problems, progress=False)
                n = len(tasks.problems)
                total[grounder].append((time.perf_counter() - started) / n)
                translate[grounder].append(sum(r.translate_time_s or 0.0 for r in results[grounder]) / n)
        ours, theirs = results["grail"], results["fast_downward"]
        rows.append(Row(tasks, sum((a.status, a.cost) == (b.status, b.cost) for a, b in zip(ours, theirs)),
                        {g: sum(r.solved for r in results[g]) for g in GROUNDERS},
                        _handed_over(tasks, planner("grail")),
                        {g: statistics.median(translate[g]) for g in GROUNDERS},
                        {g: statistics.median(total[g]) for g in GROUNDERS}))
    return rows


def print_rows(rows: Sequence[Row], bound: int) -> None:
    print(f"\nGRAIL's STRIPS grounder (bound {bound:,} bindings) against Fast Downward's translator, the validator's "
          f"search, one process; per task (translate, and all of solve: translate, search, read the plan), "
          f"medians of {REPEATS} interleaved repeats")
    print(f"  {'task set':<32}{'by':<20}{'tasks':>6}{'agree':>7}{'solved':>8}{'handed':>8}"
          f"{'translate [ms]':>17}{'ratio':>7}{'total [ms]':>15}{'ratio':>7}")
    print(f"  {'':<32}{'':<20}{'':>6}{'':>7}{'':>8}{'over':>8}{'GRAIL':>9}{'FD':>8}{'FD/G':>7}{'GRAIL':>8}{'FD':>7}"
          f"{'FD/G':>7}")
    for row in rows:
        t, w = row.translate_s, row.total_s
        print(f"  {row.tasks.name:<32}{row.tasks.author:<20}{len(row.tasks.problems):>6}{row.agree:>7}"
              f"{row.solved['grail']:>8}{row.handed_over:>8}{1000 * t['grail']:>9.1f}{1000 * t['fast_downward']:>8.1f}"
              f"{t['fast_downward'] / t['grail']:>7.2f}{1000 * w['grail']:>8.1f}{1000 * w['fast_downward']:>7.1f}"
              f"{w['fast_downward'] / w['grail']:>7.2f}")
    tasks = sum(len(row.tasks.problems) for row in rows)
    agree = sum(row.agree for row in rows)
    # where GRAIL's grounder grounds (sets it hands over are the translator's either way); the validator
    # runs on the task families' domains and, through grail-analyze, on any PDDL
    grounded = [row for row in rows if row.handed_over < len(row.tasks.problems)]
    slower = [row.tasks.name for row in grounded if row.total_s["grail"] >= row.total_s["fast_downward"]]
    print(f"  same verdict and cost on {agree}/{tasks} tasks; GRAIL's grounder slower in total on "
          f"{len(slower)}/{len(grounded)} task sets it grounds{': ' + ', '.join(slower) if slower else ''}")
    print(f"  -> default grounder (GRAIL's only if equal everywhere and faster everywhere it is used): "
          f"{'grail' if agree == tasks and not slower else 'fast_downward'}")


def grounder_bench(domains: dict[str, str], part: Callable[..., object]) -> None:
    """The section: ``domains`` and ``part`` as :func:`project_sets` takes them."""
    validator = part("validator", "validator.workers=1")

    def planner(grounder: str) -> FastDownward:
        from dataclasses import replace

        return replace(validator, grounder=grounder)

    planner("grail").solve(*_warm_up())  # a translator worker started before anything is timed
    print_rows(measure([*project_sets(domains, part), *others_sets()], planner), validator.grounder_bound)


def _warm_up() -> tuple[str, str]:
    folder = DATA / "gripper"
    return (folder / "domain.pddl").read_text(), (folder / "p01-two-balls.pddl").read_text()
