# Any server that speaks the OpenAI API (vLLM, LM Studio, llama.cpp, a proxy): set api_base and the
# model it serves, with litellm's openai/ prefix (the run checks its /models list first):
#   grail llm=openai_compatible llm.api_base=http://127.0.0.1:8000/v1 llm.model=openai/Qwen2.5-7B-Instruct
defaults:
  - /schema/llm/llm@_here_
  - _self_
model: openai/local-model
api_base: http://127.0.0.1:8000/v1
api_key_env: OPENAI_COMPATIBLE_API_KEY
api_key_optional: true  # local servers need none; set the variable for a proxy that does
concurrency: 4
