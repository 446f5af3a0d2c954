"""The LLM layer: cache keys, the offline scripted responder, and the client against a real HTTP server.

The HTTP tests run a small OpenAI-compatible server on 127.0.0.1 (http.server in a thread) and
drive it through LLMClient and litellm exactly as a real provider would be, so retries, time-outs,
key handling and accounting are tested on the wire, not on mocks.
"""

from __future__ import annotations

import asyncio
import collections
import json
import logging
import os
import subprocess
import sys
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import numpy as np
import pytest
from conftest import build_part, server_client

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")

from grail.errors import ConfigError, LLMError  # noqa: E402
from grail.llm.cache import ResponseStore, response_key  # noqa: E402
from grail.llm.client import LLMClient, LLMResponse  # noqa: E402
from grail.offline import provider, responder as offline_responder  # noqa: E402
from grail.offline.candidate_skill import classify_motion  # noqa: E402
from grail.offline.provider import OfflineProvider  # noqa: E402
from grail.offline.responder import OfflineResponder  # noqa: E402
from grail.offline.settings import OfflineSettings  # noqa: E402
from grail.trajectory import CHANNELS  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
# litellm builds pydantic schemas lazily and pydantic warns about its TypedDicts: not ours to fix.
pytestmark = pytest.mark.filterwarnings("ignore:.*ReadOnly.*:UserWarning")
KEY_ENV = "GRAIL_TEST_LLM_KEY"
SECRET = "sk-test-d0n0tl3ak-7f3a9c2e5b1d"


# --------------------------------------------------------------------------------------------- helpers


def candidate_prompt(row: int, time_s: float, readings: dict[str, float]) -> str:
    """A candidate prompt in the paper's Fig. 4A form, with numbered channel lines."""
    lines = [f"{i}) {CHANNELS[name].description}: {value:.4f}," for i, (name, value) in enumerate(readings.items(), 1)]
    lines[-1] = lines[-1].rstrip(",")
    return (
        f"Row {row}, Time {time_s:.2f}: Given:\n" + "\n".join(lines) + "\n\n"
        f"{len(lines) + 1}) Orient with a standard right-handed body-fixed coordinate system with an up-pointing z-axis.\n"
        "Give only a short (1-3 word) phrase that describes the action of the robot."
    )


def user(text: str) -> list[dict]:
    return [{"role": "user", "content": text}]


def judge(phrase: str) -> str:
    """What motion a phrase names, by keywords written here (independent of the responder's vocabulary)."""
    p = phrase.lower().strip(' ."\'')
    words = set(p.split())
    if words & {"strafe", "slide", "sidestep", "shift"} or p in ("move left", "move right"):
        return "strafe_left" if "left" in words else "strafe_right"
    if "counterclockwise" in p or (words & {"turn", "rotate", "spin", "pivot", "turning"} and "left" in words):
        return "turn_left"
    if "clockwise" in words or (words & {"turn", "rotate", "spin", "pivot", "turning"} and "right" in words):
        return "turn_right"
    if words & {"still", "stop", "stationary", "idle"} or "no movement" in p:
        return "still"
    if words & {"backward", "reverse", "back"}:
        return "backward"
    if words & {"forward", "advance", "straight"}:
        return "forward"
    return "other"


MOTIONS = {  # motion -> (channels shown, value generator)
    "forward": lambda rng: {"u": rng.uniform(0.2, 0.6), "wz": rng.uniform(-0.02, 0.02)},
    "backward": lambda rng: {"u": -rng.uniform(0.2, 0.6), "wz": rng.uniform(-0.02, 0.02)},
    "turn_left": lambda rng: {"u": rng.uniform(-0.01, 0.01), "wz": rng.uniform(0.3, 1.0)},
    "turn_right": lambda rng: {"u": rng.uniform(-0.01, 0.01), "wz": -rng.uniform(0.3, 1.0)},
    "still": lambda rng: {"u": rng.uniform(-0.01, 0.01), "wz": rng.uniform(-0.01, 0.01)},
    "strafe_left": lambda rng: {"u": 0.0, "v": rng.uniform(0.2, 0.5), "wz": 0.0},
    "strafe_right": lambda rng: {"u": 0.0, "v": -rng.uniform(0.2, 0.5), "wz": 0.0},
}


