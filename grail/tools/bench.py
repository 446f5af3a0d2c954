"""``make bench``: speed and memory of the pipeline, measured side by side in one run.

Each measurement runs in a fresh child process (so its peak memory is its own) on a fresh
outputs folder, with MLflow off (tracking is not part of the stage). Printed as tables with
the ratios that the targets ask for.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import TextIO

REPORT = Path(__file__).resolve().parents[2] / "docs" / "benchmarks.md"  # the README shows one table of it
TARGET_COLD_S = 15.0
TARGET_WARM_S = 5.0


def _worker(outputs: str, *overrides: str) -> None:
    """Child process: compose the config, run the pipeline once, print one JSON line."""
    from grail import pipeline
    from grail.tools.compose import compose

    cfg = compose(f"paths.outputs={outputs}", "progress=false", "tracking.enabled=false", "experiment=symbols_only",
                  *overrides)
    start = time.perf_counter()
    result = pipeline.run(cfg, Path(outputs) / "run")
    wall = time.perf_counter() - start
    stages = {k[len("time_"):-2]: v for k, v in result.metrics.items() if k.startswith("time_")}
    print(json.dumps({
        "wall_s": wall, "stages": stages,
        "calls": result.metrics["llm_calls"], "hits": result.metrics["llm_cache_hits"],
        "symbols": [s.name for s in result.symbols], "ari": result.metrics["ari"],
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }))


def _measure(outputs: Path, *overrides: str) -> dict:
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True", "MPLBACKEND": "Agg"}
    out = subprocess.run([sys.executable, "-m", "grail.tools.bench", "--worker", str(outputs), *overrides],
                         capture_output=True, text=True, env=env, check=False)
    if out.returncode != 0:
        raise SystemExit(f"bench worker failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def symbol_stage_bench(tmp: Path) -> Path:
    """Cold (empty response store) vs warm (every answer cached), and the per-cluster sample policy.

    Returns the cold run's ``symbols.json`` for the benchmarks of the later stages.
    """
    shared = tmp / "shared"
    cold = _measure(shared)
    warm = _measure(shared)
    sample = _measure(tmp / "sample", "symbols.candidates.policy=sample")
    one_each = _measure(tmp / "one_each", "symbols.candidates.rows_per_request=1")  # the paper's prompt per row
    print("\nSymbol stage (simulate → transform → HDBSCAN → candidates → VSMA → grounding), llm=offline")
    stages = sorted(cold["stages"], key=lambda name: name == "figures")  # the figures last, as in the run
    print(f"  {'stage':<20}{'cold [s]':>10}{'warm [s]':>10}")
    for name in stages:
        if name == "symbols":
            continue  # the sum of the four parts above it
        print(f"  {name:<20}{cold['stages'][name]:>10.2f}{warm['stages'].get(name, 0):>10.2f}")
    stage_cold = cold["stages"]["simulate"] + cold["stages"]["symbols"]
    stage_warm = warm["stages"]["simulate"] + warm["stages"]["symbols"]
    print(f"  {'= symbol stage':<20}{stage_cold:>10.2f}{stage_warm:>10.2f}   warm/cold = {stage_warm / stage_cold:.2f}")
    print(f"  {'set-up (imports...)':<20}{cold['wall_s'] - stage_cold:>10.2f}{warm['wall_s'] - stage_warm:>10.2f}"
          "   (building the parts: litellm, hdbscan, pybullet imports)")
    print(f"  {'LLM calls':<20}{cold['calls']:>10.0f}{warm['calls']:>10.0f}")
    print(f"  {'cache hits':<20}{cold['hits']:>10.0f}{warm['hits']:>10.0f}")
    print(f"  {'peak memory [MB]':<20}{cold['peak_rss_mb']:>10.0f}{warm['peak_rss_mb']:>10.0f}")
    print(f"  targets: cold <= {TARGET_COLD_S:.0f} s: {'met' if stage_cold <= TARGET_COLD_S else 'MISSED'};"
          f" warm <= {TARGET_WARM_S:.0f} s: {'met' if stage_warm <= TARGET_WARM_S else 'MISSED'};"
          f" warm makes no call: {'yes' if warm['calls'] == 0 else 'NO'}")
    agree = sample["symbols"] == cold["symbols"]
    print(f"\n  candidate policy: all = {cold['calls']:.0f} calls, sample = {sample['calls']:.0f} calls "
          f"({sample['calls'] / cold['calls']:.1%}); symbols agree: {'yes' if agree else 'no'}")
    print(f"    all:    {cold['symbols']}\n    sample: {sample['symbols']}")
    agree = one_each["symbols"] == cold["symbols"]
    print(f"\n  cold candidates (the first request imports litellm): 25 rows a request {cold['calls']:.0f} calls in "
          f"{cold['stages']['candidates']:.2f} s; 1 row a request {one_each['calls']:.0f} calls in "
          f"{one_each['stages']['candidates']:.2f} s ({one_each['stages']['candidates'] / cold['stages']['candidates']:.1f}x); "
          f"symbols agree: {'yes' if agree else 'no'}")
    return shared / "run" / "symbols.json"


def _part(group: str, *overrides: str):
    """A part built from the app's config (e.g. the maze task family), as a run builds it."""
    from grail.config import build
    from grail.tools.compose import compose

    return build(compose(*overrides)[group])


