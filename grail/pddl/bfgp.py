"""BFGP++ (``planner=bfgp``): a best-first generalized planner from the field, against the LLM-written one.

BFGP++ (Segovia-Aguas, Jiménez, Jonsson) searches for a program over pointers to objects (set, inc,
test, goto and the domain's actions) that solves every training problem; the program then runs on
each evaluation problem. The ``up-bfgp`` wheel ships its binary (GPLv3): GRAIL runs it only as a
separate program, writing its input format itself (a ``domain.txt`` and numbered instances) and
reading back the plans it prints, which GRAIL's own validator then replays on the original domain.

BFGP++ takes STRIPS with negative preconditions, typed, and no conditional effects; its grounder also
crashes on a constant inside an action. :func:`compile_domain` writes the equivalent domain it can
take and says what it changed: each ``when`` of an action becomes an action of its own with the
condition as precondition (exact when no two conditions of one action hold at once, as with a
robot's one heading), and each constant an action names becomes a parameter pinned by a static
predicate the problems state. Plans come back in the original domain's terms.
"""

from __future__ import annotations

import importlib.util
import json
import re
import resource
import subprocess
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from pddl.core import Domain
from pddl.logic.base import And, Not
from pddl.logic.effects import When
from pddl.logic.predicates import Predicate
from pddl.logic.terms import Constant

from grail.config.bounds import bounded
from grail.errors import PlanningError
from grail.pddl.fast_downward import PlanResult
from grail.pddl.genplan import problem_data
from grail.pddl.planner import PlannerSession, Preparation
from grail.pddl.validate import _blank_comments, parse_domain_text, parse_problem_text, validate_plan


@dataclass(frozen=True)
class Literal:
    """``(predicate arg ...)`` or its negation; an argument is ``?variable`` or a constant."""

    predicate: str
    args: tuple[str, ...]
    positive: bool = True

    def pddl(self) -> str:
        atom = f"({' '.join((self.predicate, *self.args))})"
        return atom if self.positive else f"(not {atom})"

    def bfgp(self) -> str:
        return f"({self.predicate}({','.join(self.args)})={1 if self.positive else 0})"


@dataclass(frozen=True)
class StripsAction:
    """One action BFGP++ can take; ``source`` and the first ``n_source`` parameters name the original step."""

    name: str
    source: str
    n_source: int
    parameters: tuple[tuple[str, str], ...]  # (?variable, type)
    precondition: tuple[Literal, ...]
    effect: tuple[Literal, ...]


