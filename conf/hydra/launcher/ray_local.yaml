# Sweep jobs on Ray (hydra-ray-launcher, pip install -e '.[cluster]'), with a Ray instance that
# this sweep starts on this machine and stops at its end:
#   grail -m hydra/launcher=ray_local transform.k=1,3,10,30 experiment=symbols_only
# For a cluster that is already running (ray start ...), use hydra/launcher=ray_cluster.
defaults:
  - ray
  - _self_
ray:
  init:
    address: null             # a new local Ray instance
    num_cpus: null            # every core of this machine
    include_dashboard: false
    runtime_env:
      env_vars: {LITELLM_LOCAL_MODEL_COST_MAP: "True", MPLBACKEND: Agg}
  remote:
    num_cpus: 1               # one job per core
    max_retries: 2            # a job whose worker process died runs again
