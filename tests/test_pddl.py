"""Planning groundwork: mazes, their PDDL problems, Fast Downward, the plan validator, rule usage."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from grail.errors import ConfigError, InputError, PlanningError
from grail.pddl.fast_downward import FastDownward, PlanResult, driver_path
from grail.tools.compose import fast_downward
from grail.tasks.maze import (
    DIRECTIONS,
    Maze,
    cell_name,
    generate_mazes,
    maze_from_json,
    maze_to_json,
    parse_cell_name,
    shortest_path_length,
    to_problem_pddl,
)
from grail.pddl.usage import TOTAL_ROW, rule_usage
from grail.pddl.validate import (
    declared_constants,
    parse_domain_text,
    parse_problem_text,
    validate_plan,
)

DOMAIN_PATH = Path(__file__).parent / "data" / "maze_domain.pddl"
DOMAIN_TEXT = DOMAIN_PATH.read_text()
DOMAIN_NAME = "simple_maze"
CONSTANTS = declared_constants(DOMAIN_TEXT)


def problem_text(maze: Maze, name: str = "maze") -> str:
    return to_problem_pddl(maze, DOMAIN_NAME, name, domain_constants=CONSTANTS)


@pytest.fixture(scope="module")
def planner() -> FastDownward:
    try:
        driver_path()
    except ConfigError as error:
        pytest.skip(str(error))
    return fast_downward(time_limit_s=20, workers=0)


@pytest.fixture(scope="module")
def solved_mazes(planner: FastDownward) -> tuple[list[Maze], list[str], list[PlanResult]]:
    mazes = generate_mazes(25, 10, 10, 0.3, seed=0)
    problems = [problem_text(maze, f"maze{i:02d}") for i, maze in enumerate(mazes)]
    return mazes, problems, planner.solve_many(DOMAIN_TEXT, problems, progress=False)


# -- mazes -----------------------------------------------------------------------------------


def test_mazes_are_seeded() -> None:
    assert generate_mazes(5, seed=3) == generate_mazes(5, seed=3)
    assert generate_mazes(5, seed=3) != generate_mazes(5, seed=4)
    assert generate_mazes(3, seed=3) == generate_mazes(5, seed=3)[:3]  # maze i does not depend on n


def test_mazes_are_solvable_with_open_distinct_far_apart_start_and_goal() -> None:
    mazes = generate_mazes(25, 10, 10, 0.3, seed=0)
    assert len(mazes) == 25 and len(set(mazes)) == 25
    for maze in mazes:
        assert (maze.rows, maze.cols) == (10, 10)
        assert len(maze.blocked) == 30
        assert maze.start != maze.goal
        assert maze.start not in maze.blocked and maze.goal not in maze.blocked
        assert maze.start_facing in DIRECTIONS
        distance = abs(maze.start[0] - maze.goal[0]) + abs(maze.start[1] - maze.goal[1])
        assert distance >= 9
        path = shortest_path_length(maze)
        assert path is not None and path >= distance


def test_min_distance_of_the_diameter_puts_start_and_goal_in_opposite_corners() -> None:
    for maze in generate_mazes(5, 10, 10, 0.3, seed=1, min_distance=18):
        assert {maze.start, maze.goal} in ({(0, 0), (9, 9)}, {(0, 9), (9, 0)})


def test_shortest_path_ignores_turns_and_sees_walls() -> None:
    open_maze = Maze(3, 3, frozenset(), (0, 0), (2, 2), "up")
    assert shortest_path_length(open_maze) == 4
    detour = Maze(3, 3, frozenset({(1, 0), (1, 1)}), (0, 0), (2, 0), "down")
    assert shortest_path_length(detour) == 6
    walled = Maze(3, 3, frozenset({(1, 2), (2, 1)}), (0, 0), (2, 2), "up")
    assert shortest_path_length(walled) is None


def test_bad_mazes_and_settings_are_refused() -> None:
    with pytest.raises(InputError, match="blocked"):
        Maze(3, 3, frozenset({(0, 0)}), (0, 0), (2, 2), "up")
    with pytest.raises(InputError, match="same cell"):
        Maze(3, 3, frozenset(), (1, 1), (1, 1), "up")
    with pytest.raises(InputError, match="start_facing"):
        Maze(3, 3, frozenset(), (0, 0), (2, 2), "north")
    with pytest.raises(ConfigError, match="blocked_fraction"):
        generate_mazes(1, blocked_fraction=1.0)
    with pytest.raises(ConfigError, match="no solvable"):
        generate_mazes(1, 10, 10, 0.9, max_attempts=20)


def test_maze_json_round_trip(tmp_path: Path) -> None:
    maze = generate_mazes(1, 6, 7, seed=5)[0]
    assert maze_from_json(maze_to_json(maze)) == maze
    path = tmp_path / "maze.json"
    path.write_text(maze_to_json(maze))
    assert maze_from_json(path) == maze
    with pytest.raises(InputError, match="lacks"):
        maze_from_json('{"rows": 3}')


def test_cell_names_are_one_based_two_digits() -> None:
    assert cell_name((0, 0)) == "cell0101"
    assert cell_name((9, 11)) == "cell1012"
    assert parse_cell_name("cell1012") == (9, 11)


# -- problems --------------------------------------------------------------------------------


def test_problem_uses_the_fixed_vocabulary() -> None:
    maze = Maze(2, 3, frozenset({(1, 1)}), (0, 0), (1, 2), "right")
    text = to_problem_pddl(maze, DOMAIN_NAME, "tiny")
    assert "cell0101 cell0102 cell0103 cell0201 cell0202 cell0203 - cell" in text
    assert "up right down left - direction" in text
    assert "(blocked cell0202)" in text and "(open cell0201)" in text
    assert text.count("(open ") + text.count("(blocked ") == 6
    # every in-grid neighbour pair in both directions, blocked neighbours included
    assert text.count("(adjacent ") == 2 * (2 * 2 * 3 - 2 - 3)
    assert "(adjacent cell0101 cell0102 right)" in text
    assert "(adjacent cell0102 cell0101 left)" in text
    assert "(adjacent cell0102 cell0202 down)" in text
    assert "(adjacent cell0202 cell0102 up)" in text
    assert "(at cell0101)" in text and "(facing right)" in text
    assert "(:goal (at cell0203))" in text
    untyped = to_problem_pddl(maze, DOMAIN_NAME, "tiny", typed=False, domain_constants=CONSTANTS)
    assert " - cell" not in untyped and "direction" not in untyped


def test_problem_parses_with_the_reference_domain() -> None:
    domain = parse_domain_text(DOMAIN_TEXT)
    assert CONSTANTS == {"up", "right", "down", "left"}
    for maze in generate_mazes(3, seed=2):
        problem = parse_problem_text(problem_text(maze))
        problem.check(domain)  # the pddl library's own type check against the domain
        assert len(problem.objects) == 100
        assert str(problem.domain_name) == DOMAIN_NAME


# -- Fast Downward ---------------------------------------------------------------------------


def test_fast_downward_solves_25_mazes_and_every_plan_validates(solved_mazes) -> None:
    mazes, problems, results = solved_mazes
    domain = parse_domain_text(DOMAIN_TEXT)
    assert [result.status for result in results] == ["solved"] * 25
    for maze, problem, result in zip(mazes, problems, results):
        assert result.cost == len(result.plan)
        assert result.ground_actions and result.ground_actions > 0
        assert result.translate_time_s is not None and result.search_time_s is not None
        assert all(step == step.lower() and ";" not in step for step in result.plan)
        moves = sum(step.startswith("(move ") for step in result.plan)
        assert moves >= shortest_path_length(maze)
        check = validate_plan(domain, problem, result.plan)
        assert check.valid, check.first_failure
        assert check.steps_applied == len(result.plan) and check.unmet_goals == ()


def test_parallel_results_keep_the_order_of_the_problems(planner: FastDownward, solved_mazes) -> None:
    _, problems, results = solved_mazes
    again = fast_downward(workers=1).solve(DOMAIN_TEXT, problems[7])
    assert again.plan == results[7].plan


def test_unparseable_domain_gives_error_with_informative_text(planner: FastDownward) -> None:
    problem = problem_text(generate_mazes(1)[0])
    unknown_predicate = DOMAIN_TEXT.replace("(open ?to))", "(free ?to))")
    result = planner.solve(unknown_predicate, problem)
    assert result.status == "error" and result.plan == ()
    assert "free" in result.error_text and "move" in result.error_text
    assert "[" not in result.error_text and "INFO" not in result.error_text  # no timing / log noise
    unbalanced = planner.solve(DOMAIN_TEXT.rstrip()[:-1], problem)
    assert unbalanced.status == "error" and "domain" in unbalanced.error_text
    assert "Missing ')'" in unbalanced.error_text
    assert "/tmp" not in unbalanced.error_text  # file names, not temporary paths


def test_unsolvable_problem_when_the_goal_is_walled_off(planner: FastDownward) -> None:
    maze = Maze(5, 5, frozenset({(3, 4), (4, 3)}), (0, 0), (4, 4), "up")
    assert shortest_path_length(maze) is None
    result = planner.solve(DOMAIN_TEXT, problem_text(maze))
    assert result.status == "unsolvable" and result.plan == ()


def test_plans_are_replayed_as_they_come_in_each_against_its_own_problem(planner: FastDownward) -> None:
    from grail.domain.generation import plan_and_validate

    walled = Maze(5, 5, frozenset({(3, 4), (4, 3)}), (0, 0), (4, 4), "up")
    mazes = [*generate_mazes(5, 6, 6, 0.3, seed=3), walled, *generate_mazes(2, 8, 8, 0.2, seed=4)]
    problems = [problem_text(maze, f"m{i}") for i, maze in enumerate(mazes)]
    results, checks = plan_and_validate(parse_domain_text(DOMAIN_TEXT), DOMAIN_TEXT, problems, planner)
    assert [r.solved for r in results] == [True] * 5 + [False] + [True] * 2
    assert checks[5] is None
    for problem, result, check in zip(problems, results, checks):
        if result.solved:  # the replay of this problem's own plan (another maze's plan would not reach its goal)
            assert check == validate_plan(DOMAIN_TEXT, problem, result.plan) and check.valid


def far_grid(side: int = 30) -> tuple[str, str]:
    """(domain, problem) texts of a side x side grid to cross from corner to corner: it translates in a
    blink, but A* with h^2 (``astar(hm(m=2))``) takes it many CPU seconds, however fast the grounder gets
    (an empty 99x99 maze under the default search came within a 1 s limit once the grounder was faster)."""
    cells = [(r, c) for r in range(side) for c in range(side)]
    adjacent = " ".join(f"(adj c{r}_{c} c{r + dr}_{c + dc})" for r, c in cells
                        for dr, dc in ((0, 1), (1, 0), (0, -1), (-1, 0)) if (r + dr, c + dc) in set(cells))
    domain = ("(define (domain grid) (:requirements :strips) (:predicates (at ?c) (adj ?a ?b))"
              " (:action move :parameters (?a ?b) :precondition (and (at ?a) (adj ?a ?b))"
              " :effect (and (at ?b) (not (at ?a)))))")
    problem = (f"(define (problem far) (:domain grid) (:objects {' '.join(f'c{r}_{c}' for r, c in cells)})"
               f" (:init (at c0_0) {adjacent}) (:goal (at c{side - 1}_{side - 1})))")
    return domain, problem


def test_tiny_time_limit_on_a_large_problem_is_a_timeout_not_an_exception() -> None:
    result = fast_downward(time_limit_s=1, search="astar(hm(m=2))").solve(*far_grid())
    assert result.status == "timeout"
    assert "hit its time limit" in result.error_text  # the CPU-time limit, not the wall-clock backstop


def test_a_search_past_its_cpu_time_limit_is_stopped_and_reported_as_a_timeout(tmp_path: Path) -> None:
    # The operating system's limit, set on the running search binary, must end it at one CPU second.
    from grail.pddl import fd_components
    from grail.pddl.fast_downward import _bin_folder, _result

    domain, problem = far_grid()
    (tmp_path / "domain.pddl").write_text(domain)
    (tmp_path / "problem.pddl").write_text(problem)
    pool = fd_components.translator_pool(_bin_folder(), 2048)
    translated, _ = pool.translate(tmp_path / "domain.pddl", tmp_path / "problem.pddl", tmp_path / "output.sas",
                                   60, 120, "grail", 100_000)
    assert translated is not None and translated.code == 0, translated
    searched = fd_components.search(_bin_folder() / "downward", "astar(hm(m=2))", tmp_path / "output.sas",
                                    time_limit_s=1, memory_mb=2048, backstop_s=60)
    assert searched is not None, "the wall-clock backstop had to kill it: the CPU-time limit did not hold"
    result = _result(searched.code, searched.stdout, searched.stderr, None, 0.0)
    assert result.status == "timeout", (searched.code, searched.stdout[-500:])


class _ImpatientFastDownward(FastDownward):
    @property
    def backstop_s(self) -> float:
        return 0.3


def test_wall_clock_backstop_kills_the_planner_and_reports_a_timeout() -> None:
    impatient = _ImpatientFastDownward(**{**vars(fast_downward()), "time_limit_s": 20, "search": "astar(hm(m=2))"})
    result = impatient.solve(*far_grid())
    assert result.status == "timeout" and "backstop" in result.error_text


def test_planner_settings_are_checked() -> None:
    with pytest.raises(ConfigError):
        fast_downward(time_limit_s=0)
    with pytest.raises(ConfigError):
        fast_downward(workers=-1)
    assert fast_downward(workers=3).n_workers == 3 and fast_downward().n_workers >= 1


# -- validator -------------------------------------------------------------------------------

LINE = Maze(1, 3, frozenset(), (0, 0), (0, 2), "up")  # cell0101 cell0102 cell0103, facing up


def test_validator_accepts_a_hand_made_plan_with_conditional_turns() -> None:
    plan = ["(turnright)", "(move cell0101 cell0102 right)", "(move cell0102 cell0103 right)"]
    result = validate_plan(DOMAIN_TEXT, problem_text(LINE), plan)
    assert result.valid and result.goal_reached and result.steps_applied == 3
    # turning left four times from up ends facing up again, so the move still fails
    spun = ["(turnleft)"] * 4 + ["(move cell0101 cell0102 right)"]
    assert "(facing right)" in validate_plan(DOMAIN_TEXT, problem_text(LINE), spun).first_failure


def test_validator_names_the_failing_step_and_precondition() -> None:
    plan = ["(move cell0101 cell0102 right)", "(move cell0102 cell0103 right)"]
    result = validate_plan(DOMAIN_TEXT, problem_text(LINE), plan)
    assert not result.valid and result.steps_applied == 0 and not result.goal_reached
    assert result.first_failure.startswith("step 1 (move cell0101 cell0102 right)")
    assert "precondition (facing right) is false" in result.first_failure


def test_validator_rejects_a_move_into_a_blocked_cell() -> None:
    maze = Maze(1, 3, frozenset({(0, 1)}), (0, 0), (0, 2), "right")
    result = validate_plan(DOMAIN_TEXT, problem_text(maze), ["(move cell0101 cell0102 right)"])
    assert not result.valid and "(open cell0102) is false" in result.first_failure


def test_validator_rejects_a_plan_that_misses_the_goal() -> None:
    plan = ["(turnright)", "(move cell0101 cell0102 right)"]
    result = validate_plan(DOMAIN_TEXT, problem_text(LINE), plan)
    assert not result.valid and result.first_failure is None
    assert result.steps_applied == 2 and not result.goal_reached
    assert result.unmet_goals == ("(at cell0103)",)


def test_validator_reports_unknown_actions_objects_and_bad_arity() -> None:
    problem = problem_text(LINE)
    assert "unknown action fly" in validate_plan(DOMAIN_TEXT, problem, ["(fly)"]).first_failure
    assert "unknown object cell0909" in validate_plan(
        DOMAIN_TEXT, problem, ["(move cell0101 cell0909 up)"]).first_failure
    assert "takes 3 argument(s)" in validate_plan(DOMAIN_TEXT, problem, ["(move cell0101)"]).first_failure
    assert "not of type direction" in validate_plan(
        DOMAIN_TEXT, problem, ["(move cell0101 cell0102 cell0103)"]).first_failure


FEATURES_DOMAIN = """
(define (domain features)
  (:requirements :strips :negative-preconditions :disjunctive-preconditions :equality
                 :conditional-effects)
  (:predicates (lit ?x) (linked ?x ?y) (alarm) (armed))
  ; untyped, with =, not and or in the precondition and not/or in an effect condition
  (:action toggle
    :parameters (?x ?y)
    :precondition (and (not (= ?x ?y)) (linked ?x ?y) (or (lit ?x) (not (alarm))))
    :effect (and (when (lit ?y) (not (lit ?y)))
                 (when (not (lit ?y)) (lit ?y))
                 (when (or (alarm) (not (armed))) (armed))))
  ; parameter-free, and written without :precondition (legal PDDL the pddl library needs help with)
  (:action raise-alarm
    :effect (alarm))
)
"""

FEATURES_PROBLEM = """
(define (problem features-1) (:domain features)
  (:objects a b c)
  (:init (lit a) (linked a b) (linked b c) (linked a a))
  (:goal (and (lit a) (lit b) (not (lit c)) (armed) (alarm))))
