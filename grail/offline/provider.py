"""The offline responder as a litellm custom provider, and the handle the LLM client holds on it.

``conf/llm/offline.yaml`` names :class:`OfflineProvider` by ``_target_`` (``llm.offline``): the
client gets it built, calls :meth:`OfflineProvider.connect` for its model, and sends
:meth:`OfflineProvider.request_params` with every call. So :mod:`grail.llm` never imports this
package; it only uses the small protocol :class:`grail.llm.client.CustomProvider`.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING

from grail.offline.settings import DEFAULT_MODEL, PROVIDER, SETTINGS_PARAM, OfflineSettings

if TYPE_CHECKING:  # litellm and the responder load on the first request, not when the config is built
    from grail.offline.responder import OfflineResponder


class OfflineProvider:
    """The offline responder's settings for one client, and how that client reaches it through litellm.

    Every argument is required: the values are ``conf/llm/offline.yaml``'s (``llm.offline``).
    """

    def __init__(self, wrong_rate: float, seed: int, domain_mistake: str, genplan_mistake: str) -> None:
        self.settings = OfflineSettings(wrong_rate=wrong_rate, seed=seed, domain_mistake=domain_mistake,
                                        genplan_mistake=genplan_mistake)

    def serves(self, model: str) -> bool:
        """Whether ``model`` is one of this provider's (``grail-offline/...``)."""
        return model.startswith(f"{PROVIDER}/")

    def connect(self, model: str) -> None:
        """Make ``model`` reach the responder through litellm (idempotent)."""
        register(model=model)

    def as_dict(self) -> dict:
        """What changes the answers: part of every cache key."""
        return self.settings.as_dict()

    def request_params(self, sample_index: int) -> dict:
        """The extra litellm keyword of one call: the settings to answer with, and the sample index."""
        return {SETTINGS_PARAM: {**self.settings.as_dict(), "sample_index": int(sample_index)}}

    def __repr__(self) -> str:
        return f"OfflineProvider({self.settings.as_dict()})"


_register_lock = threading.Lock()
_priced_models: set[str] = set()


def _register_price(model: str) -> None:
    """Enter the model in litellm's price list at 0 USD.

    Without an entry litellm searches its whole price list on every reply (for the cost and its
    zero-cost diagnostic) and fails; with one the lookup is direct: about 0.5 ms less per call.
    """
    import litellm

    if model in _priced_models:
        return
    zero = {"input_cost_per_token": 0.0, "output_cost_per_token": 0.0, "cache_creation_input_token_cost": 0.0,
            "cache_read_input_token_cost": 0.0, "litellm_provider": PROVIDER, "mode": "chat"}
    litellm.register_model({model: dict(zero)})
    _priced_models.add(model)


def register(responder: OfflineResponder | None = None, model: str = DEFAULT_MODEL) -> OfflineResponder:
    """Make ``grail-offline/...`` models reach an OfflineResponder through litellm; idempotent.

    With no argument an already registered responder is kept (and returned); passing one installs
    it in place of any earlier ``grail-offline`` entry (tests use this to count calls). ``model``
    is also entered in litellm's price list at zero cost.
    """
    import litellm

    from grail.offline.responder import OfflineResponder

    with _register_lock:
        entries = [e for e in litellm.custom_provider_map if e.get("provider") == PROVIDER]
        if responder is None and entries and isinstance(entries[0].get("custom_handler"), OfflineResponder):
            installed = entries[0]["custom_handler"]
        else:
            installed = responder or OfflineResponder()
            others = [e for e in litellm.custom_provider_map if e.get("provider") != PROVIDER]
            litellm.custom_provider_map = others + [{"provider": PROVIDER, "custom_handler": installed}]
        _register_price(model)
        return installed


def registered() -> OfflineResponder | None:
    """The responder litellm currently routes ``grail-offline`` to, if any."""
    import litellm

    from grail.offline.responder import OfflineResponder

    for entry in litellm.custom_provider_map:
        if entry.get("provider") == PROVIDER and isinstance(entry.get("custom_handler"), OfflineResponder):
            return entry["custom_handler"]
    return None
