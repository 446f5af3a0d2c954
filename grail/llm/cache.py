"""The store of LLM replies, so a rerun, another process or another machine never pays for an answer twice.

Two backends behind one interface (``llm.store``): ``disk`` (diskcache, SQLite underneath: one
machine, a local disk) and ``redis`` (a Redis server: every node of a cluster shares it). Both
use the same keys (:func:`response_key`, :func:`embedding_key`) and the same guarantees:

- only successful replies are stored (the client never calls :meth:`StoreBase.put` on an error);
- nothing is ever evicted (an entry is an answer already paid for): diskcache runs with
  ``eviction_policy="none"``, Redis entries carry no expiry and a server that evicts keys is refused;
- every write is atomic (one SQLite transaction, one Redis ``SET``): a reader sees a whole reply or none;
- a *lease* per key coordinates processes: the first to :meth:`StoreBase.claim` a missing key asks
  the provider, the others wait for its answer (:func:`answer_once`). The holder renews its leases
  while it works; a lease of a killed process expires after ``lease_s`` (at once when the holder
  ran on this host and its pid is gone), and then a waiter takes over.

Keys are sha256 digests of canonical JSON (sorted keys, fixed separators): the same request gives
the same key in every process and on every machine, which Python's salted ``hash()`` would not.
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import hashlib
import json
import logging
import threading
import urllib.parse
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Awaitable, Callable

import diskcache

from grail.errors import ConfigError, GrailError
from grail.infra.owner import is_gone, this_process

log = logging.getLogger(__name__)

# Bumped whenever the meaning of a key changes, so old entries are simply never looked up again.
KEY_VERSION = "grail-llm-v1"
STORES = ("disk", "redis")
LEASE_S = 30.0  # a lease not renewed for this long is free again (its holder died)
POLL_S = (0.05, 1.0)  # a waiter looks for the answer this often: first, then at most (doubling)
REDIS_PREFIX = "grail:"  # answers under grail:answer:<key>, leases under grail:lease:<key>
REDIS_TIMEOUT_S = 5.0


def stable_hash(payload: Any) -> str:
    """sha256 of the canonical JSON of ``payload`` (plain dicts, lists, strings, numbers, None)."""
    text = json.dumps(payload, sort_keys=True, ensure_ascii=False, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def response_key(model: str, messages: list[dict], params: dict, sample_index: int) -> str:
    """Key of one chat completion request.

    ``params`` holds everything else that changes the answer: sampling parameters (temperature,
    max_tokens), the endpoint, and the offline responder's settings.
    """
    return stable_hash(
        {"v": KEY_VERSION, "kind": "chat", "model": model, "messages": messages, "params": params, "sample": int(sample_index)}
    )


def embedding_key(model: str, text: str, params: dict) -> str:
    """Key of the embedding of one text (embeddings are cached per text, not per batch)."""
    return stable_hash({"v": KEY_VERSION, "kind": "embedding", "model": model, "text": text, "params": params})


@dataclass(frozen=True)
class Claim:
    """What :meth:`StoreBase.claim` found: the stored answer, a lease (this process must ask), or neither
    (another process holds the lease: wait and claim again)."""

    value: dict | None = None
    leased: bool = False


class StoreBase:
    """Answers and leases; subclasses provide the six storage primitives below."""

    def __init__(self, lease_s: float = LEASE_S) -> None:
        self.lease_s = float(lease_s)
        self._me = this_process()
        self._held: dict[str, str] = {}  # key -> our lease record (JSON), renewed by a thread
        self._held_lock = threading.Lock()
        self._stop = threading.Event()
        self._renewer: threading.Thread | None = None

    # ----------------------------------------------------------------------------- storage primitives

    def get(self, key: str) -> dict | None:
        """The stored reply for ``key``, or None when there is none."""
        raise NotImplementedError

    def _write(self, key: str, value: dict) -> None:
        raise NotImplementedError

    def _add_lease(self, key: str, record: str) -> bool:
        """Create the lease atomically (with expiry ``lease_s``) unless one exists; True when created."""
        raise NotImplementedError

    def _lease_record(self, key: str) -> str | None:
        raise NotImplementedError

    def _drop_lease(self, key: str, record: str) -> None:
        """Delete the lease if it still holds ``record`` (compare-and-delete)."""
        raise NotImplementedError

    def _renew_lease(self, key: str, record: str) -> None:
        """Push the lease's expiry ``lease_s`` ahead if it still holds ``record``."""
        raise NotImplementedError

    # ----------------------------------------------------------------------------- answers and leases

    def put(self, key: str, value: dict) -> None:
        """Store a successful reply (written at once, so a later crash keeps it) and free its lease."""
        if not isinstance(value, dict):
            raise TypeError(f"{type(self).__name__}.put expects a dict reply, got {type(value).__name__}")
        self._write(key, value)
        self.release(key)

    def claim(self, key: str) -> Claim:
        """The stored answer, or the lease on ``key`` for this process, or (another holds it) neither."""
        value = self.get(key)
        if value is not None:
            return Claim(value=value)
        record = json.dumps({**self._me, "id": uuid.uuid4().hex})
        if not self._add_lease(key, record):
            held = self._lease_record(key)
            if held is None or not self._holder_died(held):
                return Claim()
            self._drop_lease(key, held)  # its holder was killed on this host: no need to wait for the expiry
            if not self._add_lease(key, record):
                return Claim()
        value = self.get(key)  # answered between our look and our lease
        if value is not None:
            self._drop_lease(key, record)
            return Claim(value=value)
        with self._held_lock:
            self._held[key] = record
        self._start_renewer()
        return Claim(leased=True)

    def release(self, key: str) -> None:
        """Free this process's lease on ``key`` (after an answer, or a failure: waiters then ask themselves)."""
        with self._held_lock:
            record = self._held.pop(key, None)
        if record is not None:
            self._drop_lease(key, record)

    def _holder_died(self, record: str) -> bool:
        try:
            holder = json.loads(record)
        except ValueError:
            return False
        return isinstance(holder, dict) and is_gone(holder)

    def _start_renewer(self) -> None:
        with self._held_lock:
            if self._renewer is None or not self._renewer.is_alive():
                self._stop.clear()
                self._renewer = threading.Thread(target=self._renew_loop, name="grail-lease-renewer", daemon=True)
                self._renewer.start()

    def _renew_loop(self) -> None:
        while not self._stop.wait(self.lease_s / 3):
            with self._held_lock:
                held = list(self._held.items())
            try:
                for key, record in held:
                    self._renew_lease(key, record)
            except GrailError:  # the store is gone: the run's own next call says so, in one line
                return

    def close(self) -> None:
        """Free every lease still held and stop renewing."""
        for key in list(self._held):
            self.release(key)
        self._stop.set()


