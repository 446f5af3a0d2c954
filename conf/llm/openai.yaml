defaults:
  - /schema/llm/llm@_here_
  - _self_
model: openai/gpt-4o
api_key_env: OPENAI_API_KEY
embedding_model: openai/text-embedding-3-small
concurrency: 8
