"""A real HTTP server on loopback that speaks the OpenAI chat and embeddings APIs, and misbehaves on demand.

It answers with the offline responder's answers (:class:`grail.offline.responder.OfflineResponder`, a
scripted responder, not a language model) and can be told to misbehave the way real providers
do: 429 with Retry-After, 500, 503, a reset connection, a reply slower than the client's
time-out, malformed JSON, an empty message, a reply cut off mid-way. GRAIL reaches it exactly as
it reaches any OpenAI-compatible server: ``llm=openai_compatible llm.api_base=<server.url>``.
The drills that run GRAIL against it are :mod:`grail.tools.faults`.
"""

from __future__ import annotations

import json
import socket
import struct
import sys
import threading
import time
from dataclasses import dataclass
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any, Sequence

from grail.llm.cache import stable_hash
from grail.offline.settings import OfflineSettings, message_text

FAULTS = ("429", "500", "503", "reset", "slow", "malformed", "empty", "cut")
FAULT_TEXT = {
    "429": "429 Too Many Requests with Retry-After",
    "500": "500 Internal Server Error",
    "503": "503 Service Unavailable",
    "reset": "connection reset (TCP RST, no reply)",
    "slow": "a reply slower than the client's time-out",
    "malformed": "200 with malformed JSON",
    "empty": "200 with an empty message",
    "cut": "a reply cut off mid-way",
}
API_KEY_ENV = "OPENAI_COMPATIBLE_API_KEY"  # what conf/llm/openai_compatible.yaml reads
DRILL_KEY = "grail-fault-drill-key"  # the key the drills set and the server checks
EMBEDDING_DIM = 256


@dataclass(frozen=True)
class FaultPlan:
    """What to inject. A prompt is identified by its messages (or embedding inputs).

    ``first_attempts[i]`` is injected on the first request of the i-th new chat prompt (its retries
    are then answered), ``embedding_first_attempts`` likewise for embedding requests; ``always``
    is injected on every request once ``always_after`` replies have been answered.
    """

    first_attempts: tuple[str, ...] = ()
    embedding_first_attempts: tuple[str, ...] = ()
    always: str | None = None
    always_after: int = 0

    def __post_init__(self) -> None:
        for fault in (*self.first_attempts, *self.embedding_first_attempts, *([self.always] if self.always else [])):
            if fault not in FAULTS:
                raise ValueError(f"fault {fault!r}: choose one of: {', '.join(FAULTS)}")


@dataclass(frozen=True)
class Request:
    """One request the server received, and what it did with it."""

    endpoint: str  # "chat" | "embeddings"
    digest: str  # sha256 of the messages (or inputs): the same prompt, the same digest
    fault: str | None  # the fault injected, or None when it was answered
    at: float  # time.monotonic() when it arrived


