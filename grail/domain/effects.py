"""What an action does to the world besides moving the robot: in the maze, nothing.

The simulator's maze is built once from the task's cells and its walls never move; what the robot
can change is where it is and where it faces. So every atom of the task's own vocabulary other than
the robot's (``open``, ``blocked``, ``adjacent``, a colour: the predicates the problems' initial
states hold) must come out of every step as it went in. A domain that predicts otherwise ("move
forward" that also opens the cell ahead) plans through walls, and its plans look shorter than
the robot can drive. Two checks use this: every plan a domain gets is replayed and its first step
that changes the world is named (:func:`plan_world_change`), and each action is tried from every
heading in small mazes where the cell two ahead is blocked (:func:`probe_world_changes`), so an
effect that no plan happened to use is found too.
"""

from __future__ import annotations

from collections.abc import Sequence

from pddl.core import Domain

from grail.errors import PlanningError
from grail.pddl.validate import declared_constants, parse_problem_text, replay, successors
from grail.tasks.grid import DIRECTIONS, OFFSETS, ROBOT_AT, Cell, cell_name
from grail.tasks.maze import Maze, to_problem_pddl

ROBOT_PREDICATES = frozenset({ROBOT_AT, "facing"})
_MAX_SHOWN = 4


def _predicate(atom: str) -> str:
    return atom.strip("()").split(" ", 1)[0]


def world_predicates(initial_state: frozenset[str]) -> frozenset[str]:
    """The predicates of the world the robot drives in: those the initial state holds, but the robot's."""
    return frozenset(_predicate(atom) for atom in initial_state) - ROBOT_PREDICATES


def changes(before: frozenset[str], after: frozenset[str], world: frozenset[str]) -> str | None:
    """The world atoms a step made true or false, in words (None: the world is as it was)."""
    made = sorted(a for a in after - before if _predicate(a) in world)
    unmade = sorted(a for a in before - after if _predicate(a) in world)
    if not made and not unmade:
        return None

    def shown(atoms: list[str]) -> str:
        return " ".join(atoms[:_MAX_SHOWN]) + (f" and {len(atoms) - _MAX_SHOWN} more" if len(atoms) > _MAX_SHOWN else "")

    parts = ([f"makes {shown(made)} true"] if made else []) + ([f"makes {shown(unmade)} false"] if unmade else [])
    return " and ".join(parts)


def _rule() -> str:
    return ("nothing the robot does opens, closes or moves a cell (the simulator's walls never move): only "
            "(at ...) and (facing ...) may change. Remove that effect.")


def plan_world_change(domain: Domain, problem_text: str, plan: Sequence[str], problem_name: str) -> str | None:
    """The first step of a plan that changes the world, as feedback (None: no step does)."""
    states = replay(domain, parse_problem_text(problem_text), plan)
    world = world_predicates(states[0])
    steps = [step for step in plan if step.strip() and not step.strip().startswith(";")]
    for number, (before, after, step) in enumerate(zip(states, states[1:], steps), start=1):
        changed = changes(before, after, world)
        if changed:
            return (f"Action {step.strip('() ').split(' ')[0]} changes the world: step {number} of the plan for "
                    f"problem {problem_name}, {step}, {changed}; {_rule()}")
    return None


def probe_mazes() -> list[tuple[str, Maze]]:
    """Per heading a 3x3 maze with the robot on an edge facing the centre, the cell beyond it blocked,
    and the open 3x3 maze with the robot at its centre: (what it is, in words; the maze)."""
    mazes = []
    for heading in DIRECTIONS:
        dr, dc = OFFSETS[heading]
        start: Cell = (1 - dr, 1 - dc)
        beyond: Cell = (1 + dr, 1 + dc)
        corners = {(0, 0), (0, 2), (2, 0), (2, 2)}
        mazes.append((f"from {cell_name(start)} facing {heading}, {cell_name((1, 1))} open ahead and "
                      f"{cell_name(beyond)} blocked beyond it",
                      Maze(3, 3, frozenset(corners | {beyond}), start, (1, 1), heading)))
    for heading in DIRECTIONS:
        mazes.append((f"from {cell_name((1, 1))} facing {heading} in the open maze",
                      Maze(3, 3, frozenset(), (1, 1), (0, 0), heading)))
    return mazes


def probe_world_changes(domain: Domain, domain_text: str, actions: Sequence[str]) -> list[str]:
    """Each action tried in :func:`probe_mazes`: one line per action and maze where it changes the world."""
    constants, typed = declared_constants(domain_text), bool(domain.types)
    lines = []
    for label, maze in probe_mazes():
        problem = parse_problem_text(to_problem_pddl(maze, str(domain.name), "world_probe", typed, constants))
        initial = replay(domain, problem, [])[0]
        world = world_predicates(initial)
        for action in actions:
            try:
                found = successors(domain, problem, action)
            except PlanningError:
                continue  # (an effect the validator cannot apply is the planner's and the validator's to report)
            for step, state in found:
                changed = changes(initial, state, world)
                if changed:
                    lines.append(f"{step} {label} {changed}")
                    break
    return lines


def probe_feedback(lines: Sequence[str]) -> str:
    """The feedback for world changes found by :func:`probe_world_changes`."""
    return (f"The domain's actions change the world in {len(lines)} case(s), first: {lines[0]}; {_rule()}\n"
            "Each action was tried from every heading in 3x3 mazes (the cell two ahead blocked, or all open); "
            "where it changes anything but the robot's cell and heading:\n" + "\n".join(f"- {line}" for line in lines))
