"""PDDL model optimization (issue 5): frequency, sensitivity, ranking and pruning, on any domain.

The maze ranking is checked on the reference maze domain with random mazes, and end to end on
the domain the app itself writes (slow). The two classical domains in tests/data have rankings
reasoned out by hand:

- gripper (move, pick, drop; tasks: 2 balls, 1 ball already held, 4 balls). Without drop or
  without move no task can be solved; without pick only the already-held task can. So drop and
  move share the top sensitivity and drop, used more often (7 vs 5 uses), ranks first; pick is
  third. Every rule is needed, so neither objective prunes anything.
- blocks (pick-up, put-down, stack, unstack + admire, which no task needs; five 2-step tasks,
  each needing exactly two of the four classical rules). Removing stack breaks 4 tasks, unstack
  3, pick-up 2, put-down 1, admire 0: that is the ranking, and both objectives prune admire only.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from conftest import REPO, compose, on_warm_store, run_grail, run_main
import warm_python

from grail.analysis.frequency import class_rule, frequency_table
from grail.analysis.prune import choose_pruning
from grail.analysis.ranking import rank_rules
from grail.analysis.rules import domain_rules, without_rules
from grail.analysis.optimization import run_analysis_stage
from grail.errors import ConfigError, InputError
from grail.tools.compose import fast_downward
from grail.tasks.maze import generate_mazes, to_problem_pddl
from grail.pddl.usage import rule_usage
from grail.pddl.validate import declared_constants, parse_domain_text, validate_plan

DATA = Path(__file__).parent / "data"
MAZE_DOMAIN = (DATA / "maze_domain.pddl").read_text()


def _configs(*overrides: str):
    """The analysis and objective configs as the app composes them from conf/."""
    cfg = compose(*overrides)
    return cfg.analysis, cfg.objective


def _analyze(*args: str, outputs: Path) -> subprocess.CompletedProcess:
    """``grail-analyze`` as a user runs it, outputs under ``outputs``."""
    env = {**os.environ, "LITELLM_LOCAL_MODEL_COST_MAP": "True", "MPLBACKEND": "Agg"}
    return warm_python.run([sys.executable, "-m", "grail.commands.analyze", *args, f"paths.outputs={outputs}", "progress=false"],
                          cwd=REPO, env=env, timeout=300)


def _analyze_here(*args: str, outputs: Path) -> subprocess.CompletedProcess:
    """The same ``grail.commands.analyze.main`` in this process (conftest.run_main): what it prints, its exit code."""
    from grail.commands.analyze import main

    return run_main(main, [*args, f"paths.outputs={outputs}", "progress=false"])


# --- the paper's numbers -------------------------------------------------------------------------


def test_default_weights_and_scale_give_the_papers_fig10b_from_its_fig10a() -> None:
    """Fig. 10A (one maze) in, Fig. 10B out: sensitivity 16/40/1900, importance 18/45/1918."""
    analysis, _ = _configs()
    usage = rule_usage([["(turn_right)"] * 2 + ["(turn_left)"] * 5 + ["(move_forward)"] * 18],
                       ["turn_right", "turn_left", "move_forward"])
    frequency = frequency_table(usage, analysis.often_share, analysis.never_share)
    scenarios = pd.DataFrame({"total_actions": [25.0, 29.0, 35.0, 500.0], "solved": [1, 1, 1, 0]},
                             index=["baseline", "no turn_right", "no turn_left", "no move_forward"])
    ranking = rank_rules(frequency, scenarios, 1, analysis.frequency_weight, analysis.sensitivity_weight,
                         analysis.sensitivity_scale).set_index("rule")
    assert list(ranking.index) == ["move_forward", "turn_left", "turn_right"]
    assert ranking["frequency"].tolist() == [18, 5, 2]
    assert ranking["sensitivity"].round(6).tolist() == [1900, 40, 16]
    assert ranking["importance"].round(6).tolist() == [1918, 45, 18]


def test_default_classes_match_what_a_reader_calls_often_and_rarely() -> None:
    """The pipeline's mazes: move forward makes 456 of 592 steps (77 %), the turns 74 and 62."""
    plans = [["(move_forward)"] * 456 + ["(turn_left)"] * 74 + ["(turn_right)"] * 62]
    usage = rule_usage(plans, ["move_forward", "turn_left", "turn_right", "wait"])
    analysis, _ = _configs()
    table = frequency_table(usage, analysis.often_share, analysis.never_share)
    assert table["class"].to_dict() == {"move_forward": "often", "turn_left": "rarely", "turn_right": "rarely",
                                        "wait": "never"}
    assert class_rule(analysis.often_share, analysis.never_share, 4) == (
        "a rule is often used when it makes up at least 25.0% of all plan steps (an even split among the 4 rules), "
        "never used when it is in no plan, rarely used otherwise")