class FaultServer:
    """A ThreadingHTTPServer on 127.0.0.1 (a free port) serving ``/v1/chat/completions`` and ``/v1/embeddings``.

    Use as a context manager. ``url`` is the ``api_base`` to give GRAIL. ``requests`` records every
    request; ``delivered`` holds every reply text sent in full with status 200.
    """

    def __init__(self, plan: FaultPlan = FaultPlan(), slow_s: float = 5.0, retry_after_s: int = 1,
                 settings: OfflineSettings | None = None, api_key: str | None = DRILL_KEY, latency_s: float = 0.0) -> None:
        self.plan = plan
        self.latency_s = float(latency_s)  # every chat reply takes this long, as a real provider takes its time
        self.slow_s = float(slow_s)
        self.retry_after_s = int(retry_after_s)
        if settings is None:
            from grail.tools.compose import offline_settings

            settings = offline_settings()  # conf/llm/offline.yaml's
        self.settings = settings
        self.api_key = api_key
        self.requests: list[Request] = []
        self.delivered: set[str] = set()
        from grail.offline.responder import OfflineResponder  # (litellm: not for a process that only imports the drills)

        self._responder = OfflineResponder()
        self._lock = threading.Lock()
        self._seen: dict[str, set[str]] = {"chat": set(), "embeddings": set()}
        self._queues: dict[str, list[str]] = {}
        self._answered = 0
        self._stopping = threading.Event()
        self._flowing = threading.Event()  # cleared by hold(): chat requests wait until release()
        self._flowing.set()
        self.set_plan(plan)
        self._httpd = _QuietServer(("127.0.0.1", 0), _handler_for(self))
        self._thread = threading.Thread(target=self._httpd.serve_forever, name="fault-server", daemon=True)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self._httpd.server_address[1]}/v1"

    def __enter__(self) -> "FaultServer":
        self._thread.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self._stopping.set()  # wakes handlers sleeping on a "slow" fault
        self._flowing.set()  # and those held
        self._httpd.shutdown()
        self._httpd.server_close()

    def set_plan(self, plan: FaultPlan) -> None:
        """Replace the plan; prompts seen before count as seen (their first attempt is over)."""
        with self._lock:
            self.plan = plan
            self._queues = {"chat": list(plan.first_attempts), "embeddings": list(plan.embedding_first_attempts)}
            self._answered = 0

    # ----------------------------------------------------------------------------- records

    def answered(self, endpoint: str = "chat") -> set[str]:
        """Digests of the prompts answered (status 200, in full) at least once."""
        with self._lock:
            return {r.digest for r in self.requests if r.endpoint == endpoint and r.fault is None}

    def count(self, endpoint: str = "chat", fault: str | None = "any") -> int:
        """Requests received on ``endpoint`` (only those with ``fault``, unless "any")."""
        with self._lock:
            return sum(1 for r in self.requests if r.endpoint == endpoint and (fault == "any" or r.fault == fault))

    # ----------------------------------------------------------------------------- serving

    def _decide(self, endpoint: str, digest: str) -> str | None:
        """The fault for this request (recorded), or None to answer it."""
        with self._lock:
            fault = None
            if digest not in self._seen[endpoint]:
                self._seen[endpoint].add(digest)
                if self._queues[endpoint]:
                    fault = self._queues[endpoint].pop(0)
            if fault is None and self.plan.always and self._answered >= self.plan.always_after:
                fault = self.plan.always
            self.requests.append(Request(endpoint, digest, fault, time.monotonic()))
            return fault

    def _delivered(self, texts: Sequence[str]) -> None:
        with self._lock:
            self.delivered.update(texts)
            self._answered += 1

    def hold(self) -> None:
        """Hold every chat request from now on, as a provider that stalls: each is answered once
        :meth:`release` is called (a client with a shorter time-out gives up on it first)."""
        self._flowing.clear()

    def release(self) -> None:
        self._flowing.set()

    def chat_reply(self, body: dict) -> tuple[dict, str]:
        """(the OpenAI chat.completion object, its text) for a request body."""
        self._flowing.wait()
        if self.latency_s:
            self._stopping.wait(self.latency_s)
        messages = body.get("messages") or []
        text = self._responder.respond(messages, self.settings, 0)
        prompt_tokens = sum(len(message_text(m).split()) for m in messages)
        reply = {
            "id": f"chatcmpl-{stable_hash(messages)[:24]}", "object": "chat.completion", "created": int(time.time()),
            "model": body.get("model", "local-model"),
            "choices": [{"index": 0, "finish_reason": "stop", "message": {"role": "assistant", "content": text}}],
            "usage": {"prompt_tokens": prompt_tokens, "completion_tokens": len(text.split()),
                      "total_tokens": prompt_tokens + len(text.split())},
        }
        return reply, text

    def embedding_reply(self, body: dict) -> dict:
        """An OpenAI embedding list: hashed character n-grams of each input (deterministic, L2-normalised)."""
        from sklearn.feature_extraction.text import HashingVectorizer

        inputs = body.get("input")
        texts = [inputs] if isinstance(inputs, str) else list(inputs or [])
        vectors = HashingVectorizer(n_features=EMBEDDING_DIM, analyzer="char_wb", ngram_range=(2, 4),
                                    alternate_sign=False, norm="l2").transform(texts).toarray()
        tokens = sum(len(t.split()) for t in texts)
        return {"object": "list", "model": body.get("model", "hash-embed"),
                "data": [{"object": "embedding", "index": i, "embedding": [float(x) for x in row]}
                         for i, row in enumerate(vectors)],
                "usage": {"prompt_tokens": tokens, "total_tokens": tokens}}


