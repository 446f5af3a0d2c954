"""The LLM layer: :mod:`~grail.llm.client` (every call goes through litellm) and :mod:`~grail.llm.cache`
(the store of replies). The offline scripted responder (not a language model) is a provider of its
own, :mod:`grail.offline`, which this package does not import.

Names are imported lazily so that ``grail.llm.cache`` can be used without importing litellm (~3 s).
"""

from __future__ import annotations

from typing import Any

_EXPORTS = {
    "LLMClient": "grail.llm.client",
    "LLMResponse": "grail.llm.client",
    "ResponseStore": "grail.llm.cache",
    "response_key": "grail.llm.cache",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'grail.llm' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(_EXPORTS[name]), name)
