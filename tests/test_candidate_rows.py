"""Several observations per candidate request: every row still gets its own phrase, and a row an
answer misses is asked again on its own.

The fallback is tested against a real OpenAI-compatible HTTP server on loopback that answers the
way a weak model does (one phrase for everything, no row numbers), not against the responder.
"""

from __future__ import annotations

import json
import os
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import offline_client, server_client

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")

from grail.symbols.candidates import build_rows_prompt, generate_candidates, parse_rows_answer  # noqa: E402
from grail.templates import load_template  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
SINGLE = load_template(REPO / "prompts", "candidate.txt")
ROWS = load_template(REPO / "prompts", "candidate_rows.txt")
pytestmark = pytest.mark.filterwarnings("ignore:.*ReadOnly.*:UserWarning")  # litellm's pydantic schemas


def _motions(n_each: int = 30) -> tuple[pd.DataFrame, np.ndarray]:
    """Still, forward, left, right, in blocks of ``n_each`` rows."""
    rng = np.random.default_rng(3)
    u = np.concatenate([np.zeros(n_each), np.full(n_each, 0.3), np.zeros(2 * n_each)]) + rng.normal(0, 0.005, 4 * n_each)
    wz = np.concatenate([np.zeros(2 * n_each), np.full(n_each, 0.8), np.full(n_each, -0.8)]) + rng.normal(0, 0.005, 4 * n_each)
    table = pd.DataFrame({"t": np.arange(4 * n_each) / 20.0, "u": u, "wz": wz})
    return table, np.repeat(np.arange(4), n_each)


def test_answer_lines_are_read_per_row_and_doubtful_rows_left_out() -> None:
    answer = "Row 1: stand still\n**Row 2:** \"Move forward\"\n3. turn left\nRow 4: turn right\nRow 4: stop\nRow 9: idle\nRow 5:"
    assert parse_rows_answer(answer, [1, 2, 3, 4, 5]) == {1: "stand still", 2: '"Move forward"', 3: "turn left"}


def test_a_rows_prompt_shows_each_row_once_with_its_values() -> None:
    prompt = build_rows_prompt(ROWS, [(7, 0.3, {"u": 0.15, "wz": 0.0}), (8, 0.35, {"u": 0.0, "wz": -0.78})])
    assert "Row 7, Time 0.30:\n1) x body axis linear velocity: 0.1500,\n2) z body axis angular velocity: 0.0000" in prompt
    assert "Row 8, Time 0.35:\n1) x body axis linear velocity: 0.0000,\n2) z body axis angular velocity: -0.7800" in prompt
    assert prompt.count("right-handed") == 1  # the frame is stated once for all rows


def test_batched_rows_get_the_same_motions_as_rows_asked_one_by_one(tmp_path: Path) -> None:
    table, truth = _motions()
    rows = np.arange(len(table))
    batched_client = offline_client(tmp_path / "a")
    batched = generate_candidates(table, truth, batched_client, SINGLE, ["u", "wz"], rows, max_tokens=32,
                                  rows_per_request=25, rows_template=ROWS).table
    single = generate_candidates(table, truth, offline_client(tmp_path / "b"), SINGLE, ["u", "wz"], rows,
                                 max_tokens=32).table
    assert batched_client.stats()["calls"] == 5  # 120 rows, 25 a request
    assert list(batched["row"]) == list(rows + 1)
    from test_llm import judge  # keyword judge written in the tests, not the responder's vocabulary

    expected = {0: "still", 1: "forward", 2: "turn_left", 3: "turn_right"}
    assert [judge(p) for p in batched["candidate"]] == [expected[c] for c in truth]
    assert [judge(p) for p in single["candidate"]] == [expected[c] for c in truth]


class OnePhraseServer:
    """An OpenAI-compatible chat server on loopback that answers "go forward" to everything."""

    def __init__(self) -> None:
        self.prompts: list[str] = []
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args) -> None:
                pass

            def do_POST(self) -> None:
                body = json.loads(self.rfile.read(int(self.headers.get("Content-Length", 0))) or b"{}")
                server.prompts.append(body["messages"][-1]["content"])
                data = json.dumps({"id": "x", "object": "chat.completion", "created": 0, "model": body["model"],
                                   "choices": [{"index": 0, "finish_reason": "stop",
                                                "message": {"role": "assistant", "content": "go forward"}}],
                                   "usage": {"prompt_tokens": 50, "completion_tokens": 2, "total_tokens": 52}}).encode()
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()
        self.base = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"


def test_rows_a_weak_model_leaves_unanswered_are_asked_one_by_one(tmp_path: Path,
                                                                 caplog: pytest.LogCaptureFixture) -> None:
    table, truth = _motions(10)
    server = OnePhraseServer()
    try:
        client = server_client(server.base, tmp_path / "cache", "llm.model=openai/weak-model")
        out = generate_candidates(table, truth, client, SINGLE, ["u", "wz"], np.arange(40), max_tokens=32,
                                  rows_per_request=25, rows_template=ROWS).table
    finally:
        server.httpd.shutdown()
    several = [p for p in server.prompts if "one line per row" in p]
    single = sorted(int(p.split(",")[0].removeprefix("Row ")) for p in server.prompts if p not in several)
    assert len(several) == 2 and single == list(range(1, 41))  # 25 + 15 rows, then each row alone
    assert list(out["candidate"]) == ["go forward"] * 40  # each row has the phrase its own request got
    assert "40 of 40 rows were not answered (once, on a line of their own) by a several-row request" in caplog.text
