# The offline provider: a deterministic SCRIPTED RESPONDER behind litellm (grail/offline/). It is
# NOT a language model; it derives every answer from the text of the prompt it is given.
# llm.offline builds the provider handle the client is given (its _target_ is in the schema).
defaults:
  - /schema/llm/llm@_here_
  - _self_
model: grail-offline/scripted
concurrency: 8
offline:
  wrong_rate: 0.1    # probability of a plausible wrong phrase, the noise VSMA must remove
  domain_mistake: none    # a mistake in the first domain the responder writes (the repair loop's drill)
  genplan_mistake: none   # a mistake in the first generalized-planner program
