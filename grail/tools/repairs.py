"""``make repairs``: start each feedback loop from a mistake nobody planted, and print what happened.

For every mutation of :mod:`grail.tools.mutations`, a loopback OpenAI-compatible server
(:class:`MutatingServer`, built on :class:`grail.tools.fault_server.FaultServer`) answers the loop's first
request with the offline responder's own reply broken by the mutation, and every later request
with the responder's reply to the conversation as it stands. GRAIL reaches it as it reaches any
server (``llm=openai_compatible``), so the responder meets the mistake only as its "earlier
reply" in the conversation, followed by the checker's feedback. The domain loop runs with the
default symbols of ``grail`` (move forward 0.15 m/s for 6.67 s, turns of pi/4 rad/s for 2 s), the
simulator's semantic check as a gate and Fast Downward on small mazes; the program loop runs
the generalized planner on its training mazes.

A row: the mutation, whether the checker caught it, the feedback's first line (for a semantic
disagreement, its first case), the repair rounds used and whether the loop ended with an
accepted domain or program; a loop that cannot repair ends with the one-line error it raised.

The corpus (``tests/data/corpus/``) holds first replies written by hand the way language models
err, none an edit of the responder's: each one is served as the first domain (or program) reply to
the real ``grail`` command (3 mazes, one driven), the later replies left to the responder. Its row
says whether the mistake was caught (by the loop's feedback, or by an outcome gate: exit 3), the
first line that named it, the rounds, whether the loop repaired it, and the command's exit code.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from grail.config import REPO_ROOT
from grail.errors import PlanningError
from grail.tools.fault_server import API_KEY_ENV, DRILL_KEY, FaultServer
from grail.offline.domain_skill import is_domain_request
from grail.offline.genplan_skill import is_code_request
from grail.offline.settings import message_text
from grail.tools.mutations import DOMAIN_MUTATIONS, PROGRAM_MUTATIONS, Mutation, program_reply

MAX_REPAIRS = 3


class MutatingServer(FaultServer):
    """A loopback OpenAI-compatible server whose answer to the first matching request is broken by ``mutate``.

    ``first(messages)`` says which request is the loop's first; its reply (the responder's own,
    accepted one) goes through ``mutate``. Every other request gets the responder's reply.
    """

    def __init__(self, first: Callable[[list[dict]], bool], mutate: Callable[[str], str]) -> None:
        super().__init__()
        self.first, self.mutate, self.mutated = first, mutate, 0

    def chat_reply(self, body: dict) -> tuple[dict, str]:
        reply, text = super().chat_reply(body)
        if self.first(body.get("messages") or []):
            text = self.mutate(text)
            reply["choices"][0]["message"]["content"] = text
            self.mutated += 1
        return reply, text


def first_domain_request(messages: list[dict]) -> bool:
    users = [message_text(m) for m in messages if m.get("role") == "user"]
    return len(users) == 1 and is_domain_request(users[0])


def first_code_request(messages: list[dict]) -> bool:
    users = [message_text(m) for m in messages if m.get("role") == "user"]
    return bool(users) and is_code_request(users[-1]) and not any(m.get("role") == "assistant" and "```python" in
                                                                    message_text(m) for m in messages)


def domain_of(reply: str) -> str:
    found = re.search(r"```pddl\s*\n(.*?)```", reply, re.DOTALL)
    if not found:
        raise ValueError("the responder's reply holds no ```pddl block")
    return found.group(1)


def program_of(reply: str) -> str:
    found = re.search(r"```python\s*\n(.*?)```", reply, re.DOTALL)
    if not found:
        raise ValueError("the responder's reply holds no ```python block")
    return found.group(1)


@dataclass
class Row:
    loop: str  # "domain" or "program"
    kind: str
    what: str
    caught: bool
    feedback: str  # the first line naming the mistake
    rounds: int
    repaired: bool
    error: str = ""  # the loop's one-line error when it ended without a result


def server_client(server: MutatingServer, cache_dir: Path):
    from grail.config import build
    from grail.tools.compose import compose

    os.environ.setdefault(API_KEY_ENV, DRILL_KEY)
    return build(compose("llm=openai_compatible", f"llm.api_base={server.url}", f"llm.cache_dir={cache_dir}",
                         "progress=false").llm)


def _first_named_line(feedback: str) -> str:
    lines = [line for line in feedback.splitlines() if line.strip()]
    if not lines:
        return ""
    return lines[0].split(", first: ")[-1] if lines[0].startswith("The semantic check") else lines[0]


def default_symbols():
    """The four symbols ``grail`` grounds by default, with their motor primitives (see the module docstring)."""
    from grail.symbols.grounding import ChannelStats, GroundedSymbol, MotorPrimitive, identifier

    def moving(name: str, channel: str, description: str, mean: float, unit: str, seconds: float, kind: str,
               step: str) -> GroundedSymbol:
        sign = "positive" if mean > 0 else "negative"
        meaning = f"{sign} {description}, about {abs(mean):.2f} {unit} (sd 0.02)"
        return GroundedSymbol(0, name, identifier(name), meaning, False, 100,
                              [ChannelStats(channel, description, unit, mean, 0.02, True)],
                              MotorPrimitive({channel: mean}, seconds, kind, step))

    still = GroundedSymbol(0, "stand still", "stand_still", "no motion: every velocity near zero", True, 100, [],
                           MotorPrimitive({}, 1.0, "null", "stand still for 1 s"))
    return [still,
            moving("move forward", "u", "x body axis linear velocity", 0.15, "m/s", 6.67, "translation", "one cell (1 m)"),
            moving("turn left", "wz", "z body axis angular velocity", 0.785, "rad/s", 2.0, "rotation", "a 90 degree turn"),
            moving("turn right", "wz", "z body axis angular velocity", -0.785, "rad/s", 2.0, "rotation",
                   "a 90 degree turn")]


def domain_row(mutation: Mutation, workdir: Path, max_repairs: int = MAX_REPAIRS, normalizing: bool = True) -> Row:
    """Run the domain loop from the mutated first reply (``normalizing``: as ``domain.normalize``)."""
    from grail.config import build
    from grail.domain.generation import domain_prompt, generate_domain
    from grail.stages.domain import SemanticGate
    from grail.templates import load_template
    from grail.tools.compose import PROMPTS, compose, drive

    symbols = default_symbols()
    cfg = compose("task.n=3", "task.rows=6", "task.cols=6", "task.min_distance=null")
    task, validator = build(cfg.task), build(cfg.validator)
    gate = SemanticGate.for_symbols([s for s in symbols if not s.is_null], drive())
    prompt = domain_prompt(load_template(PROMPTS, "domain.txt"), load_template(PROMPTS, task.human_info), symbols,
                           task.domain_name)
    server = MutatingServer(first_domain_request,
                            lambda reply: mutation.apply(domain_of(reply)))
    attempts = workdir / "domain_attempts"
    with server:
        client = server_client(server, workdir / "cache")
        try:
            result = generate_domain(client, prompt, load_template(PROMPTS, "domain_repair.txt"), symbols, task,
                                     validator, max_repairs, attempts, gates=[gate], normalizing=normalizing)
            first_errors, rounds, repaired, error = result.attempts[0].errors, result.repairs, True, ""
        except PlanningError as exc:
            first = attempts / "round0_errors.txt"
            first_errors = first.read_text() if first.is_file() else None
            rounds, repaired, error = max_repairs, False, str(exc)
    named = _first_named_line(first_errors or "") or _normalized(attempts)
    return Row("domain", mutation.kind, mutation.what, bool(first_errors), named,
               rounds, repaired, error)


def program_row(mutation: Mutation, workdir: Path, max_debug: int = MAX_REPAIRS) -> Row:
    """Run the generalized planner's dialogue from the mutated first program."""
    from grail.config import build
    from grail.tools.compose import PROMPTS, compose

    cfg = compose("planner=generalized", f"planner.max_debug={max_debug}", "planner.n_training=2",
                  "planner.time_limit_s=1.0", "planner.workers=1")
    planner, task = build(cfg.planner), build(cfg.task)
    from grail.offline.domain_skill import compose_domain  # the accepted default domain, as the domain loop gives it
    from grail.domain.generation import domain_prompt
    from grail.templates import load_template

    domain_text = compose_domain(domain_prompt(load_template(PROMPTS, "domain.txt"),
                                               load_template(PROMPTS, task.human_info), default_symbols(),
                                               task.domain_name))
    training = task.problems(domain_text, task.training_instances(2))
    server = MutatingServer(first_code_request,
                            lambda reply: program_reply(mutation.apply(program_of(reply))))
    out = workdir / "genplan"
    with server:
        client = server_client(server, workdir / "cache")
        try:
            synthesis = planner.synthesize(domain_text, training, client, PROMPTS, out)
            rounds, repaired, error = synthesis.debug_rounds, True, ""
        except PlanningError as exc:
            rounds, repaired, error = max_debug, False, str(exc)
    feedback = out / "round0_feedback.txt"
    text = feedback.read_text() if feedback.is_file() else ""
    first = next((line for line in text.splitlines() if line.startswith("Failure category:")), "")
    evidence = " ".join(line.strip() for line in text.split("Results on all training problems:")[0].splitlines()[2:]
                        if line.strip())
    return Row("program", mutation.kind, mutation.what, bool(text), f"{first} {evidence}".strip(), rounds, repaired,
               error)


