"""Is anything listening at ``llm.api_base``, and does it serve ``llm.model``? Asked before the first request.

Without it, a local server that is not running (``llm=ollama`` before ``ollama serve``) costs every
request its full round of retries with back-off (a minute) before the run fails. A connection
attempt answers in milliseconds (refused) or within ``timeout_s`` (a host that drops packets).
Likewise an OpenAI-compatible server asked for a model it does not serve answers every request
"model ... does not exist"; its ``/models`` list says so once.
"""

from __future__ import annotations

import json
import socket
import urllib.error
import urllib.request
from urllib.parse import urlsplit

from grail.errors import ConfigError

DEFAULT_PORTS = {"http": 80, "https": 443}


def check_reachable(api_base: str, timeout_s: float = 1.5, key: str = "llm.api_base") -> None:
    """Raise ConfigError naming ``api_base`` when no TCP connection to its host and port opens."""
    parts = urlsplit(api_base)
    if parts.scheme not in DEFAULT_PORTS or not parts.hostname:
        raise ConfigError(f"{key}={api_base}: not an http(s) URL; give one like http://127.0.0.1:8000/v1")
    try:
        port = parts.port or DEFAULT_PORTS[parts.scheme]
    except ValueError as exc:
        raise ConfigError(f"{key}={api_base}: {exc}") from None
    reason = connect_error(parts.hostname, port, timeout_s)
    if reason:
        raise ConfigError(f"{key}={api_base}: nothing answers there ({reason}); start the server "
                          f"(e.g. `ollama serve`, `vllm serve ...`) or point {key} at it")


def connect_error(host: str, port: int, timeout_s: float = 1.5) -> str | None:
    """Why no TCP connection to ``host:port`` opens (e.g. "Connection refused"), or None when one does."""
    try:
        with socket.create_connection((host, port), timeout=timeout_s):
            return None
    except OSError as exc:
        if isinstance(exc, TimeoutError) or "timed out" in str(exc):
            return f"no answer within {timeout_s:g} s"
        return exc.strerror or type(exc).__name__


def check_model(api_base: str, model: str, api_key: str | None = None, timeout_s: float = 3.0) -> None:
    """Raise ConfigError when an OpenAI-compatible server (``model`` = ``openai/<name>``) lists the models
    it serves and ``<name>`` is not one of them; a server that lists none, or cannot be asked, is not judged."""
    provider, _, name = model.partition("/")
    if provider != "openai" or not name:
        return
    headers = {"Authorization": f"Bearer {api_key}"} if api_key else {}
    try:
        with urllib.request.urlopen(urllib.request.Request(api_base.rstrip("/") + "/models", headers=headers),
                                    timeout=timeout_s) as answer:
            listed = [str(m["id"]) for m in json.load(answer).get("data", []) if isinstance(m, dict) and "id" in m]
    except (OSError, ValueError, AttributeError, urllib.error.URLError):  # no /models route, a key it wants: not judged
        return
    if listed and name not in listed:
        raise ConfigError(f"llm.model={model}: the server at {api_base} serves no model {name!r}; it serves "
                          f"{', '.join(listed[:10])}: set e.g. llm.model=openai/{listed[0]}")
