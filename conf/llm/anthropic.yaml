defaults:
  - /schema/llm/llm@_here_
  - _self_
model: anthropic/claude-sonnet-4-5
api_key_env: ANTHROPIC_API_KEY
concurrency: 4