def test_frequency_classes_follow_the_thresholds() -> None:
    usage = rule_usage([["(a)"] * 9 + ["(b)"], ["(a)"] * 10], ["a", "b", "c"])
    table = frequency_table(usage, often_share=0.9, never_share=0.0)
    assert table["class"].to_dict() == {"a": "often", "b": "rarely", "c": "never"}
    assert table.loc["b", "share"] == pytest.approx(0.05)
    assert frequency_table(usage, often_share=0.99, never_share=0.06)["class"].to_dict() == {
        "a": "rarely", "b": "never", "c": "never"}
    with pytest.raises(ConfigError, match=r"analysis.never_share=0.5 must be below analysis.often_share=0.5"):
        frequency_table(usage, often_share=0.5, never_share=0.5)


def test_removing_a_rule_leaves_the_rest_of_the_domain_as_written() -> None:
    ablated = without_rules(MAZE_DOMAIN, ["turnleft"])
    assert domain_rules(ablated) == ["move", "turnright"]
    assert "; Turn 90 degrees counter-clockwise" in ablated  # comments and the other blocks are untouched
    assert "(:action turnleft" not in ablated and without_rules(MAZE_DOMAIN, []) == MAZE_DOMAIN
    with pytest.raises(InputError, match=r"the domain has no action 'fly' \(it has move, turnright, turnleft\)"):
        without_rules(MAZE_DOMAIN, ["fly"])


# --- the maze ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def maze_analysis(tmp_path_factory: pytest.TempPathFactory):
    mazes = generate_mazes(n=8, rows=10, cols=10, seed=0, min_distance=18)
    problems = [to_problem_pddl(m, "simple_maze", f"maze{i:03d}", domain_constants=declared_constants(MAZE_DOMAIN))
                for i, m in enumerate(mazes, start=1)]
    analysis, objective = _configs("objective=compute_cost", "analysis.ablate=all")  # move is "often": ablate it too
    planner = fast_downward()
    baseline = planner.solve_many(MAZE_DOMAIN, problems, progress=False)  # as the pipeline's domain stage hands them
    result = run_analysis_stage(MAZE_DOMAIN, problems, baseline, planner, analysis, objective,
                                tmp_path_factory.mktemp("maze"), task_names=[f"maze{i:03d}" for i in range(1, 9)])
    return result, problems, planner, analysis


def test_maze_ranking_move_first_then_the_turns_by_the_extra_cost_of_removing_them(maze_analysis) -> None:
    result, _, _, _ = maze_analysis
    ranking = result.ranking.set_index("rule")
    assert list(result.ranking["rule"])[0] == "move"
    assert ranking.loc["move", "tasks_failed_without"] == 8  # every maze unsolvable without it
    assert result.sensitivity.scenarios.loc["no move", "total_actions"] == 8 * 500
    turns = list(result.ranking["rule"])[1:]
    assert sorted(turns) == ["turnleft", "turnright"]
    assert ranking.loc[turns[0], "extra_cost"] > ranking.loc[turns[1], "extra_cost"] > 0
    assert (ranking.loc[turns, "tasks_failed_without"] == 0).all()
    baseline = result.sensitivity.scenarios.loc["baseline"]
    assert baseline["total_actions"] == baseline[["move", "turnleft", "turnright"]].sum()


def test_maze_compute_cost_prunes_the_least_important_turn_and_every_plan_still_validates(maze_analysis) -> None:
    result, problems, _, _ = maze_analysis
    least = result.ranking["rule"].iloc[-1]
    assert result.pruning.pruned == [least]
    pruned_text = (result.files["pruned_domain"]).read_text()
    assert domain_rules(pruned_text) == [r for r in ["move", "turnright", "turnleft"] if r != least]
    domain = parse_domain_text(pruned_text)
    assert all(validate_plan(domain, p, r.plan).valid for p, r in zip(problems, result.pruning.results))
    summary = result.summary
    assert summary.loc["mean ground actions", "after"] < summary.loc["mean ground actions", "before"]
    assert summary.loc["mean plan length", "after"] > summary.loc["mean plan length", "before"]
    assert summary.loc["plans valid (validator)", "after"] == 8
    for name in ("sensitivity", "ranking", "before_after", "summary", "ranking_figure", "before_after_figure"):
        assert result.files[name].stat().st_size > 0


def test_maze_planning_efficiency_keeps_every_rule_whose_removal_raises_cost(maze_analysis) -> None:
    result, problems, planner, analysis = maze_analysis
    _, objective = _configs()
    assert objective.name == "planning_efficiency"
    kept = choose_pruning(MAZE_DOMAIN, problems, result.ranking, result.sensitivity, result.baseline, planner,
                          objective.max_cost_increase_pct, analysis.penalty)
    assert kept.pruned == [] and sorted(kept.kept) == ["move", "turnleft", "turnright"]
    assert set(kept.steps["reason"].str.contains("no longer solved|total cost rises")) == {True}


