"""The offline provider: a deterministic SCRIPTED RESPONDER reached through litellm as ``grail-offline/...``.

It is NOT a language model: every answer is derived from the text of the prompt it receives.
:mod:`~grail.offline.provider` registers it with litellm and hands the LLM client its settings;
:mod:`~grail.offline.responder` dispatches a prompt to the first skill that recognises it
(candidates, PDDL domain and repair, colour inversion, generalized planner). The LLM layer
(:mod:`grail.llm`) imports nothing from here: the config names the provider by ``_target_``.

Nothing is imported here, so the constants (:mod:`~grail.offline.mistakes`) load without litellm.
"""
