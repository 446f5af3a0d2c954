"""The app's configuration, one module per job.

- :mod:`grail.config.resolvers`: where things are (``conf/``, ``prompts/``, the checkout) and ``${grail:...}``;
- :mod:`grail.config.bounds`: valid ranges declared on a schema's fields, and their check;
- :mod:`grail.config.schemas`: the parts' schemas in Hydra's ConfigStore;
- :mod:`grail.config.validation`: a composed config checked (one line per error) and built.

The names below are the ones the rest of GRAIL imports.
"""

from grail.config.bounds import bounded, check_bounds
from grail.config.resolvers import CONF_DIR, PROMPTS_DIR, REPO_ROOT, package_folder
from grail.config.schemas import SCHEMAS, GrailConfig, register_configs
from grail.config.validation import build, one_line, validate

__all__ = ["CONF_DIR", "PROMPTS_DIR", "REPO_ROOT", "SCHEMAS", "GrailConfig", "bounded", "build", "check_bounds",
           "one_line", "package_folder", "register_configs", "validate"]
