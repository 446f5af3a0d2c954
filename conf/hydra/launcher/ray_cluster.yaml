# Sweep jobs on a running Ray cluster (hydra-ray-launcher, pip install -e '.[cluster]'):
#   ray start --head --port=6380                       # on the head node
#   ray start --address=HEAD:6380                      # on every other node
#   grail -m hydra/launcher=ray_cluster hydra.launcher.ray.init.address=HEAD:6380 transform.k=1,3,10,30
# Every node needs this checkout installed at the same path, and paths.outputs on a file system
# they all share (the run folders, the sweep's parent-run record). Use one MLflow server
# (tracking=mlflow_server) and one Redis response store (llm.store=redis) for the whole cluster.
# A real provider's API key must be in the environment of `ray start` on every node: it is never
# passed through the config.
defaults:
  - ray
  - _self_
ray:
  init:
    address: ${oc.env:RAY_ADDRESS,auto}   # HOST:PORT of the head node; auto: the one started on this machine
    object_store_memory: null              # the cluster's own setting (Ray refuses it when connecting)
    runtime_env:
      env_vars: {LITELLM_LOCAL_MODEL_COST_MAP: "True", MPLBACKEND: Agg}
  remote:
    num_cpus: 1               # one job per core
    max_retries: 2            # a job whose node died runs again on another node, in the same folder; a job
                              # lost 3 times stops the sweep with Ray's NodeDiedError (README, "On a cluster")
