"""What an action does to the world besides moving the robot: in the maze, nothing.

The simulator's maze is built once from the task's cells and its walls never move; what the robot
can change is where it is and where it faces. So every atom of the task's own vocabulary other than
the robot's (``open``, ``blocked``, ``adjacent``, a colour: the predicates the problems' initial
states hold) must come out of every step as it went in. A domain that predicts otherwise ("move
forward" that also opens the cell ahead) plans through walls, and its plans look shorter than
the robot can drive. Two checks use this: every plan a domain gets is replayed and its first step
that changes the world is named (:func:`plan_world_change`), and each action is tried from every
heading in small mazes where the cell two ahead is open or blocked (:func:`probe`), so an effect
that no plan happened to use is found too; there the robot's own cell and heading are compared with
where the robot's moves, as the simulator saw them, take it (a move that may also cross two cells).
"""

from __future__ import annotations

from collections.abc import Sequence

from pddl.core import Domain

from grail.errors import PlanningError
from grail.pddl.validate import declared_constants, parse_problem_text, replay, successors
from grail.tasks.grid import DIRECTIONS, OFFSETS, ROBOT_AT, Cell, cell_name
from grail.tasks.maze import Maze, Move, to_problem_pddl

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
    """Per heading two 3x3 mazes with the robot on an edge facing the centre: the two cells ahead open,
    then the one beyond the centre blocked (the corners blocked in both): (what it is, in words; the maze)."""
    mazes = []
    for blocked_beyond in (False, True):
        for heading in DIRECTIONS:
            dr, dc = OFFSETS[heading]
            start: Cell = (1 - dr, 1 - dc)
            beyond: Cell = (1 + dr, 1 + dc)
            corners = {(0, 0), (0, 2), (2, 0), (2, 2)}
            label = (f"from {cell_name(start)} facing {heading}, {cell_name((1, 1))} open ahead and {cell_name(beyond)} "
                     + ("blocked beyond it" if blocked_beyond else "open beyond it"))
            mazes.append((label, Maze(3, 3, frozenset(corners | ({beyond} if blocked_beyond else set())), start,
                                      (1, 1), heading)))
    return mazes


def _robot(state: frozenset[str]) -> tuple[str, str]:
    def only(predicate: str) -> str:
        return "+".join(sorted(a.strip("()").split(" ", 1)[1] for a in state if _predicate(a) == predicate)) or "none"

    return only(ROBOT_AT), only("facing")


def _allowed(maze: Maze, move: Move) -> tuple[tuple[str, str], list[set[tuple[str, str]]]]:
    """Where the robot ends when it makes ``move`` in ``maze``, and what a domain may predict for it: that
    end; or, with a blocked cell on the way, the robot where it stands, or the action not applicable."""
    passed = [(maze.start[0] + dr, maze.start[1] + dc) for dr, dc in move.path]
    if all(maze.is_open(cell) for cell in passed):
        end = (cell_name(passed[-1] if passed else maze.start), move.facing)
        return end, [{end}]
    stays = (cell_name(maze.start), maze.start_facing)
    return stays, [{stays}, set()]


def probe(domain: Domain, domain_text: str, actions: Sequence[str], moves: Sequence[Move] = ()) -> list[str]:
    """Each action tried in :func:`probe_mazes`: one line per action and maze where it changes the world,
    or where the robot's cell and heading it predicts are not those of the robot's observed ``moves``
    (the simulator's, from the centre of the open maze; an action not among them is not compared)."""
    constants, typed = declared_constants(domain_text), bool(domain.types)
    observed = {(m.action.lower(), m.heading): m for m in moves}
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
            changed = next(((step, c) for step, state in found if (c := changes(initial, state, world))), None)
            if changed:
                lines.append(f"{action} {label} {changed[1]} (the step {changed[0]}); {_rule()}")
                continue
            move = observed.get((action.lower(), maze.start_facing))
            predicted = {_robot(state) for _, state in found}
            if move is None:
                continue
            (cell, heading), allowed = _allowed(maze, move)
            if predicted in allowed:
                continue
            outcomes = (f"allows {len(predicted)} outcomes ({', '.join(f'{c} facing {h}' for c, h in sorted(predicted))})"
                        if len(predicted) > 1 else "is not applicable" if not predicted else
                        "predicts {} facing {}".format(*next(iter(predicted))))
            lines.append(f"{action} {label} {outcomes}; the robot, making the move the simulator saw its primitive "
                         f"make, ends in {cell} facing {heading}.")
    return lines


def probe_feedback(lines: Sequence[str]) -> str:
    """The feedback for what :func:`probe` found."""
    return (f"The domain's actions do what the robot does not in {len(lines)} case(s), first: {lines[0]}\n"
            "Each action was tried from every heading in 3x3 mazes, the robot on an edge facing the centre (the cell "
            "beyond it open, or blocked); where it changes the world, or ends elsewhere than the robot's own move "
            "(as the simulator drove it from the centre) takes it:\n" + "\n".join(f"- {line}" for line in lines))
