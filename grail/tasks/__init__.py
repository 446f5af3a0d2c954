"""Task families: what the planning tasks are (see :mod:`grail.tasks.base`)."""
