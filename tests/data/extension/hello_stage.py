"""A stage of one's own (tests/test_extending.py): it greets the grounded symbols by name.

One module and one YAML file (``conf/hello/default.yaml``): the module defines the stage, the
payload it makes and the schema of its settings; nothing in GRAIL names it. It runs as
``stages=[simulate,symbols,hello_stage.HelloStage]`` with this folder on ``PYTHONPATH`` and its
``conf/`` on Hydra's search path.
"""

from __future__ import annotations

from dataclasses import dataclass

from grail.config import bounded
from grail.stages.base import RunContext, StageResult
from grail.symbols.induction import SymbolsOutcome


@dataclass
class HelloConfig:
    greeting: str = bounded(non_empty=True)
    repeat: int = bounded(ge=1, le=10)


@dataclass
class HelloOutcome:
    lines: list[str]


class HelloStage:
    name = "hello"
    config_key = "hello"
    schemas = {"hello": HelloConfig}
    needs = (SymbolsOutcome,)
    makes = HelloOutcome

    def run(self, ctx: RunContext) -> StageResult:
        cfg = ctx.cfg.hello
        lines = [f"{' '.join([cfg.greeting] * cfg.repeat)}, {s.name}" for s in ctx.get(SymbolsOutcome).symbols]
        path = ctx.run_dir / "hello.txt"
        path.write_text("\n".join(lines) + "\n")
        return StageResult(HelloOutcome(lines), {"hello": path}, {"hello_symbols": float(len(lines))},
                           [f"hello: greeted {len(lines)} symbols"])
