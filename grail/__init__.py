"""GRAIL: Grounded Robotic Action-Rule Induction through Language Models."""

import os

# litellm fetches its model cost map from GitHub when it is imported unless told to use its
# packaged copy; GRAIL must start without network. Set before any module imports litellm (the
# client, the offline provider, the fault drills), so `grail`, `python -m grail` and `import
# grail` in a script all get it; a value the user exported wins.
os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")

__version__ = "0.1.0"