@dataclass
class CompiledDomain:
    """The domain as BFGP++ takes it, with what had to change (``changes``, empty when nothing did)."""

    name: str
    types: dict[str, str]  # type -> parent
    predicates: list[tuple[str, tuple[str, ...]]]  # name, argument types
    actions: list[StripsAction]
    pins: dict[str, str] = field(default_factory=dict)  # constant -> the static predicate naming it
    changes: list[str] = field(default_factory=list)
    constants: dict[str, str] = field(default_factory=dict)  # the domain's constants -> type

    def domain_txt(self) -> str:
        """BFGP++'s ``domain.txt``."""
        lines = [f"[DOMAIN]: {self.name}", "", "[TYPES]:", *(f"{t}:{p}" for t, p in self.types.items()), "",
                 "[FUNCTIONS]:"]
        counter = 0
        for name, types in self.predicates:
            args = ",".join(f"?x{counter + i}:{t}" for i, t in enumerate(types))
            counter += len(types)
            lines.append(f"{name}({args})")
        lines += ["", "[ACTIONS]:"]
        for action in self.actions:
            params = ",".join(f"{v}:{t}" for v, t in action.parameters)
            lines += [f"[ACTION]: {action.name}({params})", "[TYPE]: memory", "[PRECONDITIONS]:",
                      *(lit.bfgp() for lit in action.precondition), "[EFFECTS]:",
                      *(lit.bfgp() for lit in action.effect), ""]
        return _sanitise("\n".join(lines))

    def instance_txt(self, name: str, problem: list, order: Sequence[str] = ()) -> str:
        """One problem (:func:`grail.pddl.genplan.problem_data`) as a numbered BFGP++ instance.

        The objects come in ``order`` (as the domain and problem declare them, as BFGP++'s own translator
        writes them): a program's pointers start at each type's first object and step through the rest.
        """
        objects, init, goal = problem
        ranked = {o: i for i, o in enumerate(order)}
        objects = dict(sorted(objects.items(), key=lambda item: (ranked.get(item[0], len(ranked)), item[0])))
        init = [*init, *([pin, constant] for constant, pin in self.pins.items())]
        lines = [f"[INSTANCE]: {name}", f"[DOMAIN]: {self.name}", "", "[OBJECTS]:",
                 *(f"{o}:{t}" for o, t in objects.items()), "", "[INIT]:",
                 *(f"({atom[0]}({','.join(atom[1:])})=1)" for atom in init), "", "[GOAL]:",
                 *(f"({atom[0]}({','.join(atom[1:])})=1)" for atom in goal)]
        return _sanitise("\n".join(lines) + "\n")

    def pddl(self) -> str:
        """The equivalent domain in PDDL (what BFGP++ is given, for a reader and for Fast Downward)."""
        types = " ".join(f"{t} - {p}" if p != "object" else t for t, p in self.types.items())
        preds = " ".join(f"({n} {' '.join(f'?a{i} - {t}' for i, t in enumerate(ts))})".replace(" )", ")")
                         for n, ts in self.predicates)
        out = [f"(define (domain {self.name})", "  (:requirements :strips :typing :negative-preconditions)",
               f"  (:types {types})"]
        if self.constants:
            out.append(f"  (:constants {' '.join(f'{c} - {t}' for c, t in self.constants.items())})")
        out.append(f"  (:predicates {preds})")
        for a in self.actions:
            params = " ".join(f"{v} - {t}" for v, t in a.parameters)
            out += [f"  (:action {a.name}", f"    :parameters ({params})",
                    f"    :precondition (and {' '.join(lit.pddl() for lit in a.precondition)})",
                    f"    :effect (and {' '.join(lit.pddl() for lit in a.effect)}))"]
        return "\n".join(out) + ")\n"

    def original_step(self, step: str) -> str:
        """A plan step of the compiled domain as the step of the original domain it stands for."""
        words = step.strip().strip("()").split()
        action = next((a for a in self.actions if a.name == words[0]), None)
        if action is None:
            return step
        return "(" + " ".join([action.source, *words[1:1 + action.n_source]]) + ")"


def declared_order(domain_text: str, problem_text: str) -> list[str]:
    """The domain's constants and the problem's objects in the order the texts declare them."""
    names = []
    for text, section in ((domain_text, ":constants"), (problem_text, ":objects")):
        found = re.search(r"\(\s*" + section + r"\b([^()]*)\)", _blank_comments(text), re.IGNORECASE)
        if found:
            words = found.group(1).lower().split()
            names += [w for i, w in enumerate(words) if w != "-" and (i == 0 or words[i - 1] != "-")]
    return names


def _sanitise(text: str) -> str:
    return text.replace("-", "_")  # as BFGP++'s own translator writes names


def compile_domain(domain: Domain) -> CompiledDomain:
    """The equivalent STRIPS domain BFGP++ can take (see the module text); PlanningError for what has none."""
    types = {str(t).lower(): str(p).lower() if p else "object" for t, p in domain.types.items()}
    predicates = [(str(p.name).lower(), tuple(_type_of(t) for t in p.terms)) for p in domain.predicates]
    constants = {str(c.name).lower(): _type_of(c) for c in domain.constants}
    actions: list[StripsAction] = []
    changes: list[str] = []
    pins: dict[str, str] = {}
    for action in sorted(domain.actions, key=lambda a: str(a.name)):
        name = str(action.name).lower()
        params = tuple((f"?{str(v.name).lower()}", _type_of(v)) for v in action.parameters)
        pre = _literals(action.precondition, f"action {name}'s precondition")
        plain, whens = _effects(action.effect, name)
        variants = [(f"{name}", pre, plain)] if not whens else [
            (f"{name}_when{i}", pre + cond, plain + eff) for i, (cond, eff) in enumerate(whens, start=1)]
        if whens and plain and all(len(cond) == 1 for cond, _ in whens):
            variants.append((f"{name}_otherwise", pre + tuple(Literal(c[0].predicate, c[0].args, not c[0].positive)
                                                                for c, _ in whens), plain))
        if whens:
            changes.append(f"{name}: its {len(whens)} conditional effects became the actions "
                           f"{', '.join(v[0] for v in variants)} (the same domain while no two of its conditions hold "
                           "at once)")
        for variant, precondition, effect in variants:
            named = sorted({a for lit in precondition + effect for a in lit.args if not a.startswith("?")})
            extra, pinned = [], []
            for constant in named:
                if constant not in constants:
                    raise PlanningError(f"BFGP++ input: action {name} names {constant!r}, which is no constant "
                                        "of the domain")
                pins.setdefault(constant, f"is_{constant}")
                extra.append((f"?k_{constant}", constants[constant]))
                pinned.append(Literal(pins[constant], (f"?k_{constant}",)))
            rename = {c: f"?k_{c}" for c in named}
            actions.append(StripsAction(variant, name, len(params), params + tuple(extra),
                                        _renamed(precondition, rename) + tuple(pinned), _renamed(effect, rename)))
    if pins:
        predicates += [(pin, (constants[c],)) for c, pin in pins.items()]
        changes.append(f"the constants {', '.join(pins)} named inside actions became parameters pinned by the static "
                       f"predicates {', '.join(pins.values())} (BFGP++'s grounder crashes on a constant in an action)")
    return CompiledDomain(str(domain.name).lower(), types, predicates, actions, pins, changes, constants)


