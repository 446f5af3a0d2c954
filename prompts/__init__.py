"""The prompt templates: installed as the package ``grail.prompts`` (see setup.py)."""
