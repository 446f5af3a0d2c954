"""A task family: the part of GRAIL that knows what the planning tasks are.

Everything the pipeline needs about its tasks comes from one object chosen by the ``task``
config group: the instances (random mazes, colour mazes, ...), how each becomes a PDDL problem
for a given domain, the human-provided text of the domain prompt, the words the domain checker
uses when no task can be planned, small training instances for the generalized planner, and the
figure of the plans. A new family is one module (here, or anywhere on ``sys.path``) that defines
its class and the dataclass of its settings (``schema``), plus one YAML file under ``conf/task/``
that names the class in ``_target_`` and states the values; the values are checked against the
schema before any work (:func:`grail.config.validate`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from functools import cached_property
from pathlib import Path
from typing import Any, ClassVar

from grail.pddl.validate import declared_constants, parse_domain_text, replay
from grail.tasks.grid import ROBOT_AT, Cell, cells_visited


class TaskFamily(ABC):
    """One family of grid tasks in the fixed vocabulary of :mod:`grail.tasks.grid`.

    Subclasses set ``schema``, ``domain_name``, ``human_info`` (a file under ``prompts/``) and
    ``problem_prefix`` and implement :meth:`_draw`, :meth:`problem`, :meth:`training_instances`,
    :meth:`instance_json` and :meth:`figure`.
    """

    schema: ClassVar[type]  # the dataclass (types, bounds) that the family's YAML values are checked against
    drivable: ClassVar[bool] = False  # instances are open/blocked mazes the simulator can build and drive
    domain_name: str
    human_info: str
    problem_prefix: str = "task"

    @cached_property
    def instances(self) -> list[Any]:
        """The evaluation instances, drawn once (seeded)."""
        return self._draw()

    @abstractmethod
    def _draw(self) -> list[Any]:
        """Draw the evaluation instances."""

    @abstractmethod
    def problem(self, instance: Any, name: str, typed: bool, constants: Sequence[str]) -> str:
        """One instance as a PDDL problem for a domain that is ``typed`` and declares ``constants``."""

    @abstractmethod
    def training_instances(self, n: int) -> list[Any]:
        """``n`` small instances from a stream no evaluation instance uses (generalized planner)."""

    @abstractmethod
    def instance_json(self, instance: Any) -> str:
        """The instance as JSON text (written next to its problem)."""

    @abstractmethod
    def figure(self, instances: Sequence[Any], paths: Sequence[Sequence[Cell]], path: Path) -> Path:
        """The instances with each plan's path (empty: no plan)."""

    def no_plan_feedback(self) -> str:
        """What the domain checker tells the LLM when no task has a plan."""
        return ("Fast Downward found no plan for any of the problems, although each has a solution; "
                "the actions' preconditions or effects are wrong.")

    def task_names(self, n: int | None = None) -> list[str]:
        count = len(self.instances) if n is None else n
        return [f"{self.problem_prefix}{i:03d}" for i in range(1, count + 1)]

    def problems(self, domain_text: str, instances: Sequence[Any] | None = None) -> list[str]:
        """The instances' problems for a domain text (its constants are not declared again)."""
        constants, typed = declared_constants(domain_text), "(:types" in domain_text
        if instances is not None:
            return [self.problem(inst, name, typed, constants)
                    for inst, name in zip(instances, self.task_names(len(instances)))]
        cache = self.__dict__.setdefault("_problems", {})
        if (constants, typed) not in cache:  # the problems depend on the domain only through these two
            cache[constants, typed] = [self.problem(inst, name, typed, constants)
                                       for inst, name in zip(self.instances, self.task_names())]
        return cache[constants, typed]

    def plan_cells(self, domain_text: str, problem_text: str, plan: Sequence[str]) -> list[Cell]:
        """The cells a plan passes through, by replaying it with the independent validator."""
        return cells_visited(replay(parse_domain_text(domain_text), problem_text, plan, predicate=ROBOT_AT))