class ResponseStore(StoreBase):
    """``llm.store=disk``: a process-safe store on :class:`diskcache.Cache` (SQLite) in one folder.

    Several processes on one machine may open the same folder at once; leases live in its
    ``leases/`` subfolder, apart from the answers. Not for a network file system (SQLite's
    locking is unreliable there): use ``llm.store=redis`` to share answers between machines.
    """

    def __init__(self, directory: str | Path, lease_s: float = LEASE_S) -> None:
        super().__init__(lease_s)
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        # eviction_policy="none": the default policy would drop entries past 1 GB, i.e. paid answers.
        self._cache = diskcache.Cache(str(self.directory), eviction_policy="none")
        self._leases = diskcache.Cache(str(self.directory / "leases"), eviction_policy="none")

    def get(self, key: str) -> dict | None:
        return self._cache.get(key, default=None, retry=True)

    def _write(self, key: str, value: dict) -> None:
        self._cache.set(key, value, retry=True)

    def _add_lease(self, key: str, record: str) -> bool:
        return bool(self._leases.add(key, record, expire=self.lease_s, retry=True))

    def _lease_record(self, key: str) -> str | None:
        return self._leases.get(key, default=None, retry=True)

    def _drop_lease(self, key: str, record: str) -> None:
        with self._leases.transact(retry=True):
            if self._leases.get(key) == record:
                self._leases.delete(key)

    def _renew_lease(self, key: str, record: str) -> None:
        with self._leases.transact(retry=True):
            if self._leases.get(key) == record:
                self._leases.set(key, record, expire=self.lease_s)

    def __contains__(self, key: str) -> bool:
        return key in self._cache

    def __len__(self) -> int:
        return len(self._cache)

    def close(self) -> None:
        """Free our leases and close the SQLite connections (the store reopens them on next use)."""
        super().close()
        self._cache.close()
        self._leases.close()

    def __repr__(self) -> str:
        return f"ResponseStore({str(self.directory)!r})"