def prompts_for(motion: str, n: int, seed: int = 0) -> list[str]:
    rng = np.random.default_rng(seed)
    return [candidate_prompt(i + 1, i / 20, MOTIONS[motion](rng)) for i in range(n)]


@pytest.fixture
def responder() -> OfflineResponder:
    """A fresh responder installed in litellm, so a test can count the calls that reach it."""
    previous = provider.registered()
    fresh = provider.register(OfflineResponder())
    yield fresh
    if previous is not None:
        provider.register(previous)


def offline_client(tmp_path: Path, *overrides: str) -> LLMClient:
    """The client ``llm=offline`` builds (conf/llm/offline.yaml's responder settings), answers under tmp_path/cache."""
    return build_part("llm", f"llm.cache_dir={tmp_path / 'cache'}", "progress=false", *overrides)


# --------------------------------------------------------------------------------------------- cache


def test_cache_key_is_stable_across_processes_and_ignores_dict_order() -> None:
    messages = [{"role": "user", "content": "Row 1, Time 0.05: Given: ... ünïcode"}]
    params = {"temperature": 0.0, "max_tokens": 64, "offline": {"wrong_rate": 0.1, "seed": 0}}
    here = response_key("grail-offline/scripted", messages, params, 3)
    code = (
        "import json, sys; from grail.llm.cache import response_key; "
        "a = json.loads(sys.argv[1]); print(response_key(a[0], a[1], a[2], a[3])); "
        "print('litellm' in sys.modules)"
    )
    args = json.dumps(["grail-offline/scripted", messages, params, 3])
    for hashseed in ("1", "987"):  # Python's own hash() differs between these; the key must not
        out = subprocess.run([sys.executable, "-c", code, args], cwd=REPO, capture_output=True, text=True, check=True,
                             env={**os.environ, "PYTHONHASHSEED": hashseed}).stdout.split()
        assert out[0] == here
        assert out[1] == "False"  # the cache module does not drag litellm in
    reordered = {"offline": {"seed": 0, "wrong_rate": 0.1}, "max_tokens": 64, "temperature": 0.0}
    assert response_key("grail-offline/scripted", [{"content": messages[0]["content"], "role": "user"}], reordered, 3) == here
    assert response_key("grail-offline/scripted", messages, params, 4) != here
    assert response_key("grail-offline/scripted", messages, {**params, "temperature": 0.5}, 3) != here
    assert response_key("other/model", messages, params, 3) != here


def test_store_shared_between_processes(tmp_path: Path) -> None:
    store = ResponseStore(tmp_path / "store")
    store.put("k1", {"text": "turn left"})
    code = "import sys; from grail.llm.cache import ResponseStore; s = ResponseStore(sys.argv[1]); print(s.get('k1')['text']); s.put('k2', {'text': 'x'})"
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "store")], cwd=REPO, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "turn left"
    assert store.get("k2") == {"text": "x"}
    assert store.get("missing") is None


# --------------------------------------------------------------------------------------------- offline responder


def test_offline_reply_through_litellm_has_text_usage_and_zero_cost(tmp_path: Path, responder) -> None:
    import litellm

    prompt = candidate_prompt(17, 0.85, {"u": 0.4981, "wz": -0.0012})
    reply = litellm.completion(model="grail-offline/scripted", messages=user(prompt))
    assert reply.choices[0].message.content
    assert reply.usage.prompt_tokens == len(prompt.split())
    assert reply.usage.completion_tokens == len(reply.choices[0].message.content.split())
    assert responder.calls == 1
    client = offline_client(tmp_path, "llm.cache=false")
    answer = client.complete(user(prompt))
    assert answer.cost_usd == 0.0 and not answer.cached
    assert client.stats()["prompt_tokens"] == len(prompt.split())


