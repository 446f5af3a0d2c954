"""``grail-analyze DOMAIN_FILE PROBLEMS_DIR [key=value ...]``: the model optimization on any PDDL domain.

Runs usage, frequency, sensitivity, ranking and pruning (:func:`grail.analysis.optimization.run_analysis_stage`)
with Fast Downward on a domain file and every ``*.pddl`` problem in a folder, writes the tables
and figures to an output folder and logs them to MLflow. The overrides are those of the ``grail``
app (``analysis.*``, ``objective=``, ``planner.*``, ``tracking.*``, ``paths.*``) and are checked the
same way: a bad value stops with one line and exit code 2 before anything is written.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any, Sequence

from hydra.utils import instantiate
from omegaconf import OmegaConf

from grail.config import CONF_DIR, register_configs, validate
from grail.errors import GrailError, InputError
from grail.pddl.parse import (declare_requirements, parse_domain_text, read_pddl_file, requirement_refusal,
                              requirement_warning, undeclared_requirements)

EXIT_BAD_INPUT = 2


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="grail-analyze",
        description="Rank and prune the rules (actions) of a PDDL domain: frequency and sensitivity analysis "
                    "with Fast Downward on a folder of problems.")
    parser.add_argument("domain", type=Path, help="the PDDL domain file")
    parser.add_argument("problems", type=Path, help="a folder of PDDL problem files (*.pddl)")
    parser.add_argument("overrides", nargs="*",
                        help="config overrides, e.g. objective=compute_cost analysis.ablate=all")
    parser.add_argument("-o", "--output", type=Path, default=None,
                        help="output folder (default: <paths.outputs>/analyze/<date>/<time>)")
    parser.add_argument("--strict", action="store_true",
                        help="refuse PDDL that uses a feature (forall, exists, =, types, ...) without declaring its "
                             "requirement; by default it is read as declared, with a warning, as Fast Downward does")
    return parser


def compose_config(overrides: Sequence[str]) -> Any:
    """The ``grail`` config for these overrides, checked like the main app checks it."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from grail.commands.cli import precheck

    register_configs()
    precheck(overrides)
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=list(overrides))
    GlobalHydra.instance().clear()
    validate(cfg)
    return cfg


def read_inputs(domain_file: Path, problems_dir: Path) -> tuple[str, list[str], list[str]]:
    """The domain text, the problem texts and their names (file stems), sorted by file name."""
    if not domain_file.is_file():
        raise InputError(f"domain file {domain_file} does not exist (give a PDDL domain file)")
    if not problems_dir.is_dir():
        raise InputError(f"problems folder {problems_dir} is not a folder (give a folder of *.pddl problem files)")
    files = sorted(p for p in problems_dir.glob("*.pddl") if p.resolve() != domain_file.resolve())
    if not files:
        raise InputError(f"problems folder {problems_dir} holds no *.pddl file besides the domain")
    return read_pddl_file(domain_file), [read_pddl_file(p) for p in files], [p.stem for p in files]


def check_requirements(domain_text: str, problems: Sequence[str], names: Sequence[str],
                       strict: bool) -> tuple[str, list[str]]:
    """The domain text with the requirements it uses but does not declare added, and a warning for each file.

    With ``strict`` an undeclared requirement is an InputError instead. A text that does not
    parse is left as it is: the analysis reports it.
    """
    warnings = []
    missing = undeclared_requirements(domain_text)
    if missing:
        if strict:
            raise InputError(requirement_refusal(missing, "the domain"))
        warnings.append(requirement_warning(missing, "the domain"))
        domain_text = declare_requirements(domain_text, missing)
    try:
        declared = [str(r) for r in parse_domain_text(domain_text).requirements]
    except GrailError:
        return domain_text, warnings
    for name, text in zip(names, problems):
        missing = undeclared_requirements(text, "problem", declared)
        if missing and strict:
            raise InputError(requirement_refusal(missing, f"problem {name}"))
        if missing:
            warnings.append(requirement_warning(missing, f"problem {name}"))
    return domain_text, warnings