def table(rows: list[Row], width: int = 110) -> str:
    """The rows as the README shows them."""
    def cut(text: str) -> str:
        return text if len(text) <= width else text[: width - 3] + "..."

    lines = ["| loop | mutation | caught | feedback (first line) | rounds | repaired |", "|---|---|---|---|---|---|"]
    for r in rows:
        outcome = "yes" if r.repaired else f"no: {cut(r.error)}"
        lines.append(f"| {r.loop} | {r.kind} | {'yes' if r.caught else 'no'} | {cut(r.feedback).replace('|', '/')} | "
                     f"{r.rounds} | {outcome.replace('|', '/')} |")
    caught = sum(r.caught for r in rows)
    repaired = sum(r.repaired for r in rows)
    lines += ["", f"{len(rows)} mutations: {caught} caught, {repaired} repaired within {MAX_REPAIRS} round(s)"]
    return "\n".join(lines)


REPORT = REPO_ROOT / "docs" / "repairs.md"  # the whole table; the README shows its totals
CORPUS = REPO_ROOT / "tests" / "data" / "corpus"  # first replies written by hand: domains/ and programs/
CLI_OVERRIDES = ("llm=openai_compatible", "symbols.candidates.policy=sample", "task.n=3", "execution.mazes=1",
                 "figures=false", "progress=false", "tracking.enabled=false")
