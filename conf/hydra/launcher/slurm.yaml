# Sweep jobs as a Slurm job array through hydra-submitit-launcher:
#   grail -m hydra/launcher=slurm hydra.launcher.partition=<partition> transform.k=1,3,10,30
# Each job is a symbol (or full) pipeline run: 2 cores and a few GB are plenty. Logs of each job
# go to <sweep folder>/.submitit/<job id>/; run folders stay under outputs/multirun/ as usual, so
# paths.outputs must be on a file system the compute nodes share.
defaults:
  - submitit_slurm
  - _self_
timeout_min: 60
cpus_per_task: 2
mem_gb: 8
nodes: 1
tasks_per_node: 1
array_parallelism: 64
partition: null   # the cluster's default partition unless given
account: null
