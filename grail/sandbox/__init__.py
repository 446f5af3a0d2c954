"""Untrusted, LLM-written Python run in separate limited processes (:mod:`.runner`, :mod:`.worker`), and its drills."""
