"""Every first reply of the hand-written corpus is caught or harmless.

tests/data/corpus/ holds domains and programs written from scratch the way language models err
(none an edit of the offline responder's output). Each goes straight to what GRAIL judges it by:
a domain to the normaliser, the checker and the simulator's semantic gate; a program to the
sandbox on the training mazes. What passes must then be harmless by a yardstick GRAIL did not
make: every evaluation task solved, with plans as short as the fewest steps the robot's own
moves allow (a breadth-first search that reads no PDDL), never shorter. ``make repairs`` runs the
same corpus through the ``grail`` command (grail/tools/repairs.py).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from grail.domain.generation import check_domain
from grail.domain.normalize import normalize
from grail.domain.reference import nominal_moves
from grail.pddl.genplan import GeneralizedPlanner
from grail.pddl.validate import parse_domain_text, parse_problem_text
from grail.stages.domain import SemanticGate
from grail.tasks.maze import MazeTask
from grail.tools.compose import drive, fast_downward
from grail.tools.repairs import corpus_entries, default_symbols

TRAINING = MazeTask(n=3, rows=6, cols=6, blocked_fraction=0.3, min_distance=None, goal_facing=False, seed=0,
                    human_info="maze_info.txt", domain_name="grail_maze", training_size=6,
                    training_blocked_fraction=0.3)
EVALUATION = MazeTask(n=3, rows=10, cols=10, blocked_fraction=0.3, min_distance=18, goal_facing=False, seed=0,
                      human_info="maze_info.txt", domain_name="grail_maze", training_size=6,
                      training_blocked_fraction=0.3)
# the entries whose mistake is none, or one the loop fixes for free (normalisation)
HARMLESS_DOMAINS = {"11_formal_slips.txt", "12_stand_still.txt", "13_not_blocked.txt", "14_untyped.txt",
                    "21_lisp_fence.txt", "22_no_fence.txt", "23_uppercase.txt", "24_action_costs.txt", "25_adl.txt",
                    "26_forall_move.txt", "28_comment_quotes.txt", "29_en_dash.txt", "34_untyped_parameters.txt",
                    "35_with_example_problem.txt", "36_derived_free.txt", "02_domain_name.txt", "03_nbsp.txt",
                    "04_zero_width.txt", "05_missing_requirement.txt"}
HARMLESS_PROGRAMS = {"02_depth_first.txt", "05_no_parentheses.txt", "14_upper_case_steps.txt", "17_correct_bfs.txt"}


def reference(task: MazeTask) -> list[int | None]:
    primitives = {s.identifier: s.primitive for s in default_symbols() if s.primitive}
    return task.reference_lengths(nominal_moves(primitives, 1.0))


def test_the_corpus_is_large_enough() -> None:
    assert len(corpus_entries("domain")) >= 30 and len(corpus_entries("program")) >= 15


@pytest.mark.parametrize("entry", corpus_entries("domain"), ids=lambda p: p.stem)
def test_each_domain_is_caught_or_harmless(entry: Path) -> None:
    gate = SemanticGate.for_symbols(default_symbols(), drive())
    text = normalize(entry.read_bytes().decode(), "grail_maze").text
    validator = fast_downward(workers=2)
    checked = check_domain(text, TRAINING.problems(text), validator, default_symbols(), TRAINING, gates=[gate])
    if checked.errors is not None:
        assert entry.name not in HARMLESS_DOMAINS, checked.errors
        return
    assert entry.name in HARMLESS_DOMAINS
    results = validator.solve_many(text, EVALUATION.problems(text), progress=False)
    assert [len(r.plan) if r.solved else None for r in results] == reference(EVALUATION)


@pytest.mark.parametrize("entry", corpus_entries("program"), ids=lambda p: p.stem)
def test_each_program_is_caught_or_harmless(entry: Path) -> None:
    from grail.offline.domain_skill import compose_domain
    from grail.domain.generation import domain_prompt
    from grail.templates import load_template
    from grail.tools.compose import PROMPTS

    domain_text = compose_domain(domain_prompt(load_template(PROMPTS, "domain.txt"),
                                               load_template(PROMPTS, "maze_info.txt"), default_symbols(),
                                               "grail_maze"))
    domain = parse_domain_text(domain_text)
    program = re.search(r"```python\n(.*?)```", entry.read_text(), re.DOTALL).group(1)
    planner = GeneralizedPlanner(0, 2, 5.0, 1024, 1, "genplan_strategy.txt", "genplan.txt", "genplan_debug.txt")
    training = [parse_problem_text(p) for p in TRAINING.problems(domain_text, TRAINING.training_instances(2))]
    failed = [o for o in planner.solve(program, domain, training) if not o.solved]
    if not failed:  # passed its training: the evaluation mazes and the reference judge it (the outcome gates)
        outcomes = planner.solve(program, domain, [parse_problem_text(p) for p in EVALUATION.problems(domain_text)])
        lengths = [len(o.plan) if o.solved else None for o in outcomes]
        bounds = reference(EVALUATION)
        failed = [n for n, (length, bound) in enumerate(zip(lengths, bounds)) if length is None or length < bound]
    assert bool(failed) != (entry.name in HARMLESS_PROGRAMS), (entry.name, failed)