def _redis_call(method: Callable) -> Callable:
    """A Redis primitive whose server stopped answering raises one GrailError line naming the server."""

    @functools.wraps(method)
    def call(self: "RedisResponseStore", *args: Any) -> Any:
        import redis

        try:
            return method(self, *args)
        except redis.RedisError as exc:
            raise GrailError(f"llm.redis_url={safe_url(self.url)}: the Redis server stopped answering "
                             f"({_first_line(exc)}); every answer it stored is kept there (with its persistence on), "
                             "so once it runs again a rerun asks only the prompts it lacks") from None

    return call


_RENEW = "if redis.call('get', KEYS[1]) == ARGV[1] then return redis.call('pexpire', KEYS[1], ARGV[2]) end return 0"
_DROP = "if redis.call('get', KEYS[1]) == ARGV[1] then return redis.call('del', KEYS[1]) end return 0"


class RedisResponseStore(StoreBase):
    """``llm.store=redis``: answers in a Redis server that every process and every node reaches.

    Opening checks the server: it must answer, and must not evict keys (``maxmemory-policy``
    ``allkeys-*`` would drop paid answers). Give the server persistence (AOF or RDB) so a restart
    keeps them. Leases are Redis keys with an expiry, set with ``SET NX PX`` and renewed or deleted
    only by their holder (compare-and-set scripts).
    """

    def __init__(self, url: str, lease_s: float = LEASE_S) -> None:
        super().__init__(lease_s)
        self.url = url
        self._redis = connect_redis(url)
        self._renew_script = self._redis.register_script(_RENEW)
        self._drop_script = self._redis.register_script(_DROP)

    @_redis_call
    def get(self, key: str) -> dict | None:
        raw = self._redis.get(REDIS_PREFIX + "answer:" + key)
        return json.loads(raw) if raw is not None else None

    @_redis_call
    def _write(self, key: str, value: dict) -> None:
        self._redis.set(REDIS_PREFIX + "answer:" + key, json.dumps(value, ensure_ascii=False))

    @_redis_call
    def _add_lease(self, key: str, record: str) -> bool:
        return bool(self._redis.set(REDIS_PREFIX + "lease:" + key, record, nx=True, px=int(self.lease_s * 1000)))

    @_redis_call
    def _lease_record(self, key: str) -> str | None:
        raw = self._redis.get(REDIS_PREFIX + "lease:" + key)
        return raw.decode() if isinstance(raw, bytes) else raw

    @_redis_call
    def _drop_lease(self, key: str, record: str) -> None:
        self._drop_script(keys=[REDIS_PREFIX + "lease:" + key], args=[record])

    @_redis_call
    def _renew_lease(self, key: str, record: str) -> None:
        self._renew_script(keys=[REDIS_PREFIX + "lease:" + key], args=[record, int(self.lease_s * 1000)])

    @_redis_call
    def __contains__(self, key: str) -> bool:
        return bool(self._redis.exists(REDIS_PREFIX + "answer:" + key))

    @_redis_call
    def __len__(self) -> int:
        return sum(1 for _ in self._redis.scan_iter(match=REDIS_PREFIX + "answer:*", count=1000))

    def close(self) -> None:
        with contextlib.suppress(GrailError):  # a server gone: its leases expire by themselves
            super().close()
        self._stop.set()
        self._redis.close()

    def __repr__(self) -> str:
        return f"RedisResponseStore({safe_url(self.url)!r})"


def open_store(store: str, directory: str | Path, redis_url: str | None = None, lease_s: float = LEASE_S) -> StoreBase:
    """The store named by ``llm.store``: ``disk`` in ``directory``, or ``redis`` at ``redis_url``."""
    if store == "disk":
        return ResponseStore(directory, lease_s)
    if store == "redis":
        if not redis_url:
            raise ConfigError("llm.redis_url: no value given; llm.store=redis needs e.g. llm.redis_url=redis://127.0.0.1:6379/0")
        return RedisResponseStore(redis_url, lease_s)
    raise ConfigError(f"llm.store={store}: no such store; choose one of: {', '.join(STORES)}")


