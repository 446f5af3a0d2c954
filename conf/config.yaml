# GRAIL: the whole pipeline, one group per stage. Read top to bottom:
# simulate (simulator, actuation) -> transform -> clustering -> llm candidates -> symbols
# -> domain (LLM, repaired) -> planner (Fast Downward on the mazes) -> execution (PyBullet).
defaults:
  - grail_schema
  - simulator: pybullet
  - actuation: default
  - transform: arctan
  - clustering: hdbscan
  - llm: offline
  - symbols: default
  - domain: maze
  - planner: fast_downward
  - execution: pybullet
  - analysis: default
  - objective: planning_efficiency
  - tracking: mlflow
  - experiment: null
  - optional local: default
  - _self_

seed: 0
progress: true
# what the app returns to a sweeper: "ari" (needs the evaluation column), "dbcv" (HDBSCAN's
# relative validity, needs no labels) or "n_clusters"
sweep_metric: ari

hydra:
  run:
    dir: ${paths.outputs}/runs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: ${paths.outputs}/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
  callbacks:
    mlflow_sweep:  # one MLflow parent run per multirun, the jobs' runs nested under it
      _target_: grail.callbacks.MLflowSweepCallback