def test_offline_answers_are_deterministic_and_follow_the_numbers(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    turns = [float(rng.uniform(0.3, 1.0)) for _ in range(60)]
    prompts = [candidate_prompt(i + 1, i / 20, {"u": 0.0, "wz": wz}) for i, wz in enumerate(turns)]
    first = [OfflineResponder().respond(user(p)) for p in prompts]
    again = [OfflineResponder().respond(user(p)) for p in prompts]
    assert first == again  # same prompt, same answer, in any responder instance
    via_litellm = [r.text for r in offline_client(tmp_path, "llm.cache=false").complete_many([user(p) for p in prompts])]
    assert via_litellm == first
    assert len(set(first)) > 1  # prompts that differ in their numbers get varied phrasings
    # Changing one number (same motion) re-draws the answer.
    bumped = [OfflineResponder().respond(user(candidate_prompt(i + 1, i / 20, {"u": 0.0, "wz": wz + 0.001})))
              for i, wz in enumerate(turns)]
    assert sum(a != b for a, b in zip(first, bumped)) >= 10
    # A different responder seed gives a different draw for the same prompts.
    other_seed = [OfflineResponder(seed=1).respond(user(p)) for p in prompts]
    assert sum(a != b for a, b in zip(first, other_seed)) >= 10


@pytest.mark.parametrize("motion", sorted(MOTIONS))
def test_offline_classifies_motion_correctly_in_most_samples(motion: str) -> None:
    answers = [OfflineResponder().respond(user(p)) for p in prompts_for(motion, 300, seed=sorted(MOTIONS).index(motion))]
    verdicts = collections.Counter(judge(a) for a in answers)
    assert verdicts[motion] / len(answers) >= 0.8, verdicts
    favourite, _ = collections.Counter(a.lower().strip(' ."') for a in answers).most_common(1)[0]
    assert judge(favourite) == motion  # a clear favourite phrase, and it is right (the paper's Fig. 5A)


def test_offline_right_hand_rule_and_all_six_channels() -> None:
    r = OfflineResponder(wrong_rate=0.0)
    six = {"u": 0.0, "v": 0.0, "w": 0.0, "wx": 0.0, "wy": 0.0, "wz": 0.7}  # +wz: counter-clockwise from above
    assert judge(r.respond(user(candidate_prompt(1, 0.05, six)))) == "turn_left"
    assert classify_motion({"u": 0.4, "wz": -0.5}) == "arc_forward_right"
    assert classify_motion({"u": 0.01, "v": 0.0, "wz": 0.03}) == "still"
    assert classify_motion({"w": 0.3}) == "ascend"


def test_offline_wrong_rate_is_respected(tmp_path: Path) -> None:
    prompts = prompts_for("forward", 600, seed=5) + prompts_for("turn_right", 600, seed=6)
    truth = ["forward"] * 600 + ["turn_right"] * 600
    for rate in (0.0, 0.25):
        r = OfflineResponder(wrong_rate=rate)
        wrong = np.mean([judge(r.respond(user(p))) != t for p, t in zip(prompts, truth)])
        sigma = np.sqrt(max(rate, 0.01) * (1 - rate) / len(prompts))
        assert abs(wrong - rate) < 4 * sigma + 0.005, (rate, wrong)
    # Through the client the setting comes from the config mapping and is part of the cache key.
    always_wrong = offline_client(tmp_path, "llm.offline.wrong_rate=1.0", "llm.offline.seed=0")
    replies = always_wrong.complete_many([user(p) for p in prompts[:40]])
    assert all(judge(x.text) != "forward" for x in replies)
    honest = offline_client(tmp_path, "llm.offline.wrong_rate=0.0", "llm.offline.seed=0")
    assert [x.cached for x in honest.complete_many([user(p) for p in prompts[:40]])] == [False] * 40


def test_offline_per_call_settings_are_checked() -> None:
    # The config's values are checked by the schema (tests/test_config.py); what a client sends
    # with each call is checked by the responder.
    with pytest.raises(ConfigError, match="wrong_rat"):
        OfflineSettings.from_dict({"wrong_rat": 0.1})


def test_the_offline_provider_serves_only_its_own_models(tmp_path: Path, responder) -> None:
    handle = OfflineProvider(wrong_rate=0.0, seed=0, domain_mistake="none", genplan_mistake="none")
    assert handle.serves("grail-offline/scripted") and not handle.serves("openai/gpt-4o")
    client = offline_client(tmp_path, "llm.model=openai/gpt-4o")  # llm=offline's settings, another provider's model
    assert client.offline is None  # settings of a provider that does not serve the model are not sent


def test_offline_unrecognised_prompt_fails_at_once_and_is_not_cached(tmp_path: Path, responder) -> None:
    client = offline_client(tmp_path)
    for attempt in (1, 2):
        with pytest.raises(LLMError, match="grail-offline/scripted.*no skill recognises"):
            client.complete(user("What is the capital of France?"))
        assert responder.calls == attempt  # not answered from the cache the second time
    assert client.stats()["calls"] == 2 and client.stats()["retries"] == 0 and client.stats()["errors"] == 2
    assert len(ResponseStore(tmp_path / "cache")) == 0


def test_skill_registry_is_extensible_and_a_failing_skill_is_not_retried(
    tmp_path: Path, responder, monkeypatch: pytest.MonkeyPatch
) -> None:
    class Echo:
        name = "echo"

        def __init__(self, settings: OfflineSettings) -> None:
            pass

        def matches(self, prompt_text: str) -> bool:
            return prompt_text.startswith("ECHO ")

        def answer(self, prompt_text: str, rng: np.random.Generator, conversation: list) -> str:
            return prompt_text[5:]

    class Broken(Echo):
        name = "broken"

        def matches(self, prompt_text: str) -> bool:
            return prompt_text.startswith("BREAK")

        def answer(self, prompt_text: str, rng: np.random.Generator, conversation: list) -> str:
            raise ValueError("bug in a skill")

    monkeypatch.setattr(offline_responder, "SKILLS", [*offline_responder.SKILLS, Echo, Broken])
    client = offline_client(tmp_path, "llm.backoff_s=5.0")
    assert client.complete(user("ECHO hello there")).text == "hello there"
    assert client.complete(user(candidate_prompt(1, 0.05, {"u": 0.5, "wz": 0.0}))).text  # the first skill still answers
    calls = responder.calls
    with pytest.raises(LLMError, match="skill 'broken' failed: ValueError: bug in a skill"):
        client.complete(user("BREAK"))
    assert responder.calls == calls + 1 and client.stats()["retries"] == 0  # asked once, never retried


# --------------------------------------------------------------------------------------------- client, offline


def test_cache_hit_on_rerun_makes_no_litellm_call(tmp_path: Path, responder) -> None:
    conversations = [user(p) for p in prompts_for("still", 50)]
    cold = offline_client(tmp_path)
    first = cold.complete_many(conversations)
    assert cold.stats()["calls"] == 50 and responder.calls == 50 and not any(x.cached for x in first)

    warm = offline_client(tmp_path)
    second = warm.complete_many(conversations)
    assert responder.calls == 50  # the responder was not reached again
    assert warm.stats()["calls"] == 0 and warm.stats()["cache_hits"] == 50 and warm.stats()["cache_misses"] == 0
    assert [x.text for x in second] == [x.text for x in first] and all(x.cached for x in second)
    assert warm.complete(conversations[0]).cached and responder.calls == 50
    # Another sample index or other responder settings are different requests.
    warm.complete(conversations[0], sample_index=1)
    offline_client(tmp_path, "llm.offline.wrong_rate=0.1", "llm.offline.seed=7").complete(conversations[0])
    assert responder.calls == 52


def test_complete_many_keeps_answers_that_arrived_when_others_fail(tmp_path: Path, responder) -> None:
    good = [user(p) for p in prompts_for("forward", 10)]
    client = offline_client(tmp_path)
    with pytest.raises(LLMError, match="1 of 11 requests"):
        client.complete_many(good[:5] + [user("not a candidate prompt")] + good[5:])
    again = offline_client(tmp_path)
    assert all(x.cached for x in again.complete_many(good)) and again.stats()["calls"] == 0


def test_a_whole_run_of_candidates_is_answered_once(tmp_path: Path, responder) -> None:
    # The run's 1,500 candidate prompts (timings: make bench); the rerun is served by the store.
    rng = np.random.default_rng(1)
    conversations = [user(candidate_prompt(i + 1, i / 20, {"u": rng.normal(0.3, 0.3), "wz": rng.normal(0, 0.4)})) for i in range(1500)]
    cold = offline_client(tmp_path)
    first = [r.text for r in cold.complete_many(conversations)]
    assert responder.calls == 1500 and cold.stats()["calls"] == 1500
    warm = offline_client(tmp_path)
    assert [r.text for r in warm.complete_many(conversations)] == first
    assert warm.stats()["calls"] == 0 and responder.calls == 1500


# --------------------------------------------------------------------------------------------- a real HTTP server


class FakeOpenAI:
    """An OpenAI-compatible server on 127.0.0.1 with a script of failures to play back."""

    def __init__(self) -> None:
        self.plan: list[tuple[str, float]] = []  # ("status", code) or ("hang", seconds); then 200s
        self.requests: list[dict] = []
        self.lock = threading.Lock()
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args) -> None:  # keep the test output clean
                pass

            def do_POST(self) -> None:
                body = json.loads(self.rfile.read(int(self.headers.get("Content-Length", 0))) or b"{}")
                with server.lock:
                    server.requests.append({"path": self.path, "auth": self.headers.get("Authorization"), "body": body})
                    step = server.plan.pop(0) if server.plan else ("status", 200)
                if step[0] == "hang":
                    time.sleep(step[1])
                    step = ("status", 200)
                if step[1] != 200:  # echo the key back, as some servers do, to check it is scrubbed
                    auth = self.headers.get("Authorization")
                    return self.reply(int(step[1]), {"error": {"message": f"scripted {step[1]} for {auth}", "type": "test"}})
                if self.path.endswith("/chat/completions"):
                    return self.reply(200, {
                        "id": "chatcmpl-test", "object": "chat.completion", "created": 0, "model": body["model"],
                        "choices": [{"index": 0, "finish_reason": "stop",
                                     "message": {"role": "assistant", "content": "echo: " + body["messages"][-1]["content"]}}],
                        "usage": {"prompt_tokens": 11, "completion_tokens": 3, "total_tokens": 14},
                    })
                if self.path.endswith("/embeddings"):
                    texts = body["input"] if isinstance(body["input"], list) else [body["input"]]
                    return self.reply(200, {
                        "object": "list", "model": body["model"],
                        "data": [{"object": "embedding", "index": i, "embedding": [float(len(t)), 1.0, 0.5]} for i, t in enumerate(texts)],
                        "usage": {"prompt_tokens": 2 * len(texts), "total_tokens": 2 * len(texts)},
                    })
                self.reply(404, {"error": {"message": f"no route {self.path}"}})

            def reply(self, code: int, payload: dict) -> None:
                data = json.dumps(payload).encode()
                try:
                    self.send_response(code)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data)))
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):  # the client gave up (time-out test)
                    pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
        self.thread.start()
        self.base = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture
