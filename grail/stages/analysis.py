"""Stage ``analysis``: frequency, sensitivity (ablate and replan), ranking and pruning of the rules (Sec. 5.2).

The domain-general work is :func:`grail.analysis.optimization.run_analysis_stage`; this stage feeds it
the accepted domain, the task family's problems and the validator's optimal plans, and replans
the ablations with the validator.
"""

from __future__ import annotations

from grail.analysis.optimization import AnalysisOutcome, run_analysis_stage
from grail.stages.base import RunContext, StageResult
from grail.stages.domain import DomainOutcome


class AnalysisStage:
    name = "analysis"
    config_key = "analysis"
    needs = (DomainOutcome,)
    makes = AnalysisOutcome

    def run(self, ctx: RunContext) -> StageResult:
        outcome = ctx.get(DomainOutcome)
        result: AnalysisOutcome = run_analysis_stage(
            outcome.domain.domain_text, outcome.problems, outcome.reference, ctx.part("validator"), ctx.cfg.analysis,
            ctx.cfg.objective, ctx.run_dir, ctx.progress, task_names=outcome.task.task_names(),
            figures=ctx.figures)
        lines = ["rule ranking (Fig. 10B):"]
        lines += ["  " + line for line in result.ranking.round(1).to_string(index=False).splitlines()]
        lines.append(f"pruning: removed {', '.join(result.pruning.pruned) or 'nothing'}")
        return StageResult(result, {f"analysis_{k}": v for k, v in result.files.items()}, result.metrics, lines)


STAGE = AnalysisStage