# --- the classical domains, through grail-analyze --------------------------------------------------


def test_gripper_ranking_by_hand_and_nothing_pruned(tmp_path: Path) -> None:
    out = tmp_path / "gripper"
    run = _analyze_here(str(DATA / "gripper" / "domain.pddl"), str(DATA / "gripper"), "tracking.enabled=false",
                        "analysis.ablate=all", "-o", str(out), outputs=tmp_path)  # by hand: every rule removed in turn
    assert run.returncode == 0, run.stderr[-2000:]
    ranking = pd.read_csv(out / "analysis" / "fig10b_ranking.csv").set_index("rule")
    assert list(ranking.index) == ["drop", "move", "pick"]
    assert ranking["tasks_failed_without"].to_dict() == {"drop": 3, "move": 3, "pick": 2}
    assert ranking["frequency"].round(3).to_dict() == {"drop": 2.333, "move": 1.667, "pick": 2.0}
    assert set(ranking["decision"]) == {"keep"}
    assert "pruned: nothing; kept: drop, move, pick" in run.stdout


BLOCKS_RANKING = ["stack", "unstack", "pick-up", "put-down", "admire"]
BLOCKS_FAILED_WITHOUT = {"stack": 4, "unstack": 3, "pick-up": 2, "put-down": 1}


def test_blocks_ranking_by_hand_and_the_useless_action_pruned(tmp_path: Path) -> None:
    out = tmp_path / "blocks"
    run = _analyze(str(DATA / "blocks" / "domain.pddl"), str(DATA / "blocks"), "analysis.often_share=0.9", "-o",
                   str(out), outputs=tmp_path)  # by hand: every used rule rarely used, so ablated; admire never
    assert run.returncode == 0, run.stderr[-2000:]
    ranking = pd.read_csv(out / "analysis" / "fig10b_ranking.csv").set_index("rule")
    assert list(ranking.index) == BLOCKS_RANKING
    assert ranking["tasks_failed_without"].dropna().to_dict() == BLOCKS_FAILED_WITHOUT
    assert ranking.loc["admire", "class"] == "never"  # never used: not ablated by default, pruned after a replan
    assert ranking["decision"].to_dict() == {"stack": "keep", "unstack": "keep", "pick-up": "keep",
                                             "put-down": "keep", "admire": "prune"}
    assert domain_rules((out / "analysis" / "domain_pruned.pddl").read_text()) == [
        "pick-up", "put-down", "stack", "unstack"]
    assert "note: rule 'admire' is used by no plan of the 5 task(s): classed never used" in run.stdout
    _assert_logged_to_mlflow(tmp_path, out)


def test_blocks_compute_cost_with_every_rule_ablated_prunes_only_the_useless_action(tmp_path: Path) -> None:
    names = sorted(p.stem for p in (DATA / "blocks").glob("p*.pddl"))
    problems = [(DATA / "blocks" / f"{name}.pddl").read_text() for name in names]
    analysis, objective = _configs("analysis.ablate=all", "objective=compute_cost")
    result = run_analysis_stage((DATA / "blocks" / "domain.pddl").read_text(), problems, None, fast_downward(),
                                analysis, objective, tmp_path, task_names=names)
    ranking = result.ranking.set_index("rule")
    assert list(ranking.index) == BLOCKS_RANKING
    assert ranking["tasks_failed_without"].to_dict() == {**BLOCKS_FAILED_WITHOUT, "admire": 0}
    assert ranking.loc["admire", "sensitivity"] == 0
    assert result.pruning.pruned == ["admire"]
    assert all(v is not None and v.valid for v in result.validations)


def _assert_logged_to_mlflow(outputs: Path, out: Path) -> None:
    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{outputs}/mlflow.db")
    experiment = client.get_experiment_by_name("grail")
    (run,) = client.search_runs([experiment.experiment_id], filter_string=f"tags.run_dir = '{out}'")
    assert run.info.status == "FINISHED"
    assert run.data.metrics["analysis_rules_pruned"] == 1
    assert run.data.metrics["analysis_rank_stack"] == 1
    artifacts = {a.path for a in client.list_artifacts(run.info.run_id, "analysis")}
    assert {"analysis/fig10b_ranking.csv", "analysis/domain_pruned.pddl", "analysis/fig10c_before_after.png"} <= artifacts


# --- bad input -----------------------------------------------------------------------------------