def _renamed(literals: tuple[Literal, ...], rename: dict[str, str]) -> tuple[Literal, ...]:
    return tuple(Literal(lit.predicate, tuple(rename.get(a, a) for a in lit.args), lit.positive) for lit in literals)


def _type_of(term) -> str:
    tags = sorted(str(t).lower() for t in term.type_tags)
    return tags[0] if tags else "object"


def _literal(formula, where: str) -> Literal:
    positive = not isinstance(formula, Not)
    atom = formula if positive else formula.argument
    if not isinstance(atom, Predicate):
        raise PlanningError(f"BFGP++ takes conjunctions of literals only; {where} has {formula}")
    args = tuple(str(t.name).lower() if isinstance(t, Constant) else f"?{str(t.name).lower()}" for t in atom.terms)
    return Literal(str(atom.name).lower(), args, positive)


def _literals(formula, where: str) -> tuple[Literal, ...]:
    if formula is None:
        return ()
    parts = formula.operands if isinstance(formula, And) else [formula]
    return tuple(_literal(part, where) for part in parts)


def _effects(formula, action: str) -> tuple[tuple[Literal, ...], list[tuple[tuple[Literal, ...], tuple[Literal, ...]]]]:
    """(unconditional literals, [(condition, effect)] of each ``when``)."""
    parts = formula.operands if isinstance(formula, And) else [] if formula is None else [formula]
    plain, whens = [], []
    for part in parts:
        if isinstance(part, When):
            whens.append((_literals(part.condition, f"a condition of {action}"),
                          _literals(part.effect, f"a conditional effect of {action}")))
        else:
            plain.append(_literal(part, f"action {action}'s effect"))
    return tuple(plain), whens


# -- the program ------------------------------------------------------------------------------


def binary() -> Path:
    """BFGP++'s binary as the up-bfgp wheel ships it (found without importing the wheel's code)."""
    spec = importlib.util.find_spec("up_bfgp")
    if spec is None or not spec.submodule_search_locations:
        raise PlanningError("planner=bfgp needs BFGP++: pip install -e '.[field]' (the up-bfgp wheel)")
    path = Path(next(iter(spec.submodule_search_locations))) / "bfgp_pp" / "main.bin"
    if not path.is_file():
        raise PlanningError(f"the up-bfgp wheel has no BFGP++ binary at {path}")
    return path


@dataclass(frozen=True)
class Run:
    """One call of the binary: its exit code, everything it printed, and its wall time."""

    code: int | None  # None: killed at the time limit
    output: str
    wall_s: float


