"""Stage ``analysis``: frequency, sensitivity (ablate and replan), ranking and pruning of the rules (Sec. 5.2).

The domain-general work is :func:`grail.analysis.optimization.run_analysis_stage`; this stage feeds it
the accepted domain, the task family's problems and the validator's optimal plans, and replans
the ablations with the validator.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from omegaconf import MISSING

from grail.analysis.optimization import AnalysisOutcome, run_analysis_stage
from grail.config.bounds import bounded
from grail.stages.base import RunContext, StageResult
from grail.stages.domain import DomainOutcome


@dataclass
class AnalysisConfig:
    """How the rules are ranked and which are ablated (``conf/analysis/``)."""

    enabled: bool = MISSING
    often_share: Optional[float] = bounded(gt=0, le=1)  # "often used" from this share of all steps; null = 1/(rules)
    never_share: float = bounded(ge=0, lt=1)  # a rule at or below this share of steps is "never used"
    ablate: str = bounded(choices=("rarely", "all"))  # which rules the sensitivity analysis removes
    penalty: float = bounded(gt=0)  # cost of a task that becomes unsolvable or times out
    frequency_weight: float = bounded(ge=0)
    sensitivity_weight: float = bounded(ge=0)
    sensitivity_scale: str = bounded(choices=("percent", "delta"))


@dataclass
class ObjectiveConfig:
    """What pruning optimizes (``conf/objective/``)."""

    name: str = bounded(choices=("planning_efficiency", "compute_cost"))
    max_cost_increase_pct: Optional[float] = bounded(ge=0)  # null = any increase; every task stays solvable


class AnalysisStage:
    name = "analysis"
    config_key = "analysis"
    schemas = {"analysis": AnalysisConfig, "objective": ObjectiveConfig}
    needs = (DomainOutcome,)
    makes = AnalysisOutcome

    def run(self, ctx: RunContext) -> StageResult:
        outcome = ctx.get(DomainOutcome)
        result: AnalysisOutcome = run_analysis_stage(
            outcome.domain.domain_text, outcome.problems, outcome.reference, ctx.part("validator"), ctx.cfg.analysis,
            ctx.cfg.objective, ctx.run_dir, ctx.progress, task_names=outcome.task.task_names(),
            figures=ctx.figures)
        lines = ["rule ranking (Fig. 10B):"]
        lines += ["  " + line for line in result.ranking.round(1).to_string(index=False, na_rep="–").splitlines()]
        lines.append(f"pruning: removed {', '.join(result.pruning.pruned) or 'nothing'}")
        return StageResult(result, {f"analysis_{k}": v for k, v in result.files.items()}, result.metrics, lines)


STAGE = AnalysisStage
