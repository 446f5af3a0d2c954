# A local Ollama server (http://localhost:11434 by default).
defaults:
  - /schema/llm/llm@_here_
  - _self_
model: ollama/llama3.1
api_base: http://localhost:11434
timeout_s: 120.0
concurrency: 2