def _maze_problems(mazes: list, domain: str) -> list[str]:
    return _part("task").problems(domain, mazes)


def _offline_domain(symbols_json: Path, tmp: Path, info: str = "maze_info.txt", name: str = "grail_maze") -> str:
    """The domain the offline responder writes for these symbols (the pipeline's own prompt; ``info`` and
    ``name`` are the task family's ``human_info`` and ``domain_name``)."""
    from grail.config import REPO_ROOT
    from grail.domain.generation import domain_prompt
    from grail.pddl.parse import extract_pddl
    from grail.symbols.grounding import load_symbols

    prompts = REPO_ROOT / "prompts"
    prompt = domain_prompt((prompts / "domain.txt").read_text(), (prompts / info).read_text(),
                           load_symbols(symbols_json), name)
    client = _part("llm", f"llm.cache_dir={tmp / 'domain_cache'}", "progress=false")  # llm=offline, as a run has it
    return extract_pddl(client.complete([{"role": "user", "content": prompt}]).text)


def _solve_rate(domain: str, problems: list[str], workers: int) -> tuple[float, list]:
    from grail.pddl.fast_downward import clear_memo
    from grail.tools.compose import fast_downward

    clear_memo()  # time the planner, not the memo of an earlier call
    start = time.perf_counter()
    results = fast_downward(workers=workers).solve_many(domain, problems, progress=False)
    return len(problems) / (time.perf_counter() - start), results


def validation_bench(symbols_json: Path, tmp: Path) -> None:
    """Fast Downward on random mazes: mazes/s sequential vs parallel, a 50x50 maze; validated mazes/s (issue 14)."""
    from grail.tasks.maze import generate_mazes

    domain = _offline_domain(symbols_json, tmp)
    cores = os.cpu_count() or 1
    print(f"\nValidation with Fast Downward (astar(hmax())), domain written by llm=offline; {cores} cores")
    print(f"  {'mazes':<12}{'sequential [mazes/s]':>22}{'parallel [mazes/s]':>20}{'speed-up':>10}")
    for n in (25, 200):
        problems = _maze_problems(generate_mazes(n=n, rows=10, cols=10, seed=0, min_distance=18), domain)
        seq, _ = _solve_rate(domain, problems, workers=1)
        par, results = _solve_rate(domain, problems, workers=0)
        solved = sum(r.solved for r in results)
        print(f"  {f'{n} x 10x10':<12}{seq:>22.1f}{par:>20.1f}{par / seq:>9.2f}x   ({solved}/{n} solved)")
    big = _maze_problems(generate_mazes(n=1, rows=50, cols=50, seed=0), domain)
    _, (result,) = _solve_rate(domain, big, workers=1)
    print(f"  one 50x50 maze: {result.wall_time_s:.2f} s wall (translate {result.translate_time_s:.2f} s, "
          f"search {result.search_time_s:.2f} s, {result.ground_actions} ground actions, plan {len(result.plan)} steps)")
    print("  validated 10x10 mazes per second, the domain stage's steps (write the problems, plan in parallel, read "
          "each problem, replay its plan);\n  problems read by the pddl library's lark parser (as before) or by the "
          "plain reader (grail/pddl/problem_reader.py), side by side:")
    print(f"  {'mazes':<7}{'reader':<8}{'write':>8}{'plan':>8}{'read':>8}{'replay':>8}  [ms per maze]{'valid':>8}"
          f"{'mazes/s':>9}")
    for n, seed in ((200, 0), (25, 1)):  # 25: the domain stage's validation in a default run (other mazes: none
        rates, stage = {}, 0.0              # of them read before)
        for reader in ("lark", "plain"):
            parts, valid = _validation_steps(domain, generate_mazes(n=n, rows=10, cols=10, seed=seed, min_distance=18),
                                             reader)
            rates[reader], stage = valid / sum(parts.values()), sum(parts.values())
            print(f"  {n:<7}{reader:<8}" + "".join(f"{1000 * parts[k] / n:>8.1f}" for k in parts)
                  + f"{'':13}{valid:>8}{rates[reader]:>9.1f}")
        print(f"  {'':<7}{'plain / lark':<29}{'':31}{rates['plain'] / rates['lark']:>9.2f}x"
              + ("   target >= 60/s: " + ("met" if rates["plain"] >= 60 else "MISSED") if n == 200 else
                 f"   whole stage {stage:.2f} s; target <= 10 s: {'met' if stage <= 10 else 'MISSED'}"))