def server():
    fake = FakeOpenAI()
    yield fake
    fake.close()


@pytest.fixture
def key_env(monkeypatch: pytest.MonkeyPatch) -> str:
    monkeypatch.setenv(KEY_ENV, SECRET)
    return KEY_ENV


def http_client(server: FakeOpenAI, tmp_path: Path, *overrides: str) -> LLMClient:
    """The client ``llm=openai`` builds, sent to the loopback server (no embedding model; short back-off)."""
    return build_part("llm", "llm=openai", "llm.model=openai/test-model", f"llm.api_base={server.base}",
                      f"llm.api_key_env={KEY_ENV}", "llm.embedding_model=null", f"llm.cache_dir={tmp_path / 'cache'}",
                      "progress=false", "llm.backoff_s=0.01", "llm.timeout_s=10.0", *overrides)


def test_http_reply_text_key_sent_and_tokens_summed(server, key_env, tmp_path: Path) -> None:
    client = http_client(server, tmp_path)
    for i in range(3):
        reply = client.complete(user(f"hello {i}"))
        assert reply == LLMResponse(text=f"echo: hello {i}", cached=False, prompt_tokens=11, completion_tokens=3,
                                    cost_usd=0.0, model="openai/test-model")
    assert server.requests[0]["path"] == "/v1/chat/completions"
    assert server.requests[0]["auth"] == f"Bearer {SECRET}"  # the key does reach the server
    assert server.requests[0]["body"]["temperature"] == 0.0 and server.requests[0]["body"]["max_tokens"] == 2048
    stats = client.stats()
    assert (stats["calls"], stats["prompt_tokens"], stats["completion_tokens"]) == (3, 33, 9)
    assert client.complete(user("hello 0")).cached and len(server.requests) == 3


