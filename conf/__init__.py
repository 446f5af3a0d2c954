"""The Hydra config repository: installed as the package ``grail.conf`` (see setup.py)."""
