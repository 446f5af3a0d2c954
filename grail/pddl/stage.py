"""The rule-generation and validation stage: grounded symbols in, a checked PDDL domain out.

Order follows the paper's Figs. 5C and 7: the prompt from the symbols plus the human-provided
text → the LLM's domain → parse + Fast Downward on the random mazes (repairing with the errors)
→ every plan checked by the independent validator → rule-usage statistics (Fig. 9).
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import pandas as pd

from grail.pddl import maze as mazes_mod
from grail.pddl.domain import DomainResult, domain_prompt, generate_domain
from grail.pddl.fast_downward import PlanResult
from grail.pddl.usage import rule_usage
from grail.pddl.validate import ValidationResult, declared_constants, parse_domain_text, parse_problem_text, validate_plan
from grail.templates import load_template
from grail.symbols.grounding import GroundedSymbol

log = logging.getLogger(__name__)


@dataclass
class DomainStageResult:
    domain: DomainResult
    mazes: list[mazes_mod.Maze]
    problems: list[str]
    plans: list[PlanResult]
    validations: list[ValidationResult | None]
    usage: pd.DataFrame
    files: dict[str, Path] = field(default_factory=dict)

    @property
    def n_solved(self) -> int:
        return sum(1 for v in self.validations if v is not None and v.valid)


def make_problems(mazes: Sequence[mazes_mod.Maze], domain_text: str, domain_name: str) -> list[str]:
    """Problem files in the human-provided vocabulary; constants the domain declares are not re-declared."""
    constants = declared_constants(domain_text)
    typed = "(:types" in domain_text
    return [mazes_mod.to_problem_pddl(m, domain_name, f"maze{i + 1:03d}", typed=typed, domain_constants=constants)
            for i, m in enumerate(mazes)]


def run_domain_stage(symbols: Sequence[GroundedSymbol], client: Any, domain_cfg: Any, planner: Any,
                     prompts_dir: str | Path, run_dir: Path, progress: bool = False) -> DomainStageResult:
    """Generate (and repair) the domain, solve and validate every maze, count rule usage."""
    m = domain_cfg.mazes
    mazes = mazes_mod.generate_mazes(n=m.n, rows=m.rows, cols=m.cols, blocked_fraction=m.blocked_fraction,
                                     seed=m.seed, min_distance=m.min_distance, goal_facing=m.goal_facing)
    prompt = domain_prompt(load_template(prompts_dir, domain_cfg.prompt), load_template(prompts_dir, domain_cfg.human_info),
                           symbols, domain_cfg.domain_name)
    # The problems depend on the domain only through its declared constants and typing, which
    # the human-provided text fixes; they are written for each candidate domain as it comes.
    problems_for = _ProblemCache(mazes, domain_cfg.domain_name)
    result = generate_domain(client, prompt, load_template(prompts_dir, domain_cfg.repair_prompt), symbols,
                             problems_for, planner, domain_cfg.max_repairs, run_dir / "domain_attempts", progress)
    problems = problems_for(result.domain_text)
    domain = parse_domain_text(result.domain_text)
    validations = [validate_plan(domain, parse_problem_text(p), r.plan) if r.solved else None
                   for p, r in zip(problems, result.plans)]
    actions = [a.name for a in domain.actions]
    usage = rule_usage([r.plan for r, v in zip(result.plans, validations) if v is not None and v.valid], actions)
    usage.insert(0, "symbol", [_symbol_of(a, result.action_map) for a in usage.index])
    files = _write(run_dir, result, mazes, problems, validations, usage)
    return DomainStageResult(result, mazes, problems, result.plans, validations, usage, files)


class _ProblemCache:
    """Maze problems for a domain text, written once per distinct (constants, typing)."""

    def __init__(self, mazes: Sequence[mazes_mod.Maze], domain_name: str):
        self.mazes, self.domain_name = list(mazes), domain_name
        self._by_key: dict[tuple, list[str]] = {}

    def __call__(self, domain_text: str) -> list[str]:
        key = (declared_constants(domain_text), "(:types" in domain_text)
        if key not in self._by_key:
            self._by_key[key] = make_problems(self.mazes, domain_text, self.domain_name)
        return self._by_key[key]


def _symbol_of(action: str, action_map: dict[str, str]) -> str:
    if action == "total steps":
        return ""
    return next((s for s, a in action_map.items() if a.lower() == str(action).lower()), "")


def _write(run_dir: Path, result: DomainResult, mazes: Sequence[mazes_mod.Maze], problems: Sequence[str],
           validations: Sequence[ValidationResult | None], usage: pd.DataFrame) -> dict[str, Path]:
    files = {"domain": run_dir / "domain.pddl", "action_map": run_dir / "action_map.json",
             "usage": run_dir / "rule_usage.csv", "plans": run_dir / "plans.csv"}
    files["domain"].write_text(result.domain_text)
    files["action_map"].write_text(json.dumps(result.action_map, indent=2))
    usage.to_csv(files["usage"])
    problem_dir = run_dir / "problems"
    problem_dir.mkdir(exist_ok=True)
    rows = []
    for i, (maze, problem, plan, check) in enumerate(zip(mazes, problems, result.plans, validations), start=1):
        (problem_dir / f"maze{i:03d}.pddl").write_text(problem)
        (problem_dir / f"maze{i:03d}.json").write_text(mazes_mod.maze_to_json(maze))
        if plan.solved:
            (problem_dir / f"maze{i:03d}.plan").write_text("\n".join(plan.plan) + "\n")
        rows.append({"maze": i, "status": plan.status, "plan_length": len(plan.plan) if plan.solved else None,
                     "valid": bool(check and check.valid), "translate_time_s": plan.translate_time_s,
                     "search_time_s": plan.search_time_s, "wall_time_s": plan.wall_time_s,
                     "ground_actions": plan.ground_actions})
    pd.DataFrame(rows).to_csv(files["plans"], index=False)
    return files