def _validation_steps(domain: str, mazes: list, reader: str) -> tuple[dict[str, float], int]:
    """Seconds of each step of validating these mazes' plans (the planner's memo cleared), and how many are valid."""
    from grail.pddl.parse import parse_problem_text, parse_problem_with_lark
    from grail.pddl.validate import parse_domain_text, validate_plan

    read = parse_problem_text if reader == "plain" else parse_problem_with_lark
    task = _part("task")  # built once, as a run builds it (composing the config is not a step of the stage)
    started = time.perf_counter()
    problems = task.problems(domain, mazes)
    written = time.perf_counter()
    _, results = _solve_rate(domain, problems, workers=0)
    planned = time.perf_counter()
    parsed = [read(p) for p in problems]
    done_reading = time.perf_counter()
    domain_parsed = parse_domain_text(domain)
    valid = sum(validate_plan(domain_parsed, p, r.plan).valid for p, r in zip(parsed, results) if r.solved)
    return {"write": written - started, "plan": planned - written, "read": done_reading - planned,
            "replay": time.perf_counter() - done_reading}, valid


def analysis_bench(symbols_json: Path, tmp: Path) -> None:
    """Sensitivity analysis on 25 and 200 mazes, sequential vs parallel; what pruning changes on a 50x50 maze."""
    import statistics
    from types import SimpleNamespace

    from grail.analysis.rules import domain_rules
    from grail.analysis.sensitivity import sensitivity_analysis
    from grail.analysis.optimization import run_analysis_stage
    from grail.pddl.fast_downward import clear_memo
    from grail.tools.compose import fast_downward
    from grail.tasks.maze import generate_mazes

    domain = _offline_domain(symbols_json, tmp)
    rules = domain_rules(domain)
    print(f"\nModel optimization: sensitivity analysis (every rule of {', '.join(rules)} removed in turn, "
          f"every maze replanned), llm=offline domain")
    print(f"  {'mazes':<12}{'planner calls':>14}{'sequential [s]':>16}{'parallel [s]':>14}{'speed-up':>10}")
    for n in (25, 200):
        problems = _maze_problems(generate_mazes(n=n, rows=10, cols=10, seed=0, min_distance=18), domain)
        baseline = fast_downward().solve_many(domain, problems, progress=False)
        names = [f"maze{i + 1:03d}" for i in range(n)]
        seconds = {}
        for workers in (1, 0):
            clear_memo()
            start = time.perf_counter()
            sensitivity_analysis(domain, problems, names, rules, rules, baseline, fast_downward(workers=workers), 500.0)
            seconds[workers] = time.perf_counter() - start
        print(f"  {f'{n} x 10x10':<12}{n * len(rules):>14}{seconds[1]:>16.1f}{seconds[0]:>14.1f}"
              f"{seconds[1] / seconds[0]:>9.2f}x")

    big = _maze_problems(generate_mazes(n=1, rows=50, cols=50, seed=0), domain)
    analysis = SimpleNamespace(often_share=0.9, never_share=0.0, ablate="all", penalty=5000.0, frequency_weight=1.0,
                               sensitivity_weight=1.0, sensitivity_scale="percent")
    objective = SimpleNamespace(name="compute_cost", max_cost_increase_pct=None)
    stage = run_analysis_stage(domain, big, None, fast_downward(workers=1), analysis, objective, tmp / "analysis_50",
                               task_names=["maze50x50"])
    pruned = stage.pruned_domain_text
    runs: dict[str, list] = {"full domain": [], "pruned": []}
    for _ in range(5):  # interleaved repeats: the same load on both, medians printed
        clear_memo()
        runs["full domain"].append(fast_downward(workers=1).solve(domain, big[0]))
        runs["pruned"].append(fast_downward(workers=1).solve(pruned, big[0]))
    print(f"\n  pruning on one 50x50 maze, objective compute_cost: removed {', '.join(stage.pruning.pruned) or 'nothing'}"
          f" (kept {', '.join(stage.pruning.kept)}); medians of 5 interleaved runs")
    print(f"  {'':<16}{'translate [s]':>14}{'ground actions':>16}{'search [s]':>12}{'plan length':>13}{'wall [s]':>10}")
    for label, results in runs.items():
        solved = [r for r in results if r.solved]
        if not solved:
            print(f"  {label:<16} not solved ({results[0].status})")
            continue
        print(f"  {label:<16}{statistics.median(r.translate_time_s for r in solved):>14.3f}"
              f"{statistics.median(r.ground_actions for r in solved):>16.0f}"
              f"{statistics.median(r.search_time_s for r in solved):>12.3f}{len(solved[0].plan):>13}"
              f"{statistics.median(r.wall_time_s for r in solved):>10.2f}")