PROGRAM_OVERRIDES = ("planner=generalized", f"planner.max_debug={MAX_REPAIRS}", "planner.workers=1")


@dataclass
class CorpusRow:
    loop: str  # "domain" or "program"
    entry: str  # the corpus file's name
    caught: bool  # by the loop's feedback at round 0, or by an outcome gate (exit 3)
    feedback: str  # the first line that named it
    rounds: int
    repaired: bool | None  # None: nothing was caught in the loop, so there was nothing to repair
    exit_code: int


def corpus_entries(loop: str) -> list[Path]:
    return sorted((CORPUS / ("domains" if loop == "domain" else "programs")).glob("*.txt"))


def corpus_row(loop: str, entry: Path, workdir: Path) -> CorpusRow:
    """Run ``grail`` with the corpus file ``entry`` as the first domain (or program) reply."""
    from grail.tools import faults

    text = entry.read_bytes().decode()
    first = first_domain_request if loop == "domain" else first_code_request
    command = [sys.executable, "-m", "grail", f"paths.outputs={workdir}", *CLI_OVERRIDES,
               *(PROGRAM_OVERRIDES if loop == "program" else ())]
    with MutatingServer(first, lambda _: text) as server:
        process = faults.start_grail([*command, f"llm.api_base={server.url}"], cwd=REPO_ROOT, env=faults.drill_env(),
                                     capture=True)
        _, stderr = process.communicate(timeout=900)
    folders = [p for p in (workdir / "runs").glob("*/*") if p.is_dir()]
    attempts = folders[0] / ("domain_attempts" if loop == "domain" else "genplan") if folders else workdir
    fed_back = attempts / ("round0_errors.txt" if loop == "domain" else "round0_feedback.txt")
    errors = [line for line in stderr.splitlines() if line.startswith("grail: error:")]
    if fed_back.is_file():
        feedback = _first_named_line(fed_back.read_text()) if loop == "domain" else _program_feedback(fed_back)
    else:
        feedback = errors[-1].removeprefix("grail: error: ") if errors else _normalized(attempts)
    accepted = folders and (folders[0] / ("domain.pddl" if loop == "domain" else "genplan/accepted_program.py")).is_file()
    rounds = max(0, len(list(attempts.glob("round*_reply.txt"))) - 1)
    return CorpusRow(loop, entry.name, fed_back.is_file() or process.returncode == 3, feedback, rounds,
                     bool(accepted) if fed_back.is_file() else None, process.returncode)


