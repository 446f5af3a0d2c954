"""The disk store of LLM replies, so a rerun (or another process) never pays for an answer twice.

Keys are sha256 digests of canonical JSON (sorted keys, fixed separators): the same request gives
the same key in every process and on every machine, which Python's salted ``hash()`` would not.
Only successful replies are stored (the client never calls :meth:`ResponseStore.put` on an error),
and nothing is ever evicted: an entry is an answer already paid for.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import diskcache

# Bumped whenever the meaning of a key changes, so old entries are simply never looked up again.
KEY_VERSION = "grail-llm-v1"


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


class ResponseStore:
    """A process-safe key -> reply store on :class:`diskcache.Cache` (SQLite underneath).

    Several processes may open the same directory at once. Values are small plain dicts.
    """

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        # eviction_policy="none": the default policy would drop entries past 1 GB, i.e. paid answers.
        self._cache = diskcache.Cache(str(self.directory), eviction_policy="none")

    def get(self, key: str) -> dict | None:
        """The stored reply for ``key``, or None when there is none."""
        return self._cache.get(key, default=None, retry=True)

    def put(self, key: str, value: dict) -> None:
        """Store a successful reply (written at once, so a later crash keeps it)."""
        if not isinstance(value, dict):
            raise TypeError(f"ResponseStore.put expects a dict reply, got {type(value).__name__}")
        self._cache.set(key, value, retry=True)

    def __contains__(self, key: str) -> bool:
        return key in self._cache

    def __len__(self) -> int:
        return len(self._cache)

    def close(self) -> None:
        """Close the SQLite connections (the store reopens them on next use)."""
        self._cache.close()

    def __repr__(self) -> str:
        return f"ResponseStore({str(self.directory)!r})"