def test_http_cost_comes_from_litellm_price_list(server, key_env, tmp_path: Path) -> None:
    import litellm

    client = http_client(server, tmp_path, "llm.model=openai/gpt-4o-mini")
    reply = client.complete(user("price me"))
    price = litellm.model_cost["gpt-4o-mini"]
    expected = 11 * price["input_cost_per_token"] + 3 * price["output_cost_per_token"]
    assert expected > 0 and reply.cost_usd == pytest.approx(expected)
    assert client.stats()["cost_usd"] == pytest.approx(expected)


def test_http_429_then_500_then_200_succeeds_after_retries(server, key_env, tmp_path: Path) -> None:
    server.plan = [("status", 429), ("status", 500)]
    client = http_client(server, tmp_path)
    assert client.complete(user("persist")).text == "echo: persist"
    assert len(server.requests) == 3  # no hidden retries underneath ours (the OpenAI SDK's are off)
    stats = client.stats()
    assert (stats["calls"], stats["retries"], stats["errors"]) == (3, 2, 0)
    assert stats["prompt_tokens"] == 11  # only the successful reply carried usage


ROW_PROMPT = ("Row 1, Time 0.0 s: Given:\n1) x body axis linear velocity: 0.5 m/s\n"
              "2) Give only a short (1-3 word) phrase that describes the action of the robot.")