def analyze(domain_file: Path, problems_dir: Path, overrides: Sequence[str],
            output: Path | None = None, strict: bool = False) -> tuple[Any, str]:
    """Check the config and inputs, run the analysis, log it to MLflow.

    Returns the AnalysisOutcome (its ``files["folder"]`` is the output folder) and where the
    MLflow run is. ``strict``: refuse undeclared requirements (see :func:`check_requirements`).
    A failure after the output folder exists names the folder, which holds the notes so far.
    """
    from grail.analysis.optimization import run_analysis_stage, write_notes
    from grail.tracking.tracker import flatten

    from grail.analysis.frequency import check_thresholds
    from grail.analysis.rules import domain_rules

    cfg = compose_config(overrides)
    check_thresholds(cfg.analysis.often_share, cfg.analysis.never_share)
    domain_text, problems, names = read_inputs(domain_file, problems_dir)
    domain_text, warnings = check_requirements(domain_text, problems, names, strict)
    domain_rules(domain_text)  # a domain that does not parse or repeats an action name stops here
    for warning in warnings:
        print(f"grail-analyze: warning: {warning}", file=sys.stderr)
    planner = instantiate(cfg.validator)  # the analysis replans its ablations with the validator
    tracker = instantiate(cfg.tracking)
    out = Path(output) if output is not None else Path(cfg.paths.outputs) / "analyze" / time.strftime(
        "%Y-%m-%d/%H-%M-%S")
    out.mkdir(parents=True, exist_ok=True)
    settings = {"analysis": OmegaConf.to_container(cfg.analysis, resolve=True),
                "objective": OmegaConf.to_container(cfg.objective, resolve=True),
                "validator": OmegaConf.to_container(cfg.validator, resolve=True),
                "inputs": {"domain": str(domain_file), "problems": str(problems_dir), "n_problems": len(problems),
                           "strict": strict, "warnings": warnings}}
    (out / "config.yaml").write_text(OmegaConf.to_yaml(settings))
    tracker.start(flatten(settings), tags={"run_dir": str(out), "entry_point": "grail-analyze"})
    try:
        try:
            result = run_analysis_stage(domain_text, problems, None, planner, cfg.analysis, cfg.objective, out,
                                        cfg.progress, names)
        except GrailError as error:  # the stage wrote its notes so far: add the warnings, say where
            notes = out / "analysis" / "notes.txt"
            if warnings and notes.is_file():
                write_notes(notes.parent, [*warnings, *(line[2:] for line in notes.read_text().splitlines()
                                                        if line.startswith("- "))])
            raise type(error)(f"{error} (notes so far: {notes})" if notes.is_file() else str(error)) from None
        result.notes[:0] = warnings
        write_notes(out / "analysis", result.notes)
        tracker.log_metrics(result.metrics)
        tracker.log_artifacts(out)
        tracker.end("FINISHED")
    except BaseException:
        tracker.log_artifacts(out)
        tracker.end("FAILED")
        raise
    result.files["folder"] = out
    return result, tracker.link


def summary(result: Any, tracking_link: str) -> str:
    """What the terminal shows: the ranking, what was pruned, the before/after table, the notes."""
    import pandas as pd

    with pd.option_context("display.width", 160, "display.max_columns", 20):
        ranking = result.ranking[["rank", "rule", "class", "frequency", "sensitivity", "importance", "decision"]]
        scenarios = result.sensitivity.scenarios.to_string().splitlines()
        lines = ["", f"GRAIL analysis: {len(result.rules)} rule(s), {len(result.tasks)} task(s)",
                 "  sensitivity (Fig. 10A):", *("    " + s for s in scenarios),
                 "  ranking (Fig. 10B):", *("    " + s for s in ranking.round(2).to_string(index=False).splitlines()),
                 f"  pruned: {', '.join(result.pruning.pruned) or 'nothing'}; kept: {', '.join(result.pruning.kept)}",
                 "  before vs after pruning:", *("    " + s for s in result.summary.round(4).to_string().splitlines())]
    lines += [f"  note: {note}" for note in result.notes]
    lines += [f"  output folder: {result.files['folder']}", f"  MLflow: {tracking_link}"]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of ``grail-analyze`` and ``python -m grail.commands.analyze``."""
    args = _parser().parse_intermixed_args(argv)  # overrides may come before or after -o
    try:
        result, link = analyze(args.domain, args.problems, args.overrides, args.output, args.strict)
    except GrailError as exc:
        print(f"grail-analyze: error: {exc}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
    print(summary(result, link))


if __name__ == "__main__":
    main()