"""


def test_validator_supports_negation_equality_disjunction_and_conditional_effects() -> None:
    good = ["(toggle a b)", "(raise-alarm)"]
    result = validate_plan(FEATURES_DOMAIN, FEATURES_PROBLEM, good)
    assert result.valid, result
    # (= a a) makes (not (= ?x ?y)) fail
    same = validate_plan(FEATURES_DOMAIN, FEATURES_PROBLEM, ["(toggle a a)"])
    assert "(not (= a a)) is false" in same.first_failure
    # after the alarm, toggle b c needs (lit b), which now holds, so it applies; c lights up
    lit_c = validate_plan(FEATURES_DOMAIN, FEATURES_PROBLEM, ["(toggle a b)", "(raise-alarm)", "(toggle b c)"])
    assert lit_c.first_failure is None and lit_c.unmet_goals == ("(not (lit c))",)
    # alarm on and b dark: the disjunction fails and is named
    dark = validate_plan(FEATURES_DOMAIN, FEATURES_PROBLEM, ["(raise-alarm)", "(toggle b c)"])
    assert "(or (lit b) (not (alarm))) is false" in dark.first_failure


def test_conditional_effects_read_the_state_before_the_step() -> None:
    # toggle flips (lit b) once: the two whens are evaluated in the old state, not in sequence
    result = validate_plan(FEATURES_DOMAIN, FEATURES_PROBLEM, ["(toggle a b)", "(toggle a b)"])
    assert result.first_failure is None and "(lit b)" in result.unmet_goals


def test_parse_errors_are_one_line_planning_errors_with_a_position() -> None:
    limit_before = getattr(sys, "tracebacklimit", "unset")
    with pytest.raises(PlanningError) as caught:
        parse_domain_text(DOMAIN_TEXT.replace("(:action move", "(:action move :parameters (?x)"))
    message = str(caught.value)
    assert "\n" not in message and "line " in message and "column " in message
    assert "':parameters'" in message
    with pytest.raises(PlanningError, match="disjunctive-preconditions"):
        parse_domain_text(DOMAIN_TEXT.replace(":disjunctive-preconditions", ""))
    with pytest.raises(PlanningError, match="problem does not parse"):
        parse_problem_text("(define (problem p) (:domain d) (:init (at x))")
    assert getattr(sys, "tracebacklimit", "unset") == limit_before  # the parser's side effect undone


def test_declared_constants_reads_the_constants_block() -> None:
    text = "(define (domain d) (:types a b) (:constants x y - a z - (either a b) w) (:predicates (p)))"
    assert declared_constants(text) == {"x", "y", "z", "w"}
    assert declared_constants("(define (domain d) (:predicates (p)))") == frozenset()


# -- rule usage ------------------------------------------------------------------------------


def test_rule_usage_counts_every_step_and_keeps_unused_rules(solved_mazes) -> None:
    _, _, results = solved_mazes
    plans = [result.plan for result in results]
    table = rule_usage(plans, ["move", "turnleft", "turnright", "stop"])
    assert list(table.index) == ["move", "turnleft", "turnright", "stop", TOTAL_ROW]
    assert list(table.columns) == ["total", "max", "min", "mean", "std"]
    assert table.loc[TOTAL_ROW, "total"] == sum(len(plan) for plan in plans)
    assert table.loc[["move", "turnleft", "turnright"], "total"].sum() == table.loc[TOTAL_ROW, "total"]
    assert table.loc["stop"].tolist() == [0, 0, 0, 0.0, 0.0]
    assert table.loc[TOTAL_ROW, "mean"] == pytest.approx(sum(len(plan) for plan in plans) / 25)


def test_rule_usage_uses_the_population_standard_deviation() -> None:
    plans = [["(move a b up)"] * 18] * 24 + [["(move a b up)"] * 20]
    table = rule_usage(plans, ["move"])
    assert table.loc["move", "total"] == 452 and table.loc["move", "mean"] == pytest.approx(18.08)
    assert table.loc["move", "std"] == pytest.approx(0.3919, abs=1e-4)  # ddof=0
    assert rule_usage(plans, ["move"], ddof=1).loc["move", "std"] == pytest.approx(0.4)
    with pytest.raises(InputError, match="fly"):
        rule_usage([["(fly)"]], ["move"])


# -- successors and replay -------------------------------------------------------------------


def test_successors_lists_the_applicable_groundings_and_their_states() -> None:
    from grail.pddl.validate import replay, successors

    domain = parse_domain_text(DOMAIN_TEXT)  # parsed once: the pddl parser is the slow part
    centre = Maze(3, 3, frozenset({(1, 2)}), (1, 1), (0, 0), "up")  # cell0202, blocked cell0203
    problem = parse_problem_text(problem_text(centre))
    [(step, state)] = successors(domain, problem, "move")
    assert step == "(move cell0202 cell0102 up)"
    assert "(at cell0102)" in state and "(at cell0202)" not in state and "(facing up)" in state
    [(turn, turned)] = successors(domain, problem, "TurnLeft")  # names match case-insensitively
    assert turn == "(turnleft)" and "(facing left)" in turned and "(facing up)" not in turned
    facing_blocked = Maze(3, 3, frozenset({(1, 2)}), (1, 1), (0, 0), "right")
    assert successors(domain, problem_text(facing_blocked), "move") == []
    with pytest.raises(InputError, match="fly.*move, turnleft, turnright"):
        successors(domain, problem, "fly")
    # replay gives the same states step by step, initial state first
    states = replay(domain, problem, [step, "(turnleft)"])
    assert len(states) == 3 and states[1] == state and "(facing left)" in states[2]
    robot = replay(domain, problem, [step, "(turnleft)"], predicate="AT")  # only the robot's cell, each step
    assert robot == [frozenset(a for a in full if a.startswith("(at ")) for full in states]
    assert robot[1] == {"(at cell0102)"}
    with pytest.raises(PlanningError, match=r"step 1 \(move cell0202 cell0203 right\)"):
        replay(domain, problem, ["(move cell0202 cell0203 right)"])


def test_planning_without_a_rule_equals_planning_the_domain_without_it() -> None:
    """Removing a rule's operators from the translated task gives the same answers as removing the action."""
    from grail.analysis.rules import domain_rules, without_rules

    mazes = generate_mazes(n=6, rows=6, cols=6, seed=5)
    problems = [problem_text(m) for m in mazes]
    planner = fast_downward(workers=2)
    for rule in domain_rules(DOMAIN_TEXT):
        ablated = planner.solve_many(DOMAIN_TEXT, problems, progress=False, without=[rule])
        edited = planner.solve_many(without_rules(DOMAIN_TEXT, [rule]), problems, progress=False)
        assert [r.status for r in ablated] == [r.status for r in edited], rule
        assert [r.cost for r in ablated] == [r.cost for r in edited], rule
        assert all(rule not in " ".join(r.plan) for r in ablated if r.solved)
