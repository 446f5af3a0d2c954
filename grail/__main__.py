"""``python -m grail``: the same app as the ``grail`` command."""

from grail.cli import main

if __name__ == "__main__":
    main()
