"""The command-line entry points: ``grail`` (a Hydra app), ``grail-compare``, ``grail-analyze``, ``make ui``."""