def test_a_429_is_retried_after_the_servers_retry_after_and_httpx_logs_no_line_per_request(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture) -> None:
    """Against the loopback OpenAI-compatible server: its 429 says ``Retry-After: 2``; the client waits
    that long (not its own 0.01 s back-off), says so, and the request log stays GRAIL's (httpx logged
    one INFO line per request under Hydra's INFO root logger)."""
    from grail.tools.fault_server import API_KEY_ENV, DRILL_KEY, FaultPlan, FaultServer

    monkeypatch.setenv(API_KEY_ENV, DRILL_KEY)
    caplog.set_level(logging.INFO)  # the level Hydra gives the root logger
    with FaultServer(FaultPlan(first_attempts=("429",)), retry_after_s=2) as llm:
        client = server_client(llm.url, tmp_path / "cache", "llm.backoff_s=0.01", "llm.max_retries=2")
        assert client.complete(user(ROW_PROMPT)).text
        first, second = llm.requests
    assert (first.fault, second.fault) == ("429", None)
    assert second.at - first.at >= 2.0  # (a lower bound: a slow machine only waits longer)
    (retry,) = [r.getMessage() for r in caplog.records if "retry 1/2" in r.getMessage()]
    assert retry.startswith("openai/local-model: HTTP 429 ") and retry.endswith(
        "; retry 1/2 in 2.00 s (the server's Retry-After)")
    assert not [r for r in caplog.records if r.name.startswith(("httpx", "httpcore"))]


def test_http_retries_in_complete_many_and_order_kept(server, key_env, tmp_path: Path) -> None:
    server.plan = [("status", 429), ("status", 503), ("status", 502)]
    client = http_client(server, tmp_path, "llm.concurrency=4")
    conversations = [user(f"item {i}") for i in range(20)]
    replies = client.complete_many(conversations)
    assert [r.text for r in replies] == [f"echo: item {i}" for i in range(20)]
    assert client.stats()["retries"] == 3 and len(server.requests) == 23
    # A second batch runs on a new event loop; a fully cached one sends nothing.
    assert [r.text for r in client.complete_many([user("late")])] == ["echo: late"]
    before = len(server.requests)
    assert all(r.cached for r in client.complete_many(conversations)) and len(server.requests) == before


def test_http_complete_many_from_a_thread_and_inside_a_running_loop(server, key_env, tmp_path: Path) -> None:
    client = http_client(server, tmp_path)
    box: dict[str, list] = {}
    worker = threading.Thread(target=lambda: box.update(texts=[r.text for r in client.complete_many([user("t1"), user("t2")])]))
    worker.start()
    worker.join(30)
    assert box["texts"] == ["echo: t1", "echo: t2"]

    async def from_a_coroutine() -> list[str]:
        return [r.text for r in client.complete_many([user("in-loop")])]

    assert asyncio.run(from_a_coroutine()) == ["echo: in-loop"]


def test_http_401_fails_at_once_without_the_key(server, key_env, tmp_path: Path) -> None:
    server.plan = [("status", 401)]
    client = http_client(server, tmp_path)
    with pytest.raises(LLMError) as failure:
        client.complete(user("let me in"))
    message = str(failure.value)
    assert "openai/test-model" in message and "401" in message and "\n" not in message
    assert SECRET not in message and KEY_ENV in message
    assert failure.value.__cause__ is None and failure.value.__suppress_context__  # no chained litellm error to print
    assert len(server.requests) == 1 and client.stats()["retries"] == 0 and client.stats()["errors"] == 1


