"""Developer tools that are not part of a run: ``python -m grail.tools.repairs`` (``make repairs``)."""