def check_store(store: str, redis_url: str | None) -> None:
    """Raise ConfigError (one line) now when a Redis store cannot be used; nothing to check for disk
    (the outputs folder is checked on its own)."""
    if store == "redis":
        if not redis_url:
            open_store(store, "", redis_url)  # (the one line for a missing URL)
        connect_redis(str(redis_url), warn=False).close()  # the run's own store warns, in its log


_WARNED: set[str] = set()  # servers this process warned about


def connect_redis(url: str, warn: bool = True) -> Any:
    """A checked client: the server answers and keeps every key (no evicting memory policy); with
    ``warn``, a server without persistence (no append-only file, no snapshots) is warned about once."""
    try:
        import redis
    except ImportError:
        raise ConfigError("llm.store=redis needs the redis package: pip install -e '.[cluster]'") from None
    shown = safe_url(url)
    try:
        client = redis.Redis.from_url(url, socket_timeout=REDIS_TIMEOUT_S, socket_connect_timeout=REDIS_TIMEOUT_S)
        client.ping()
    except ValueError as exc:
        raise ConfigError(f"llm.redis_url={shown}: {exc}; write it as redis://HOST:PORT/DB") from None
    except redis.RedisError as exc:
        raise ConfigError(f"llm.redis_url={shown}: no Redis server answers there ({_first_line(exc)}); "
                          "start one (redis-server), or use llm.store=disk") from None
    try:
        policy = client.config_get("maxmemory-policy").get("maxmemory-policy", "noeviction")
    except redis.RedisError:  # CONFIG disabled (a managed server): its operator answers for eviction
        policy = "noeviction"
    if str(policy).startswith("allkeys"):
        raise ConfigError(f"llm.redis_url={shown}: the server evicts keys (maxmemory-policy {policy}), which would "
                          "drop paid answers; set maxmemory-policy noeviction")
    if warn and url not in _WARNED and not _persistent(client):
        _WARNED.add(url)
        log.warning("llm.redis_url=%s: the Redis server keeps the answers in memory only (appendonly no, no save "
                    "points): if it stops, every paid answer is lost; start it with --appendonly yes", shown)
    return client


def _persistent(client: Any) -> bool:
    """Whether the server writes its keys to disk (an append-only file or snapshots); True when it
    does not say (CONFIG disabled on a managed server: its operator answers for that)."""
    import redis

    try:
        settings = client.config_get("appendonly") | client.config_get("save")
    except redis.RedisError:
        return True
    return settings.get("appendonly") == "yes" or bool(str(settings.get("save", "x")).strip())


def safe_url(url: str) -> str:
    """The URL without its password, for messages."""
    parts = urllib.parse.urlsplit(url)
    if parts.password is None:
        return url
    netloc = f"{parts.username or ''}:***@{parts.hostname}{':' + str(parts.port) if parts.port else ''}"
    return urllib.parse.urlunsplit(parts._replace(netloc=netloc))


async def answer_once(store: StoreBase | None, key: str, ask: Callable[[], Awaitable[dict]],
                      turn: asyncio.Semaphore | None = None) -> tuple[dict, bool]:
    """(the answer for ``key``, whether it came from the store), asking the provider only when no
    other process is already asking: one process holds the lease and asks, the others wait for its
    answer. A failure frees the lease (nothing stored) and is raised; a waiter then asks itself.

    With ``turn`` (a slot per request this process may have in flight) a key is claimed only once a
    slot is free, and kept until its answer is in: a process then holds leases only on what it is
    asking now, so processes asking the same prompts at once (a sweep's jobs that differ only after
    labelling) share the asking instead of one claiming every prompt and the others waiting for it."""
    if store is None:
        return await ask(), False
    delay = POLL_S[0]
    while True:
        async with turn or contextlib.nullcontext():
            claim = store.claim(key)
            if claim.value is not None:
                return claim.value, True
            if claim.leased:
                try:
                    value = await ask()
                except BaseException:
                    store.release(key)
                    raise
                store.put(key, value)  # stored the moment it arrives
                return value, False
        await asyncio.sleep(delay)  # another process asks it: its answer is awaited without a slot
        delay = min(delay * 2, POLL_S[1])


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__
