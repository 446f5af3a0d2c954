"""``make bench``: speed and memory of the pipeline, measured side by side in one run.

Each measurement runs in a fresh child process (so its peak memory is its own) on a fresh
outputs folder, with MLflow off (tracking is not part of the stage). Printed as tables with
the ratios that the targets ask for.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_COLD_S = 15.0
TARGET_WARM_S = 5.0


def _worker(outputs: str, *overrides: str) -> None:
    """Child process: compose the config, run the pipeline once, print one JSON line."""
    from hydra import compose, initialize_config_dir

    from grail import pipeline
    from grail.config import CONF_DIR, register_configs

    register_configs()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose("config", overrides=[f"paths.outputs={outputs}", "progress=false", "tracking.enabled=false",
                                           "experiment=symbols_only", *overrides])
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
    out = subprocess.run([sys.executable, "-m", "grail.bench", "--worker", str(outputs), *overrides],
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
    print("\nSymbol stage (simulate → transform → HDBSCAN → candidates → VSMA → grounding), llm=offline")
    stages = list(cold["stages"])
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
    return shared / "run" / "symbols.json"


def _offline_domain(symbols_json: Path, tmp: Path) -> str:
    """The domain the offline responder writes for these symbols (the pipeline's own prompt)."""
    from grail.config import REPO_ROOT
    from grail.llm.client import LLMClient
    from grail.pddl.domain import domain_prompt, extract_pddl
    from grail.symbols.grounding import load_symbols

    prompts = REPO_ROOT / "prompts"
    prompt = domain_prompt((prompts / "domain.txt").read_text(), (prompts / "maze_info.txt").read_text(),
                           load_symbols(symbols_json), "grail_maze")
    client = LLMClient("grail-offline/scripted", cache_dir=str(tmp / "domain_cache"), progress=False,
                       offline={"wrong_rate": 0.1, "seed": 0})
    return extract_pddl(client.complete([{"role": "user", "content": prompt}]).text)


def _solve_rate(domain: str, problems: list[str], workers: int) -> tuple[float, list]:
    from grail.pddl.fast_downward import FastDownward

    start = time.perf_counter()
    results = FastDownward(workers=workers).solve_many(domain, problems, progress=False)
    return len(problems) / (time.perf_counter() - start), results


def validation_bench(symbols_json: Path, tmp: Path) -> None:
    """Fast Downward on random mazes: mazes/s sequential vs parallel, a 50x50 maze, the 25-maze stage."""
    from grail.pddl.maze import generate_mazes
    from grail.pddl.stage import make_problems
    from grail.pddl.validate import parse_domain_text, parse_problem_text, validate_plan

    domain = _offline_domain(symbols_json, tmp)
    cores = os.cpu_count() or 1
    print(f"\nValidation with Fast Downward (astar(hmax())), domain written by llm=offline; {cores} cores")
    print(f"  {'mazes':<12}{'sequential [mazes/s]':>22}{'parallel [mazes/s]':>20}{'speed-up':>10}")
    for n in (25, 200):
        problems = make_problems(generate_mazes(n=n, rows=10, cols=10, seed=0, min_distance=18), domain, "grail_maze")
        seq, _ = _solve_rate(domain, problems, workers=1)
        par, results = _solve_rate(domain, problems, workers=0)
        solved = sum(r.solved for r in results)
        print(f"  {f'{n} x 10x10':<12}{seq:>22.1f}{par:>20.1f}{par / seq:>9.2f}x   ({solved}/{n} solved)")
    big = make_problems(generate_mazes(n=1, rows=50, cols=50, seed=0), domain, "grail_maze")
    _, (result,) = _solve_rate(domain, big, workers=1)
    print(f"  one 50x50 maze: {result.wall_time_s:.2f} s wall (translate {result.translate_time_s:.2f} s, "
          f"search {result.search_time_s:.2f} s, {result.ground_actions} ground actions, plan {len(result.plan)} steps)")
    mazes = generate_mazes(n=25, rows=10, cols=10, seed=0, min_distance=18)
    start = time.perf_counter()
    problems = make_problems(mazes, domain, "grail_maze")
    _, results = _solve_rate(domain, problems, workers=0)
    parsed = parse_domain_text(domain)
    valid = sum(validate_plan(parsed, parse_problem_text(p), r.plan).valid for p, r in zip(problems, results) if r.solved)
    stage = time.perf_counter() - start
    print(f"  whole validation stage, 25 mazes (write problems, plan in parallel, validate every plan): "
          f"{stage:.2f} s, {valid}/25 valid; target <= 10 s: {'met' if stage <= 10 else 'MISSED'}")


def main() -> None:
    if len(sys.argv) > 2 and sys.argv[1] == "--worker":
        _worker(*sys.argv[2:])
        return
    with tempfile.TemporaryDirectory() as tmp:
        symbols_json = symbol_stage_bench(Path(tmp))
        validation_bench(symbols_json, Path(tmp))


if __name__ == "__main__":
    main()
