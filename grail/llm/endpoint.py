"""Is anything listening at ``llm.api_base``? One quick TCP connection before the first request.

Without it, a local server that is not running (``llm=ollama`` before ``ollama serve``) costs every
request its full round of retries with back-off (a minute) before the run fails. A connection
attempt answers in milliseconds (refused) or within ``timeout_s`` (a host that drops packets).
"""

from __future__ import annotations

import socket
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