def run_binary(args: Sequence[str], time_limit_s: float, memory_limit_mb: int) -> Run:
    """BFGP++ with ``args``, as a separate program bounded in wall time and address space."""
    limit = memory_limit_mb * 1024 * 1024

    def bound() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    started = time.perf_counter()
    with subprocess.Popen([str(binary()), *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          preexec_fn=bound, start_new_session=True) as process:
        try:
            output, _ = process.communicate(timeout=time_limit_s)
            return Run(process.returncode, output, time.perf_counter() - started)
        except subprocess.TimeoutExpired:
            process.kill()
            output, _ = process.communicate()
            return Run(None, output, time.perf_counter() - started)


_PROGRAM_LINE = re.compile(r"^\d+\. ")
EVALUATION_FUNCTIONS = ("lc", "ilc", "ed", "cwed", "hd", "chd", "jd", "nei", "mri", "mnl", "mll", "llc", "lmc", "mi",
                        "ac", "astar", "wastar")


@dataclass
class BFGPPlannerConfig:
    """BFGP++'s settings (conf/planner/bfgp.yaml)."""

    _target_: str = "grail.pddl.bfgp.BFGPPlanner"
    program_lines: int = bounded(ge=2, le=50)  # the program's length bound, its final ``end`` included
    extra_pointers: int = bounded(ge=0, le=8)  # pointers beyond the two per type BFGP++ always has
    n_training: int = bounded(ge=1, le=20)  # training problems, drawn by the task family (as the LLM planner's)
    synthesis_time_limit_s: float = bounded(gt=0)
    time_limit_s: float = bounded(gt=0, le=600)  # per evaluation problem: the program's run
    memory_limit_mb: int = bounded(ge=64, le=65536)
    evaluation_functions: list[str] = bounded(subset_of=EVALUATION_FUNCTIONS)  # empty: BFGP++'s own (ed, ilc)


class BFGPPlanner:
    """BFGP++ as a planner of the plan stage (``planner=bfgp``; conf/planner/bfgp.yaml).

    :meth:`prepare` compiles the domain (:func:`compile_domain`) and searches for a program of at most
    ``program_lines`` lines on the ``n_training`` training problems (``synthesis_time_limit_s``);
    :meth:`solve_many` runs the program on each problem, one binary call each (in turn), and GRAIL's validator
    replays every plan on the original domain. No program: every problem is ``failed`` with BFGP++'s
    own last lines as the reason.
    """

    name = "BFGP++"
    folder = "bfgp"
    schema = BFGPPlannerConfig

    def __init__(self, program_lines: int, extra_pointers: int, n_training: int, synthesis_time_limit_s: float,
                 time_limit_s: float, memory_limit_mb: int, evaluation_functions: Sequence[str]) -> None:
        self.program_lines, self.extra_pointers, self.n_training = program_lines, extra_pointers, n_training
        self.synthesis_time_limit_s, self.time_limit_s = synthesis_time_limit_s, time_limit_s
        self.memory_limit_mb = memory_limit_mb
        self.evaluation_functions = list(evaluation_functions)
        self.compiled: CompiledDomain | None = None
        self.domain_text = ""
        self.program: str | None = None
        self.synthesis_output = ""
        self.synthesis_time_s = 0.0

    @property
    def verdict(self) -> str:
        """BFGP++'s own words on the synthesis: its last meaningful line."""
        lines = [line for line in self.synthesis_output.splitlines() if line.startswith("[INFO]") or "ERROR" in line]
        found = next((line for line in lines if "SOLUTION" in line), None)
        if found:
            return found
        if self.program is None and not self.synthesis_output.strip():
            return "BFGP++ printed nothing"
        return lines[-1] if lines else self.synthesis_output.strip().splitlines()[-1]

    def prepare(self, domain_text: str, training_problems: Sequence[str], session: PlannerSession) -> Preparation:
        out_dir = session.out_dir
        out_dir.mkdir(parents=True, exist_ok=True)
        domain = parse_domain_text(domain_text)
        self.compiled, self.domain_text = compile_domain(domain), domain_text
        (out_dir / "compiled_domain.pddl").write_text(self.compiled.pddl())
        folder = out_dir / "training"
        folder.mkdir(exist_ok=True)
        (folder / "domain.txt").write_text(self.compiled.domain_txt())
        for i, text in enumerate(training_problems, start=1):
            (folder / f"{i}.txt").write_text(self.compiled.instance_txt(
                f"train{i}", problem_data(domain, parse_problem_text(text)), declared_order(domain_text, text)))
        args = ["-m", "synthesis", "-t", "cpp", "-f", f"{folder}/", "-l", str(self.program_lines),
                "-s", str(self.extra_pointers), "-o", str(out_dir / "program"), "-pgp", "True"]
        if self.evaluation_functions:
            args += ["-e", *self.evaluation_functions]
        run = run_binary(args, self.synthesis_time_limit_s, self.memory_limit_mb)
        self.synthesis_output, self.synthesis_time_s = run.output, run.wall_s
        (out_dir / "synthesis.log").write_text(run.output)
        program = out_dir / "program.prog"
        self.program = program.read_text() if run.code == 0 and program.is_file() else None
        if run.code is None:
            self.synthesis_output += (f"\n[GRAIL] stopped after {self.synthesis_time_limit_s:g} s "
                                      "(planner.synthesis_time_limit_s)")
        status = (f"a program of {len(self.program_lines_of())} lines" if self.program is not None
                  else f"no program ({self.verdict})")
        summary = [f"BFGP++: {status} from {len(training_problems)} training problems in {run.wall_s:.1f} s "
                   f"(at most {self.program_lines} lines, {self.extra_pointers} extra pointers)"]
        summary += [f"  BFGP++ input: {change}" for change in self.compiled.changes]
        (out_dir / "summary.json").write_text(json.dumps(
            {"program": self.program, "verdict": self.verdict, "synthesis_time_s": run.wall_s,
             "exit_code": run.code, "changes": self.compiled.changes}, indent=2))
        metrics = {"bfgp_program_found": float(self.program is not None), "bfgp_synthesis_time_s": run.wall_s}
        files = {"bfgp_compiled_domain": out_dir / "compiled_domain.pddl", "bfgp_synthesis_log": out_dir / "synthesis.log"}
        if self.program is not None:
            files["bfgp_program"] = program
        return Preparation(metrics, files, summary)

    def program_lines_of(self) -> list[str]:
        """The program's instructions, one a line (``0. move_forward(...)``)."""
        return [line for line in (self.program or "").splitlines() if _PROGRAM_LINE.match(line)]

    def solve_many(self, domain_text: str, problems: Sequence[str], progress: bool = False) -> list[PlanResult]:
        if self.compiled is None:
            raise PlanningError("BFGP++ has no compiled domain yet: prepare() it for the domain first")
        if self.program is None:
            return [PlanResult("failed", error_text=f"BFGP++ found no program: {self.verdict}") for _ in problems]
        domain = parse_domain_text(domain_text)
        return [self._solve(domain, text) for text in problems]  # (a run takes milliseconds: one at a time)

    def _solve(self, domain: Domain, problem_text: str) -> PlanResult:
        assert self.compiled is not None and self.program is not None
        problem = parse_problem_text(problem_text)
        with tempfile.TemporaryDirectory(prefix="grail-bfgp-") as tmp:
            folder = Path(tmp)
            (folder / "domain.txt").write_text(self.compiled.domain_txt())
            (folder / "1.txt").write_text(self.compiled.instance_txt(str(problem.name), problem_data(domain, problem),
                                                                     declared_order(self.domain_text, problem_text)))
            (folder / "program.prog").write_text(self.program)
            run = run_binary(["-m", "validation-prog", "-t", "cpp", "-f", f"{folder}/", "-p", str(folder / "program.prog"),
                              "-o", f"{folder}/", "-plans", "True", "-inf", "True"], self.time_limit_s,
                             self.memory_limit_mb)
            plan_file = folder / "plan.1"
            lines = plan_file.read_text().splitlines() if plan_file.is_file() else []
        if run.code is None:
            return PlanResult("timeout", wall_time_s=run.wall_s,
                              error_text=f"BFGP++'s program did not end within {self.time_limit_s:g} s")
        steps = tuple(self._step(line) for line in lines if line.strip() and not line.startswith(";"))
        check = validate_plan(domain, problem, steps)
        if check.valid:
            return PlanResult("solved", steps, len(steps), wall_time_s=run.wall_s)
        why = check.first_failure or f"goal atom(s) {', '.join(check.unmet_goals)} do not hold"
        tail = " ".join(line for line in run.output.splitlines() if line.startswith("[INFO]") or "ERROR" in line)[-300:]
        return PlanResult("failed", steps, wall_time_s=run.wall_s, exit_code=run.code,
                          error_text=f"BFGP++'s program gave no valid plan ({len(steps)} steps): {why}; BFGP++: {tail}")

    def _step(self, line: str) -> str:
        assert self.compiled is not None
        return self.compiled.original_step(line.strip().lower())
