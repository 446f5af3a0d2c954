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
                                           *overrides])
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


def symbol_stage_bench() -> None:
    """Cold (empty response store) vs warm (every answer cached), and the per-cluster sample policy."""
    with tempfile.TemporaryDirectory() as tmp:
        shared = Path(tmp) / "shared"
        cold = _measure(shared)
        warm = _measure(shared)
        sample = _measure(Path(tmp) / "sample", "symbols.candidates.policy=sample")
    print("\nSymbol stage (simulate → transform → HDBSCAN → candidates → VSMA → grounding), llm=offline")
    stages = list(cold["stages"])
    print(f"  {'stage':<20}{'cold [s]':>10}{'warm [s]':>10}")
    for name in stages:
        print(f"  {name:<20}{cold['stages'][name]:>10.2f}{warm['stages'].get(name, 0):>10.2f}")
    print(f"  {'whole run':<20}{cold['wall_s']:>10.2f}{warm['wall_s']:>10.2f}"
          f"   warm/cold = {warm['wall_s'] / cold['wall_s']:.2f}")
    print(f"  {'LLM calls':<20}{cold['calls']:>10.0f}{warm['calls']:>10.0f}")
    print(f"  {'cache hits':<20}{cold['hits']:>10.0f}{warm['hits']:>10.0f}")
    print(f"  {'peak memory [MB]':<20}{cold['peak_rss_mb']:>10.0f}{warm['peak_rss_mb']:>10.0f}")
    print(f"  targets: cold <= {TARGET_COLD_S:.0f} s: {'met' if cold['wall_s'] <= TARGET_COLD_S else 'MISSED'};"
          f" warm <= {TARGET_WARM_S:.0f} s: {'met' if warm['wall_s'] <= TARGET_WARM_S else 'MISSED'};"
          f" warm makes no call: {'yes' if warm['calls'] == 0 else 'NO'}")
    agree = sample["symbols"] == cold["symbols"]
    print(f"\n  candidate policy: all = {cold['calls']:.0f} calls, sample = {sample['calls']:.0f} calls "
          f"({sample['calls'] / cold['calls']:.1%}); symbols agree: {'yes' if agree else 'no'}")
    print(f"    all:    {cold['symbols']}\n    sample: {sample['symbols']}")


def main() -> None:
    if len(sys.argv) > 2 and sys.argv[1] == "--worker":
        _worker(*sys.argv[2:])
        return
    symbol_stage_bench()


if __name__ == "__main__":
    main()
