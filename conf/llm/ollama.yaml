# A local Ollama server (http://localhost:11434 by default).
defaults:
  - /schema/llm/llm@_here_
  - _self_
model: ollama/llama3.1
api_base: http://localhost:11434
api_key_env: OLLAMA_API_KEY
api_key_optional: true  # a local Ollama needs none
timeout_s: 120.0
concurrency: 2