class _QuietServer(ThreadingHTTPServer):
    """A client that hangs up mid-reply (a time-out, a kill) is part of the drill, not an error to print."""

    daemon_threads = True

    def handle_error(self, request: Any, client_address: Any) -> None:
        if not isinstance(sys.exc_info()[1], (ConnectionError, TimeoutError)):
            super().handle_error(request, client_address)


def _handler_for(server: FaultServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"  # keep-alive, like a real API server

        def log_message(self, format: str, *args: Any) -> None:  # noqa: A002  # quiet: the records say it all
            pass

        def do_GET(self) -> None:
            if self.path.rstrip("/") in ("/health", "/v1/models"):
                self._json(200, {"object": "list", "data": [{"id": "local-model", "object": "model"}]})
            else:
                self._json(404, {"error": {"message": f"no route {self.path}", "type": "not_found"}})

        def do_POST(self) -> None:
            body = json.loads(self.rfile.read(int(self.headers.get("Content-Length") or 0)) or b"{}")
            route = self.path.split("?")[0].rstrip("/").removeprefix("/v1")
            if server.api_key and self.headers.get("Authorization") != f"Bearer {server.api_key}":
                self._json(401, {"error": {"message": "invalid API key", "type": "invalid_request_error"}})
                return
            if route == "/chat/completions":
                endpoint, payload = "chat", body.get("messages")
            elif route == "/embeddings":
                endpoint, payload = "embeddings", body.get("input")
            else:
                self._json(404, {"error": {"message": f"no route {self.path}", "type": "not_found"}})
                return
            digest = stable_hash(payload)
            fault = server._decide(endpoint, digest)
            try:
                if endpoint == "chat":
                    reply, texts = server.chat_reply(body)
                    texts = [texts]
                else:
                    reply, texts = server.embedding_reply(body), []
            except Exception as exc:  # noqa: BLE001  # e.g. no skill recognises the prompt: a 400, like a real API
                self._json(400, {"error": {"message": str(exc), "type": "invalid_request_error"}})
                return
            if fault is None:
                self._json(200, reply)
                server._delivered(texts)
            else:
                self._inject(fault, reply)

        def _json(self, status: int, payload: dict, extra: dict[str, str] | None = None) -> None:
            data = json.dumps(payload).encode()
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            for key, value in (extra or {}).items():
                self.send_header(key, value)
            self.end_headers()
            self.wfile.write(data)

        def _inject(self, fault: str, reply: dict) -> None:
            if fault == "429":
                self._json(429, {"error": {"message": "Rate limit reached; slow down", "type": "rate_limit_error"}},
                           {"Retry-After": str(server.retry_after_s)})
            elif fault in ("500", "503"):
                self._json(int(fault), {"error": {"message": FAULT_TEXT[fault], "type": "server_error"}})
            elif fault == "reset":
                self.connection.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
                self.connection.close()  # RST: the client sees "connection reset by peer"
                self.close_connection = True
            elif fault == "slow":
                server._stopping.wait(server.slow_s)
                try:
                    self._json(200, reply)  # too late: the client has given up
                except OSError:
                    pass
            elif fault == "malformed":
                data = json.dumps(reply).encode()[:-40]  # complete body, broken JSON
                self._raw(200, data, len(data))
            elif fault == "empty":
                reply = json.loads(json.dumps(reply))
                for choice in reply.get("choices", []):
                    choice["message"]["content"] = ""
                for item in reply.get("data", []):
                    item["embedding"] = []
                self._json(200, reply)
            elif fault == "cut":
                data = json.dumps(reply).encode()
                self._raw(200, data[: len(data) // 2], len(data))  # announces all, sends half, hangs up
                self.close_connection = True

        def _raw(self, status: int, data: bytes, length: int) -> None:
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(length))
            self.end_headers()
            self.wfile.write(data)
            self.wfile.flush()

    return Handler