def test_a_one_rule_domain_is_reported_and_kept(tmp_path: Path) -> None:
    domain = ("(define (domain lights) (:requirements :strips) (:predicates (lamp ?l) (on ?l))\n"
              "  (:action switch-on :parameters (?l) :precondition (lamp ?l) :effect (on ?l)))")
    problem = ("(define (problem two) (:domain lights) (:objects l1 l2) (:init (lamp l1) (lamp l2))"
               " (:goal (and (on l1) (on l2))))")
    analysis, objective = _configs("analysis.ablate=all", "objective=compute_cost")
    result = run_analysis_stage(domain, [problem], None, fast_downward(), analysis, objective, tmp_path)
    assert any("the domain has one rule ('switch-on')" in note for note in result.notes)
    assert result.pruning.pruned == [] and result.pruning.kept == ["switch-on"]
    assert result.sensitivity.scenarios.loc["no switch-on", "solved"] == 0
    assert result.ranking["rank"].tolist() == [1]


def test_a_problem_for_another_domain_is_left_out_and_the_rest_analysed(tmp_path: Path) -> None:
    files = [*sorted((DATA / "gripper").glob("p*.pddl")), DATA / "blocks" / "p01-onto-table.pddl"]
    analysis, objective = _configs("analysis.ablate=all")  # the ranking by hand: every rule removed in turn
    result = run_analysis_stage((DATA / "gripper" / "domain.pddl").read_text(), [f.read_text() for f in files], None,
                                fast_downward(), analysis, objective, tmp_path, task_names=[f.stem for f in files])
    assert result.notes == ["problem p01-onto-table left out: it is for domain blocks, not gripper"]
    assert result.tasks == [f.stem for f in files[:3]]
    assert list(result.ranking["rule"]) == ["drop", "move", "pick"]
    assert "problem p01-onto-table left out" in (tmp_path / "analysis" / "notes.txt").read_text()


@pytest.mark.parametrize("case, message", [
    ("unsolvable", r"no task is solved with the full domain \(1 unsolvable of 1\)"),
    ("duplicate", r"action name 'pick' is defined 2 times in the domain; each action needs its own name"),
])
def test_bad_input_stops_with_one_line_and_exit_code_2(tmp_path: Path, case: str, message: str) -> None:
    import re

    folder = tmp_path / "problems"
    folder.mkdir()
    if case == "unsolvable":  # a block on itself: no plan exists, even with every rule
        domain = DATA / "blocks" / "domain.pddl"
        (folder / "self.pddl").write_text("(define (problem self) (:domain blocks) (:objects a - block)"
                                          " (:init (handempty) (ontable a) (clear a)) (:goal (on a a)))")
    else:
        text = (DATA / "gripper" / "domain.pddl").read_text()
        pick, drop = text.index("  (:action pick"), text.index("  (:action drop")
        domain = tmp_path / "domain.pddl"
        domain.write_text(text[:drop] + text[pick:drop] + text[drop:])
        (folder / "p.pddl").write_text((DATA / "gripper" / "p02-already-held.pddl").read_text())
    run = _analyze_here(str(domain), str(folder), "tracking.enabled=false", "-o", str(tmp_path / "out"), outputs=tmp_path)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert re.search(message, lines[-1]) and lines[-1].startswith("grail-analyze: error: ")
    assert "Traceback" not in run.stderr


# --- end to end ----------------------------------------------------------------------------------


@pytest.mark.slow
def test_end_to_end_the_apps_own_maze_domain_ranks_move_forward_first(tmp_path: Path, warm_store: Path) -> None:
    on_warm_store(warm_store, tmp_path)  # the answers from the warm store: the test is about the analysis
    app = run_grail("execution.enabled=false", "tracking.enabled=false", "symbols.candidates.policy=sample", "figures=false",
                    outputs=tmp_path)
    assert app.returncode == 0, app.stderr[-3000:]
    (run_dir,) = [p for p in (tmp_path / "runs").glob("*/*") if p.is_dir()]
    run = _analyze(str(run_dir / "domain.pddl"), str(run_dir / "problems"), "objective=compute_cost",
                   "analysis.ablate=all", "tracking.enabled=false", "-o", str(tmp_path / "out"), outputs=tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    ranking = pd.read_csv(tmp_path / "out" / "analysis" / "fig10b_ranking.csv").set_index("rule")
    assert list(ranking.index)[0] == "move_forward"
    assert ranking.loc["move_forward", "tasks_failed_without"] == 25
    first_turn, second_turn = list(ranking.index)[1:]
    assert ranking.loc[first_turn, "extra_cost"] > ranking.loc[second_turn, "extra_cost"] > 0
    assert ranking["decision"].to_dict() == {"move_forward": "keep", first_turn: "keep", second_turn: "prune"}
