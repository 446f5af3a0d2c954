"""The one door to language models: every completion and embedding goes through litellm from here.

Why this layer exists:

- a response store in front of every request (:mod:`grail.llm.cache`: a folder, or a Redis server
  shared by a cluster), so reruns are free, a crash loses nothing already paid for (each answer is
  stored the moment it arrives; errors are never stored), and processes running at once pay for
  a prompt once (one asks, the others wait for its answer);
- bounded concurrency, time-outs and retries with exponential back-off and jitter for the failures
  that pass (429, 5xx, time-outs, dropped connections), and an immediate one-line
  :class:`~grail.errors.LLMError` for those that do not (bad key, bad request);
- token and cost accounting (:meth:`LLMClient.stats`);
- the API key is read from a named environment variable at call time and never kept, logged,
  returned or written anywhere.

Models named ``grail-offline/...`` reach the scripted responder of :mod:`grail.offline` (not a
language model) through litellm's custom-provider mechanism, exactly like a real provider. This
module imports nothing of it: the client is handed a :class:`CustomProvider` (``llm.offline``,
built from its ``_target_``) that registers itself with litellm and names its per-call settings.

One module on purpose (over 400 lines): retries, concurrency bounds, the response store, the
leases and the accounting all act on the same request; split, each part would need the others'
state.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import datetime
import email.utils
import logging
import os
import random
import threading
import time
from dataclasses import dataclass
from typing import Any, Callable, Protocol, Sequence

import numpy as np
from tqdm.auto import tqdm

from grail.errors import ConfigError, LLMError
from grail.llm.cache import POLL_S, Claim, answer_once, embedding_key, open_store, response_key

log = logging.getLogger(__name__)

MAX_BACKOFF_S = 60.0
EMBEDDING_BATCH = 256  # texts per embedding request
_RETRYABLE_STATUS = {408, 409, 425, 429}  # plus every 5xx
_AUTH_STATUS = {401, 403}
NO_KEY = "no-key"  # sent to a server at llm.api_base when no key is set: the OpenAI SDK refuses to send none
_NO_CREDENTIALS = ("Missing credentials", "api_key client option must be set")  # a local error: never retried

_litellm_module: Any = None
_litellm_lock = threading.Lock()


def _litellm() -> Any:
    """litellm, imported on the first request that is not answered from the response store.

    Importing it takes seconds; a run whose every answer is stored never needs it. Before the
    import, ``LITELLM_LOCAL_MODEL_COST_MAP`` is set (unless the user set it): otherwise litellm
    fetches its price list from the network. Process-wide settings, applied once:

    - ``suppress_debug_info``: otherwise litellm prints "Provider List" / "Give Feedback" banners
      to stdout on errors and on every price-list miss.
    - litellm's loggers at WARNING unless the user chose a level with ``LITELLM_LOG``: they have
      no level of their own, so under an INFO root logger (Hydra's default) litellm would log
      one INFO line per call, and under DEBUG whole request dumps, through its own stderr handler.
      So is httpx's (unless it has a level of its own): one "HTTP Request: POST ..." line per request.
    """
    global _litellm_module
    with _litellm_lock:
        if _litellm_module is None:
            os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
            import litellm

            litellm.suppress_debug_info = True
            if "LITELLM_LOG" not in os.environ:
                for name in ("LiteLLM", "LiteLLM Router", "LiteLLM Proxy"):
                    logging.getLogger(name).setLevel(logging.WARNING)
            for name in ("httpx", "httpcore"):
                if logging.getLogger(name).level == logging.NOTSET:
                    logging.getLogger(name).setLevel(logging.WARNING)
            _litellm_module = litellm
        return _litellm_module


@dataclass(frozen=True)
class LLMResponse:
    """One reply. For a cached reply the token counts and cost are those of the original paid call
    (``stats()`` counts only what this client actually spent)."""

    text: str
    cached: bool
    prompt_tokens: int
    completion_tokens: int
    cost_usd: float
    model: str


class CustomProvider(Protocol):
    """A custom litellm provider the client talks to (e.g. :class:`grail.offline.provider.OfflineProvider`)."""

    def serves(self, model: str) -> bool:
        """Whether ``model`` is one of this provider's."""
        ...

    def connect(self, model: str) -> None:
        """Register the provider with litellm so that ``model`` reaches it."""
        ...

    def as_dict(self) -> dict:
        """The settings that change its answers (part of every cache key)."""
        ...

    def request_params(self, sample_index: int) -> dict:
        """Extra litellm keywords for one call."""
        ...


class _Unusable(Exception):
    """A reply that arrived but cannot be used (no text): an error, never cached."""


def _status_of(exc: BaseException) -> int | None:
    status = getattr(exc, "status_code", None)
    return status if isinstance(status, int) else None


def retry_after(exc: BaseException) -> float | None:
    """The wait a rate-limited or busy server asked for (``Retry-After``: seconds or an HTTP date;
    ``retry-after-ms``, as OpenAI sends it), in seconds, when it lies within :data:`MAX_BACKOFF_S`;
    None when it said nothing usable (then the back-off is exponential)."""
    headers = getattr(exc, "litellm_response_headers", None) or getattr(getattr(exc, "response", None), "headers", None)
    if not headers:
        return None
    seconds: float | None = None
    try:
        if headers.get("retry-after-ms") is not None:
            seconds = float(headers["retry-after-ms"]) / 1000
        elif headers.get("retry-after") is not None:
            value = str(headers["retry-after"]).strip()
            try:
                seconds = float(value)
            except ValueError:
                seconds = (email.utils.parsedate_to_datetime(value) - datetime.datetime.now(datetime.timezone.utc)).total_seconds()
    except (TypeError, ValueError, OverflowError):
        return None
    return max(seconds, 0.0) if seconds is not None and seconds <= MAX_BACKOFF_S else None


def _is_retryable(exc: BaseException) -> bool:
    """Rate limits, server errors, time-outs and connection errors pass; the rest will not."""
    litellm = _litellm()
    if any(text in str(exc) for text in _NO_CREDENTIALS):  # raised before any request: a retry cannot help
        return False
    if isinstance(exc, (litellm.Timeout, litellm.APIConnectionError, asyncio.TimeoutError, TimeoutError, ConnectionError)):
        return True
    if isinstance(exc, (litellm.RateLimitError, litellm.InternalServerError, litellm.ServiceUnavailableError)):
        return True
    status = _status_of(exc)
    return status is not None and (status in _RETRYABLE_STATUS or status >= 500)


def _one_line(text: str, limit: int = 200) -> str:
    line = " ".join(str(text).split())
    return line if len(line) <= limit else line[: limit - 3] + "..."


class LLMClient:
    """Cached, retrying, rate-bounded chat completions and embeddings through litellm.

    ``offline`` is the custom provider of the scripted responder (with its settings), used only
    for the models it serves; ``api_key_env`` names the environment variable holding the key
    (never the key itself); with ``api_key_optional`` (local servers: vLLM, llama.cpp, LM Studio,
    Ollama) an unset variable means no key. ``api_base`` and the key apply to completions and
    embeddings alike. ``max_tokens`` is the default answer budget; a caller whose answers are short
    (a candidate phrase) passes its own to :meth:`complete` / :meth:`complete_many`.
    """

    def __init__(
        self,
        model: str,
        *,
        api_base: str | None,
        api_key_env: str | None,
        api_key_optional: bool,
        temperature: float,
        max_tokens: int,
        timeout_s: float,
        max_retries: int,
        backoff_s: float,
        concurrency: int,
        cache_dir: str,
        cache: bool,
        store: str,
        redis_url: str,
        offline: CustomProvider | None,
        embedding_model: str | None,
        progress: bool,
    ) -> None:
        # No defaults: the values are conf/llm/'s and LLMConfig's (grail/config/schemas.py), stated there only.
        if not isinstance(model, str) or "/" not in model:
            raise ConfigError(f"llm.model must be 'provider/model' (e.g. grail-offline/scripted), got {model!r}")
        self.model = model
        self.api_base = api_base
        self.api_key_env = api_key_env
        self.api_key_optional = bool(api_key_optional)
        self.temperature = float(temperature)
        self.max_tokens = int(max_tokens)
        self.timeout_s = float(timeout_s)
        self.max_retries = int(max_retries)
        self.backoff_s = float(backoff_s)
        self.concurrency = int(concurrency)
        self.cache_dir = str(cache_dir)
        self.embedding_model = embedding_model
        self.progress = bool(progress)

        self.offline: CustomProvider | None = None
        if offline is not None and offline.serves(model):
            self.offline = offline  # connected to litellm on the first request sent (see _send)
        elif offline is not None:
            log.debug("llm.offline settings ignored: %r does not serve model %s", offline, model)

        self._store = open_store(store, self.cache_dir, redis_url) if cache else None
        self._lock = threading.Lock()
        self._stats: dict[str, float] = {
            "calls": 0, "cache_hits": 0, "cache_misses": 0, "prompt_tokens": 0,
            "completion_tokens": 0, "cost_usd": 0.0, "answered_elsewhere": 0, "retries": 0, "errors": 0,
        }
        self._jitter = random.Random()
        self._connected = False
        self._api_key()  # fail now, before any call, when the named variable is not set

    def _send(self) -> Any:
        """litellm, with this client's custom provider registered, for a request the store could not answer."""
        litellm = _litellm()
        if self.offline is not None and not self._connected:
            self.offline.connect(self.model)
            self._connected = True
        return litellm

    # ----------------------------------------------------------------------------- public API

    def complete(self, messages: list[dict], sample_index: int = 0, max_tokens: int | None = None) -> LLMResponse:
        """One chat completion (from the cache when this exact request was answered before);
        ``max_tokens`` overrides the client's budget for this kind of prompt."""
        budget = self._budget(max_tokens)
        key = self._chat_key(messages, sample_index, budget)

        async def ask() -> dict:
            return self._with_retries_sync(
                lambda: self._parse_chat(self._send().completion(**self._chat_kwargs(messages, sample_index, budget))))

        value, cached = _run_coroutine(lambda: answer_once(self._store, key, ask))
        self._count("cache_hits" if cached else "cache_misses")
        return _as_response(value, cached=cached)

    def complete_many(
        self, conversations: list[list[dict]], desc: str = "LLM", sample_indices: Sequence[int] | None = None,
        max_tokens: int | None = None,
    ) -> list[LLMResponse]:
        """Many completions, answers in input order; at most ``concurrency`` requests in flight.

        The cache is read first, so a fully cached batch makes no litellm call at all. Identical
        requests in one batch are sent once, and a request another process is already asking is
        waited for, not sent again. If some requests fail for good, every answer that did arrive
        is stored before LLMError is raised.
        """
        indices = [0] * len(conversations) if sample_indices is None else [int(i) for i in sample_indices]
        if len(indices) != len(conversations):
            raise ValueError(f"sample_indices has {len(indices)} entries for {len(conversations)} conversations")
        budget = self._budget(max_tokens)
        keys = [self._chat_key(c, i, budget) for c, i in zip(conversations, indices)]
        results: list[LLMResponse | None] = [None] * len(conversations)
        pending: dict[str, list[int]] = {}  # key -> positions waiting for that answer
        for pos, key in enumerate(keys):
            if key in pending:
                pending[key].append(pos)
                self._count("cache_misses")
                continue
            hit = self._lookup(key)
            if hit is None:
                pending[key] = [pos]
            else:
                results[pos] = hit
        if pending:
            started = time.perf_counter()
            jobs = [(key, positions, conversations[positions[0]], indices[positions[0]]) for key, positions in pending.items()]
            outcomes = _run_coroutine(lambda: self._run_batch(jobs, len(conversations), desc, budget))
            failures: list[LLMError] = []
            elsewhere = 0  # answered by another process while this one waited
            for (key, positions, _, _), outcome in zip(jobs, outcomes):
                if isinstance(outcome, LLMError):
                    failures.append(outcome)
                    continue
                if isinstance(outcome, BaseException):
                    raise outcome  # a bug, not a failed request
                value, cached = outcome
                elsewhere += cached
                for pos in positions:
                    results[pos] = _as_response(value, cached=cached)
            self._count("answered_elsewhere", elsewhere)  # not paid here: another process asked while this one waited
            log.info(
                "%s: %d requests, %d from cache, %d answered by another process, %d sent to %s in %.2f s",
                desc, len(conversations), len(conversations) - sum(len(p) for p in pending.values()),
                elsewhere, len(pending) - elsewhere, self.model, time.perf_counter() - started,
            )
            if failures:
                raise LLMError(f"{len(failures)} of {len(jobs)} requests to {self.model} failed; first: {failures[0]}")
        return results  # type: ignore[return-value]  # every position is filled when nothing failed

    def embed(self, texts: list[str]) -> np.ndarray:
        """Embedding vectors of ``texts`` (one row each), cached per text."""
        if not self.embedding_model:
            raise ConfigError("llm.embedding_model is not set; embed() needs an embedding model")
        model = self.embedding_model
        params = {"api_base": self.api_base}
        keys = [embedding_key(model, text, params) for text in texts]
        vectors: list[list[float] | None] = [None] * len(texts)
        missing: dict[str, list[int]] = {}
        for pos, key in enumerate(keys):
            stored = self._store.get(key) if self._store is not None and key not in missing else None
            if stored is not None:
                vectors[pos] = stored["embedding"]
                self._count("cache_hits")
            else:
                missing.setdefault(key, []).append(pos)
                self._count("cache_misses")
        todo, delay = list(missing.items()), POLL_S[0]
        while todo:  # texts another process is embedding are waited for, then read from the store
            mine, waiting = [], []
            for key, positions in todo:
                claim = self._store.claim(key) if self._store is not None else Claim(leased=True)
                if claim.value is not None:
                    for pos in positions:
                        vectors[pos] = claim.value["embedding"]
                else:
                    (mine if claim.leased else waiting).append((key, positions))
            try:
                self._embed_leased(texts, mine, vectors, model)
            finally:
                for key, _ in mine:  # a no-op for those stored; frees the rest after a failure
                    if self._store is not None:
                        self._store.release(key)
            todo = waiting
            if todo:
                time.sleep(delay)
                delay = min(delay * 2, POLL_S[1])
        if not texts:
            return np.empty((0, 0))
        return np.asarray(vectors, dtype=float)

    def _embed_leased(self, texts: list[str], todo: list[tuple[str, list[int]]], vectors: list, model: str) -> None:
        """Embed the texts this process holds the leases of, in batches; store each vector at once."""
        for start in range(0, len(todo), EMBEDDING_BATCH):
            chunk = todo[start : start + EMBEDDING_BATCH]
            batch = [texts[positions[0]] for _, positions in chunk]
            rows = self._with_retries_sync(
                lambda batch=batch: self._parse_embedding(self._send().embedding(**self._embedding_kwargs(batch)), len(batch))
            )
            for (key, positions), row in zip(chunk, rows):
                if self._store is not None:
                    self._store.put(key, {"embedding": row, "model": model})
                for pos in positions:
                    vectors[pos] = row

    def stats(self) -> dict:
        """Calls actually made to litellm, cache hits/misses, tokens, cost (USD), retries, errors."""
        with self._lock:
            out = dict(self._stats)
        for name in ("calls", "cache_hits", "cache_misses", "prompt_tokens", "completion_tokens", "retries", "errors"):
            out[name] = int(out[name])
        out["cost_usd"] = float(out["cost_usd"])
        return out

    def __repr__(self) -> str:
        offline = f", offline={self.offline.as_dict()}" if self.offline is not None else ""
        return (
            f"LLMClient(model={self.model!r}, api_base={self.api_base!r}, api_key_env={self.api_key_env!r}, "
            f"cache_dir={self.cache_dir!r}, cache={self._store is not None}, concurrency={self.concurrency}{offline})"
        )

    # ----------------------------------------------------------------------------- requests

    def _api_key(self) -> str | None:
        """The key, read from the environment now (never stored on the client)."""
        if self.api_key_env is None:
            return None
        value = os.environ.get(self.api_key_env)
        if not value and self.api_key_optional:
            return None
        if not value:
            raise LLMError(f"environment variable {self.api_key_env} (llm.api_key_env) is not set; it must hold the API key")
        return value

    def _budget(self, max_tokens: int | None) -> int:
        if max_tokens is not None and int(max_tokens) <= 0:
            raise ValueError(f"max_tokens must be > 0, got {max_tokens}")
        return self.max_tokens if max_tokens is None else int(max_tokens)

    def _cache_params(self, max_tokens: int) -> dict:
        """Everything besides model, messages and sample index that changes an answer."""
        return {
            "temperature": self.temperature,
            "max_tokens": max_tokens,
            "api_base": self.api_base,
            "offline": self.offline.as_dict() if self.offline is not None else None,
        }

    def _chat_key(self, messages: list[dict], sample_index: int, max_tokens: int) -> str:
        return response_key(self.model, messages, self._cache_params(max_tokens), sample_index)

    def _chat_kwargs(self, messages: list[dict], sample_index: int, max_tokens: int) -> dict[str, Any]:
        kwargs: dict[str, Any] = {
            "model": self.model,
            "messages": messages,
            "temperature": self.temperature,
            "max_tokens": max_tokens,
            "timeout": self.timeout_s,
            "max_retries": 0,  # retries are ours; otherwise the OpenAI SDK retries underneath us as well
        }
        kwargs.update(self._endpoint())
        if self.offline is not None:
            kwargs.update(self.offline.request_params(sample_index))
        return kwargs

    def _embedding_kwargs(self, batch: list[str]) -> dict[str, Any]:
        kwargs: dict[str, Any] = {"model": self.embedding_model, "input": batch, "timeout": self.timeout_s, "max_retries": 0}
        return {**kwargs, **self._endpoint()}

    def _endpoint(self) -> dict[str, Any]:
        """``api_base`` and ``api_key`` for a request; a server of one's own without a key gets a
        placeholder (vLLM and the rest ignore it), a provider without api_base its SDK's defaults."""
        out: dict[str, Any] = {}
        if self.api_base is not None:
            out["api_base"] = self.api_base
        key = self._api_key()
        if key is not None:
            out["api_key"] = key
        elif self.api_base is not None and self.offline is None:
            out["api_key"] = NO_KEY
        return out

    def _parse_chat(self, response: Any) -> dict:
        """The storable value of a completion; accounts its tokens and cost."""
        choices = getattr(response, "choices", None) or []
        text = getattr(getattr(choices[0], "message", None), "content", None) if choices else None
        prompt_tokens, completion_tokens = _usage(response)
        cost = _cost(response, self.model)
        self._account(prompt_tokens, completion_tokens, cost)
        if not isinstance(text, str) or not text.strip():
            raise _Unusable("the reply has no text")
        return {
            "text": text.strip(), "prompt_tokens": prompt_tokens, "completion_tokens": completion_tokens,
            "cost_usd": cost, "model": self.model,
        }

    def _parse_embedding(self, response: Any, expected: int) -> list[list[float]]:
        data = list(getattr(response, "data", None) or [])
        rows = sorted(data, key=lambda item: _field(item, "index"))
        vectors = [[float(x) for x in _field(item, "embedding")] for item in rows]
        prompt_tokens, _ = _usage(response)
        self._account(prompt_tokens, 0, _cost(response, str(self.embedding_model)))
        if len(vectors) != expected:
            raise _Unusable(f"asked for {expected} embeddings, got {len(vectors)}")
        return vectors

    # ----------------------------------------------------------------------------- retries

    def _with_retries_sync(self, attempt_fn: Callable[[], Any]) -> Any:
        for attempt in range(self.max_retries + 1):
            self._count("calls")
            try:
                return attempt_fn()
            except Exception as exc:  # noqa: BLE001  # sorted into retry / fail below
                delay = self._after_failure(exc, attempt)
            time.sleep(delay)
        raise AssertionError("unreachable")  # the last attempt either returns or raises

    async def _with_retries_async(self, messages: list[dict], sample_index: int, limit: asyncio.Semaphore,
                                  max_tokens: int) -> dict:
        for attempt in range(self.max_retries + 1):
            async with limit:
                self._count("calls")
                try:
                    kwargs = self._chat_kwargs(messages, sample_index, max_tokens)
                    return self._parse_chat(await self._send().acompletion(**kwargs))
                except Exception as exc:  # noqa: BLE001  # sorted into retry / fail below
                    delay = self._after_failure(exc, attempt)
            await asyncio.sleep(delay)  # outside the semaphore: others may use the slot meanwhile
        raise AssertionError("unreachable")

    def _after_failure(self, exc: Exception, attempt: int) -> float:
        """The back-off before the next attempt, or LLMError when there is none."""
        if isinstance(exc, LLMError):
            self._count("errors")
            raise exc
        retryable = _is_retryable(exc) and not isinstance(exc, _Unusable)
        if not retryable or attempt >= self.max_retries:
            self._count("errors")
            raise LLMError(self._describe(exc, attempts=attempt + 1, retryable=retryable)) from None
        self._count("retries")
        asked = retry_after(exc)
        delay = asked if asked is not None else min(self.backoff_s * (2**attempt), MAX_BACKOFF_S) * (0.5 + self._jitter.random())
        log.warning("%s: %s; retry %d/%d in %.2f s%s", self.model, self._reason(exc), attempt + 1, self.max_retries, delay,
                    " (the server's Retry-After)" if asked is not None else "")
        return delay

    def _reason(self, exc: BaseException) -> str:
        """A short, key-free description of a failure."""
        status = _status_of(exc)
        kind = type(exc).__name__
        if status in _AUTH_STATUS:
            return f"HTTP {status} {kind} (check the key in ${self.api_key_env})" if self.api_key_env else f"HTTP {status} {kind}"
        detail = _one_line(str(exc))
        for prefix in (f"litellm.{kind}: ", f"{kind}: "):  # litellm repeats the class name
            detail = detail[len(prefix):] if detail.startswith(prefix) else detail
        key = os.environ.get(self.api_key_env) if self.api_key_env else None
        if key:
            detail = detail.replace(key, "***")  # a server may echo the key back in its error text
        if isinstance(exc, _Unusable):
            return f"unusable reply: {detail}"
        prefix = f"HTTP {status} {kind}" if status is not None else kind
        return f"{prefix}: {detail}" if detail else prefix

    def _describe(self, exc: BaseException, attempts: int, retryable: bool) -> str:
        tries = f" after {attempts} attempts" if retryable and attempts > 1 else ""
        return f"{self.model}: request failed{tries}: {self._reason(exc)}"

    async def _run_batch(self, jobs: list[tuple[str, list[int], list[dict], int]], total: int, desc: str,
                         max_tokens: int) -> list[Any]:
        """(answer, from the store) or the LLMError, per job; each answer stored the moment it arrives."""
        limit = asyncio.Semaphore(self.concurrency)  # requests in flight
        turn = asyncio.Semaphore(self.concurrency)  # keys leased: only those being asked (at most as many)
        waiting = sum(len(positions) for _, positions, _, _ in jobs)
        with tqdm(total=total, initial=total - waiting, desc=desc, disable=not self.progress, leave=False) as bar:

            async def one(key: str, positions: list[int], messages: list[dict], sample_index: int) -> tuple[dict, bool]:
                outcome = await answer_once(self._store, key,
                                            lambda: self._with_retries_async(messages, sample_index, limit, max_tokens),
                                            turn)
                bar.update(len(positions))
                return outcome

            return await asyncio.gather(*(one(*job) for job in jobs), return_exceptions=True)

    # ----------------------------------------------------------------------------- cache and stats

    def _lookup(self, key: str) -> LLMResponse | None:
        value = self._store.get(key) if self._store is not None else None
        self._count("cache_hits" if value is not None else "cache_misses")
        return _as_response(value, cached=True) if value is not None else None

    def _count(self, name: str, amount: float = 1) -> None:
        with self._lock:
            self._stats[name] += amount

    def _account(self, prompt_tokens: int, completion_tokens: int, cost: float) -> None:
        with self._lock:
            self._stats["prompt_tokens"] += prompt_tokens
            self._stats["completion_tokens"] += completion_tokens
            self._stats["cost_usd"] += cost


# --------------------------------------------------------------------------------- helpers


def _run_coroutine(make: Callable[[], Any]) -> Any:
    """asyncio.run the coroutine; inside an already running loop (a notebook), on a worker thread."""
    try:
        asyncio.get_running_loop()
    except RuntimeError:
        return asyncio.run(make())
    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
        return pool.submit(lambda: asyncio.run(make())).result()


def _as_response(value: dict, cached: bool) -> LLMResponse:
    return LLMResponse(
        text=value["text"], cached=cached, prompt_tokens=int(value["prompt_tokens"]),
        completion_tokens=int(value["completion_tokens"]), cost_usd=float(value["cost_usd"]), model=value["model"],
    )


def _field(item: Any, name: str) -> Any:
    return item[name] if isinstance(item, dict) else getattr(item, name)


def _usage(response: Any) -> tuple[int, int]:
    """(prompt, completion) token counts from the reply's usage block; 0 where it has none."""
    usage = getattr(response, "usage", None)
    if usage is None:
        return 0, 0
    prompt = usage.get("prompt_tokens") if isinstance(usage, dict) else getattr(usage, "prompt_tokens", 0)
    completion = usage.get("completion_tokens") if isinstance(usage, dict) else getattr(usage, "completion_tokens", 0)
    return int(prompt or 0), int(completion or 0)


def _cost(response: Any, model: str) -> float:
    """USD cost from litellm's local price list; 0.0 for models it does not know."""
    hidden = getattr(response, "_hidden_params", None) or {}
    stamped = hidden.get("response_cost") if isinstance(hidden, dict) else None
    if isinstance(stamped, (int, float)):
        return float(stamped)
    try:
        return float(_litellm().completion_cost(completion_response=response, model=model) or 0.0)
    except Exception:  # noqa: BLE001  # litellm raises for unknown models: an unpriced call counts as free
        return 0.0