def genplan_bench(symbols_json: Path, tmp: Path) -> None:
    """The generalized planner's accepted program vs Fast Downward on the same 1,000 10x10 mazes and one 50x50."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from grail.sandbox import runner as sandbox
    from grail.config import REPO_ROOT
    from grail.pddl.fast_downward import clear_memo
    from grail.tools.compose import fast_downward
    from grail.pddl.genplan import FUNCTION, judge, problem_data
    from grail.tasks.maze import generate_mazes
    from grail.pddl.validate import parse_domain_text, parse_problem_text, validate_plan

    domain = _offline_domain(symbols_json, tmp)
    planner = _part("planner", "planner=generalized")
    client = _part("llm", f"llm.cache_dir={tmp / 'genplan_cache'}", "progress=false")
    task = _part("task")
    training = task.problems(domain, task.training_instances(planner.n_training))
    synthesis = planner.synthesize(domain, training, client, REPO_ROOT / "prompts", tmp / "genplan")
    cores = planner.n_workers
    parsed_domain = parse_domain_text(domain)

    def race(problems: list[str], processes: tuple[int, ...]) -> tuple[dict, list, list, list]:
        """Wall times per planner and process count; the generalized and Fast Downward outcomes."""
        with ProcessPoolExecutor(max_workers=cores, mp_context=multiprocessing.get_context("spawn")) as pool:
            parsed = list(pool.map(parse_problem_text, problems, chunksize=max(1, len(problems) // (4 * cores))))
        calls = [problem_data(parsed_domain, p) for p in parsed]
        walls: dict[str, float] = {}
        for workers in processes:
            start = time.perf_counter()
            results = sandbox.run_calls(synthesis.program, FUNCTION, calls, planner.limits, "list_of_str", workers)
            walls[f"generalized planner, {workers} process(es)"] = time.perf_counter() - start
        clear_memo()
        start = time.perf_counter()
        fd = fast_downward(workers=max(processes)).solve_many(domain, problems, progress=False)
        walls[f"Fast Downward, {max(processes)} process(es)"] = time.perf_counter() - start
        outcomes = [judge(parsed_domain, p, r, planner.time_limit_s) for p, r in zip(parsed, results)]
        fd_valid = [r.solved and validate_plan(parsed_domain, p, r.plan).valid for p, r in zip(parsed, fd)]
        return walls, outcomes, fd, fd_valid

    n = 1000
    problems = _maze_problems(generate_mazes(n=n, rows=10, cols=10, seed=0, min_distance=18), domain)
    walls, outcomes, fd, fd_valid = race(problems, (1, cores) if cores > 1 else (1,))
    print(f"\nGeneralized planner vs Fast Downward (astar(hmax())) on the same {n} random 10x10 mazes; program "
          f"written by llm=offline, accepted after {synthesis.debug_rounds} debug round(s); {cores} cores")
    print(f"  {'planner':<36}{'wall [s]':>10}{'mazes/s':>10}")
    for label, wall in walls.items():
        print(f"  {label:<36}{wall:>10.2f}{n / wall:>10.1f}")
    ratio = walls[f"Fast Downward, {cores} process(es)"] / walls[f"generalized planner, {cores} process(es)"]
    print(f"  ratio generalized / Fast Downward (mazes/s, {cores} process(es) each): {ratio:.1f}x")
    gp_valid = sum(o.solved for o in outcomes)
    both = [(len(o.plan), len(r.plan)) for o, r, ok in zip(outcomes, fd, fd_valid) if o.solved and ok]
    excess = [g - f for g, f in both]
    print(f"  valid plans: generalized {gp_valid}/{n}, Fast Downward {sum(fd_valid)}/{n}; plan length equal to "
          f"Fast Downward's optimal on {sum(e == 0 for e in excess)}/{len(both)} mazes, mean excess "
          f"{sum(excess) / max(1, len(excess)):.2f} steps (max {max(excess, default=0)})")
    print("  (not counted above: parsing the PDDL problems into the program's plain-data input, and validation)")

    big = _maze_problems(generate_mazes(n=1, rows=50, cols=50, seed=0), domain)
    walls, (outcome,), (result,), fd_valid = race(big, (1,))
    gp_wall, fd_wall = walls["generalized planner, 1 process(es)"], walls["Fast Downward, 1 process(es)"]
    print(f"  one 50x50 maze: generalized {gp_wall:.2f} s wall (get_plan {outcome.time_s:.2f} s), "
          f"{'valid' if outcome.solved else 'NOT valid: ' + str(outcome.category)} plan of "
          f"{len(outcome.plan or ())} steps; Fast Downward {fd_wall:.2f} s wall, "
          f"{'valid' if fd_valid[0] else result.status} plan of {len(result.plan)} steps")


def cluster_bench(symbols_json: Path, tmp: Path) -> None:
    """An 8-job sweep (symbol stage, sampled candidates, ``llm=openai_compatible`` on the loopback
    server of :mod:`grail.tools.fault_server`): wall time with the joblib launcher (2 processes) vs a local Ray
    cluster (head + 1 worker node, 1 CPU each, hydra-ray-launcher), and the requests paid with no
    store vs one shared Redis store (then a rerun). Needs the ``cluster`` extra and redis-server."""
    from grail.tools.fault_server import API_KEY_ENV, DRILL_KEY, FaultServer
    from grail.tools.faults import drill_env, grail_command
    from grail.tools.local_cluster import RayCluster, redis_server

    grid = ("transform.k=3,10,30,100", "symbols.grounding.cell_size_m=1.0,0.5")
    rows: list[tuple[str, float, int]] = []
    with FaultServer() as server, redis_server(tmp / "redis") as redis_url:
        def sweep(name: str, outputs: str, *overrides: str, env: dict | None = None) -> None:
            before, start = server.count("chat"), time.perf_counter()
            cmd = grail_command(server.url, tmp / outputs, "tracking.enabled=false", *grid, *overrides, multirun=True,
                                figures=True)  # as measured before drills left the figures out
            proc = subprocess.run(cmd, env={**drill_env(), **(env or {})}, capture_output=True, text=True)
            if proc.returncode != 0:
                raise SystemExit(f"bench sweep {name!r} failed:\n{proc.stderr[-3000:]}")
            rows.append((name, time.perf_counter() - start, server.count("chat") - before))

        sweep("joblib, 2 processes, disk store", "joblib", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2")
        cluster = RayCluster({API_KEY_ENV: DRILL_KEY}, workers=1, cpus=1)
        try:
            ray = ("hydra/launcher=ray_cluster", f"hydra.launcher.ray.init.address={cluster.address}")
            redis = ("llm.store=redis", f"llm.redis_url={redis_url}")
            sweep("Ray, 2 nodes, no store", "ray_none", *ray, "llm.cache=false", env=cluster.env)
            sweep("Ray, 2 nodes, shared Redis store", "ray_redis", *ray, *redis, env=cluster.env)
            sweep("Ray, 2 nodes, shared Redis store, rerun", "ray_rerun", *ray, *redis, env=cluster.env)
        finally:
            cluster.stop()
    print("\nAn 8-job sweep (transform.k x cell size), symbol stage, 20 sampled prompts a job, loopback LLM server")
    print(f"  {'launcher and response store':<42}{'wall [s]':>10}{'requests paid':>15}")
    for name, wall, paid in rows:
        print(f"  {name:<42}{wall:>10.1f}{paid:>15d}")


def speed_bench(symbols_json: Path, tmp: Path) -> None:
    from grail.tools.speed import speed_bench as side_by_side

    side_by_side(symbols_json, tmp)


def scale_bench(symbols_json: Path, tmp: Path) -> None:
    from grail.tools.scale import scale_bench as an_hour_at_50_hz

    an_hour_at_50_hz(tmp)


def fresh_test_bench(symbols_json: Path, tmp: Path) -> None:
    from grail.tools.fresh_test import fresh_test_bench as clone_and_test

    clone_and_test(symbols_json, tmp)


def grounders_bench(symbols_json: Path, tmp: Path) -> None:
    from grail.tools.grounders import grounder_bench

    colour = _offline_domain(symbols_json, tmp, "color_maze_info.txt", "grail_color_maze")
    grounder_bench({"maze": _offline_domain(symbols_json, tmp), "color_maze": colour}, _part)


SECTIONS = {"speed": speed_bench, "validation": validation_bench, "analysis": analysis_bench,
            "genplan": genplan_bench, "scale": scale_bench, "cluster": cluster_bench, "fresh_test": fresh_test_bench,
            "grounders": grounders_bench}


def main() -> None:
    """``python -m grail.tools.bench [validation] [analysis] [genplan]``: the symbol stage, then the sections
    named (all by default)."""
    if len(sys.argv) > 2 and sys.argv[1] == "--worker":
        _worker(*sys.argv[2:])
        return
    # cluster (extras) and fresh_test (a whole make test) only on request
    chosen = sys.argv[1:] or [name for name in SECTIONS if name not in ("cluster", "fresh_test")]
    unknown = [name for name in chosen if name not in SECTIONS]
    if unknown:
        raise SystemExit(f"grail.tools.bench: unknown section {unknown[0]!r}; choose from: {', '.join(SECTIONS)}")
    printed = _Tee(sys.stdout)
    with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stdout(printed):
        symbols_json = symbol_stage_bench(Path(tmp))
        for name in chosen:
            SECTIONS[name](symbols_json, Path(tmp))
    _write_report(" ".join(sys.argv[1:]), printed.getvalue())


class _Tee(io.StringIO):
    """Prints as it goes (a bench takes minutes) and keeps what it printed for docs/benchmarks.md."""

    def __init__(self, terminal: TextIO) -> None:
        super().__init__()
        self.terminal = terminal

    def write(self, text: str) -> int:
        self.terminal.write(text)
        self.terminal.flush()
        return super().write(text)


def _write_report(sections: str, output: str) -> None:
    """The whole output, written only once every section ran (a failed bench leaves the last one whole)."""
    command = f"make bench SECTIONS=\"{sections}\"" if sections else "make bench"
    text = (f"# Benchmarks\n\nWhat `{command}` printed on a {os.cpu_count()}-core machine: every figure below "
            f"was measured in that one run.\n\n```\n{output.strip()}\n```\n")
    REPORT.parent.mkdir(parents=True, exist_ok=True)
    partial = REPORT.with_suffix(".md.tmp")
    partial.write_text(text)
    partial.replace(REPORT)
    print(f"\nwritten to {REPORT}")


if __name__ == "__main__":
    main()
