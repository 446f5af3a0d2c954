"""``python -m grail``: the same app as the ``grail`` command (through a running ``grail-server``, if any)."""

from grail.server.client import launch

if __name__ == "__main__":
    launch("grail")