def test_http_errors_are_not_cached(server, key_env, tmp_path: Path) -> None:
    server.plan = [("status", 500)] * 2
    client = http_client(server, tmp_path, "llm.max_retries=1")
    with pytest.raises(LLMError, match="after 2 attempts"):
        client.complete(user("flaky"))
    assert client.complete(user("flaky")).text == "echo: flaky"  # asked again, not served a cached error
    assert len(server.requests) == 3


def test_http_hang_beyond_timeout_retries_then_fails(server, key_env, tmp_path: Path) -> None:
    server.plan = [("hang", 3.0), ("hang", 3.0)]
    client = http_client(server, tmp_path, "llm.timeout_s=0.4", "llm.max_retries=1")
    with pytest.raises(LLMError, match="(?i)timeout|timed out"):
        client.complete(user("are you there"))
    assert len(server.requests) == 2 and client.stats()["retries"] == 1 and client.stats()["errors"] == 1


def test_http_key_never_logged_or_shown(server, key_env, tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    caplog.set_level(logging.DEBUG)
    caplog.set_level(logging.DEBUG, logger="LiteLLM")  # litellm's own debug output as well
    server.plan = [("status", 429), ("status", 401)]
    client = http_client(server, tmp_path, "llm.embedding_model=openai/test-embed")
    with pytest.raises(LLMError):
        client.complete(user("first"))
    client.complete_many([user("second"), user("third")])
    client.embed(["a"])
    assert caplog.records  # something was logged, so the check below means something
    assert SECRET not in caplog.text
    assert SECRET not in repr(client) and SECRET not in str(client.stats())
    assert all(SECRET not in repr(value) for value in vars(client).values())
    for path in (tmp_path / "cache").rglob("*"):
        if path.is_file():
            assert SECRET.encode() not in path.read_bytes()


def test_missing_key_variable_fails_before_any_call(server, monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.delenv(KEY_ENV, raising=False)
    with pytest.raises(LLMError, match=KEY_ENV):
        http_client(server, tmp_path)
    assert server.requests == []


def test_http_embeddings_are_an_array_cached_per_text(server, key_env, tmp_path: Path) -> None:
    client = http_client(server, tmp_path, "llm.embedding_model=openai/test-embed")
    vectors = client.embed(["a", "bbb", "a"])
    assert isinstance(vectors, np.ndarray) and vectors.shape == (3, 3)
    assert vectors[:, 0].tolist() == [1.0, 3.0, 1.0]
    assert server.requests[-1]["path"] == "/v1/embeddings" and server.requests[-1]["body"]["input"] == ["a", "bbb"]
    assert client.stats()["prompt_tokens"] == 4 and client.stats()["calls"] == 1
    again = client.embed(["bbb", "a"])
    assert again[:, 0].tolist() == [3.0, 1.0] and len(server.requests) == 1 and client.stats()["calls"] == 1
    with pytest.raises(ConfigError, match="embedding_model"):
        http_client(server, tmp_path).embed(["a"])


# --------------------------------------------------------------------------------------------- local servers, budgets, start-up


def test_local_server_needs_no_key(server, monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """llm=openai_compatible / ollama: an unset key variable means no key; the request still goes out."""
    monkeypatch.delenv(KEY_ENV, raising=False)
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    assert http_client(server, tmp_path, "llm.api_key_optional=true").complete(user("hi")).text == "echo: hi"
    assert http_client(server, tmp_path / "b", "llm.api_key_env=null").complete(user("hi")).text == "echo: hi"
    assert len(server.requests) == 2  # one each: no retries
    assert all(r["auth"] == "Bearer no-key" for r in server.requests)


def test_no_credentials_fail_at_once_not_after_retries(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """A provider whose SDK finds no key raises before any request: one attempt, one line."""
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    client = build_part("llm", "llm=openai", "llm.model=openai/gpt-4o-mini", "llm.api_key_env=null",
                        f"llm.cache_dir={tmp_path / 'cache'}", "progress=false", "llm.backoff_s=0.01", "llm.max_retries=4")
    with pytest.raises(LLMError, match="Missing credentials") as err:
        client.complete_many([user("a"), user("b")])
    assert "\n" not in str(err.value)
    assert client.stats()["calls"] == 2 and client.stats()["retries"] == 0


def test_max_tokens_per_prompt_kind(server, key_env, tmp_path: Path) -> None:
    client = http_client(server, tmp_path)
    client.complete_many([user("phrase")], max_tokens=32)
    client.complete(user("phrase"))  # the same prompt with the long budget is another request
    assert [r["body"]["max_tokens"] for r in server.requests] == [32, 2048]
    assert client.complete(user("phrase"), max_tokens=32).cached
    from conftest import compose

    cfg = compose()
    assert cfg.symbols.candidates.max_tokens < 100 <= cfg.llm.max_tokens  # a phrase vs a domain or a program


def test_unreachable_api_base_is_one_line_before_any_work(tmp_path: Path) -> None:
    import socket

    from conftest import run_grail
    from grail.llm.endpoint import check_reachable

    with socket.socket() as probe:  # a port nothing listens on
        probe.bind(("127.0.0.1", 0))
        closed = f"http://127.0.0.1:{probe.getsockname()[1]}"
    with pytest.raises(ConfigError, match="nothing answers there"):
        check_reachable(closed)
    outputs = tmp_path / "outputs"
    result = run_grail("llm=ollama", f"llm.api_base={closed}", outputs=outputs, timeout=120)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"grail: error: llm.api_base={closed}: nothing answers there (Connection refused); start the server "
        "(e.g. `ollama serve`, `vllm serve ...`) or point llm.api_base at it"]
    assert not (outputs / "runs").exists()


def test_openai_compatible_precheck_passes_without_a_key(server, monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    from grail.commands.cli import precheck
    from grail.llm.endpoint import check_reachable

    monkeypatch.delenv("OPENAI_COMPATIBLE_API_KEY", raising=False)
    check_reachable(server.base)  # the server answers
    precheck(["llm=openai_compatible", f"llm.api_base={server.base}", f"paths.outputs={tmp_path}"])
    with pytest.raises(ConfigError, match="OPENAI_COMPATIBLE_API_KEY is not set"):
        precheck(["llm=openai_compatible", f"llm.api_base={server.base}", f"paths.outputs={tmp_path}",
                  "llm.api_key_optional=false"])
    assert server.requests == []


def test_a_model_the_openai_compatible_server_does_not_serve_is_one_line_before_any_request(tmp_path: Path) -> None:
    """``llm=openai_compatible`` without ``llm.model``: a real server answered "model 'local-model' does not
    exist" to each of 60 requests; its /models list says it once, before the run folder is made."""
    from conftest import run_grail
    from grail.tools.fault_server import FaultServer

    with FaultServer() as llm:  # it serves local-model (GET /v1/models)
        result = run_grail("llm=openai_compatible", f"llm.api_base={llm.url}", "llm.model=openai/qwen2.5-7b-instruct",
                           outputs=tmp_path / "outputs", timeout=120)
        asked = llm.count()
    assert result.returncode == 2 and asked == 0
    assert result.stderr.strip().splitlines() == [
        f"grail: error: llm.model=openai/qwen2.5-7b-instruct: the server at {llm.url} serves no model "
        "'qwen2.5-7b-instruct'; it serves local-model: set e.g. llm.model=openai/local-model"]
    assert not (tmp_path / "outputs" / "runs").exists()


def test_importing_grail_keeps_litellm_off_the_network() -> None:
    """LITELLM_LOCAL_MODEL_COST_MAP is set by `import grail` (unless the user set it), so litellm,
    imported by any GRAIL module, serves its packaged price list and fetches nothing."""
    report = ("from litellm.litellm_core_utils.get_model_cost_map import get_model_cost_map_source_info as info; "
              "print(info()['is_env_forced'], info()['url'])")
    env = {k: v for k, v in os.environ.items() if k != "LITELLM_LOCAL_MODEL_COST_MAP"}

    def source(imports: str, **extra: str) -> list[str]:
        out = subprocess.run([sys.executable, "-c", f"{imports}; {report}"], env={**env, **extra}, cwd=REPO,
                             capture_output=True, text=True, check=True)
        return out.stdout.split()

    # (litellm alone, without the variable, reports ['False', <its remote URL>]: it would fetch the map)
    assert source("import grail.llm.client as c; c._litellm()") == ["True", "None"]  # as a run's first request imports it
    mine = subprocess.run([sys.executable, "-c", "import grail, os; print(os.environ['LITELLM_LOCAL_MODEL_COST_MAP'])"],
                          env={**env, "LITELLM_LOCAL_MODEL_COST_MAP": "False"}, capture_output=True, text=True, check=True)
    assert mine.stdout.strip() == "False"  # the user's choice wins