def _normalized(attempts: Path) -> str:
    """What normalisation did to the first reply, for a row the checker had nothing to say about."""
    steps = attempts / "round0_normalized.txt"
    return "normalised: " + "; ".join(line.removeprefix("- ") for line in steps.read_text().splitlines()) \
        if steps.is_file() else ""


def _program_feedback(path: Path) -> str:
    text = path.read_text()
    first = next((line for line in text.splitlines() if line.startswith("Failure category:")), "")
    evidence = " ".join(line.strip() for line in text.split("Results on all training problems:")[0].splitlines()[2:]
                        if line.strip())
    return f"{first} {evidence}".strip()


def corpus_table(rows: list[CorpusRow], width: int = 110) -> str:
    """The corpus rows as the README shows them."""
    def cut(text: str) -> str:
        return (text if len(text) <= width else text[: width - 3] + "...").replace("|", "/")

    lines = ["| loop | first reply | caught | first line naming it | rounds | repaired | exit |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        repaired = "n/a" if r.repaired is None else "yes" if r.repaired else "no"
        lines.append(f"| {r.loop} | {r.entry} | {'yes' if r.caught else 'no'} | {cut(r.feedback)} | "
                     f"{r.rounds} | {repaired} | {r.exit_code} |")
    for loop in ("domain", "program"):
        mine = [r for r in rows if r.loop == loop]
        if mine:
            lines.append(f"\n{loop}: {len(mine)} first replies, {sum(r.caught for r in mine)} caught "
                         f"({sum(r.exit_code == 3 for r in mine)} by an outcome gate), "
                         f"{sum(bool(r.repaired) for r in mine)} repaired, "
                         f"{sum(not r.caught and r.feedback.startswith('normalised') for r in mine)} fixed by "
                         f"normalisation, {sum(not r.caught and r.exit_code == 0 for r in mine)} passed (exit 0, "
                         "nothing caught)")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m grail.tools.repairs", description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", default=None, help="mutation kinds or corpus files to run (default: all)")
    parser.add_argument("--part", choices=("mutations", "corpus", "both"), default="both",
                        help="the mutations of the responder's replies, the hand-written corpus, or both")
    args = parser.parse_args(argv)
    os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    rows: list[Row] = []
    corpus: list[CorpusRow] = []
    with tempfile.TemporaryDirectory(prefix="grail-repairs-") as tmp:
        for loop, mutations, run in (("domain", DOMAIN_MUTATIONS, domain_row), ("program", PROGRAM_MUTATIONS, program_row)):
            for mutation in mutations if args.part != "corpus" else ():
                if args.only is None or mutation.kind in args.only:
                    rows.append(run(mutation, Path(tmp) / f"{loop}-{mutation.kind}"))
                    print(f"{loop} {mutation.kind}: {'repaired' if rows[-1].repaired else 'not repaired'}",
                          file=sys.stderr, flush=True)
        for loop in ("domain", "program") if args.part != "mutations" else ():
            for entry in corpus_entries(loop):
                if args.only is None or entry.name in args.only or entry.stem in args.only:
                    corpus.append(corpus_row(loop, entry, Path(tmp) / f"corpus-{loop}-{entry.stem}"))
                    print(f"corpus {loop} {entry.name}: exit {corpus[-1].exit_code}", file=sys.stderr, flush=True)
    text = "\n\n".join(part for part in (table(rows) if rows else "", corpus_table(corpus) if corpus else "") if part)
    print(text)
    if args.only is None and args.part == "both":
        REPORT.write_text(f"# make repairs\n\nThe full output of the last `make repairs` (`grail/tools/repairs.py`).\n\n{text}\n")
        print(f"\nwritten to {REPORT.relative_to(REPO_ROOT)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
