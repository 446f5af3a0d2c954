# GRAIL: the whole pipeline. `stages` lists what runs, in order (one module each in grail/stages/);
# the groups below choose the parts they use. Read top to bottom:
# simulate (simulator, actuation) -> symbols (transform, clustering, llm candidates, VSMA, grounding)
# -> domain (llm writes PDDL for the task family, the validator checks and it is repaired)
# -> plan (the planner solves every task) -> analysis (rank, prune) -> execution (drive the plans).
defaults:
  - simulator: pybullet
  - actuation: default
  - transform: arctan
  - clustering: hdbscan
  - llm: offline
  - symbols: default
  - task: maze
  - domain: default
  - validator: fast_downward
  - planner: fast_downward
  - execution: pybullet
  - gates: default
  - analysis: default
  - objective: planning_efficiency
  - tracking: mlflow
  - _self_              # before the presets: an experiment may change anything below (e.g. stages)
  - experiment: null
  - optional local: default

stages: [simulate, symbols, domain, plan, analysis, execution]
seed: 0
paths:
  root: ${grail:cwd}                      # where the command runs
  outputs: ${paths.root}/outputs          # run folders, the response store, the MLflow store
  llm_cache: ${paths.outputs}/llm_cache
  mlflow_uri: sqlite:///${paths.outputs}/mlflow.db
  prompts: ${grail:prompts}               # the packaged templates (grail.prompts); a folder of your own to change them
progress: true
# the paper's figures of each run (PNG, embedded in report.html); false for a sweep of many runs whose
# figures nobody will look at: each run then draws none and starts no figure process
figures: true
# what the app returns to a sweeper: "ari" (needs the evaluation column), "dbcv" (HDBSCAN's
# relative validity, needs no labels) or "n_clusters"
sweep_metric: ari

hydra:
  # one folder per run, even for runs started in the same second: the time to the microsecond and
  # a random token of the process (grail.infra.owner also refuses a folder that another live run owns)
  run:
    dir: ${paths.outputs}/runs/${now:%Y-%m-%d}/${now:%H-%M-%S.%f}-${grail:token}
  sweep:
    dir: ${paths.outputs}/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S.%f}-${grail:token}
    subdir: ${hydra.job.num}
  job:
    name: grail  # the app's name: grail.log in each run folder, "grail is powered by Hydra" (else: the module, cli)
    chdir: false
  callbacks:
    config_check:  # a run's composed config is checked before its folder is made (bad value: one line, exit 2)
      _target_: grail.commands.callbacks.ConfigCheckCallback
    run_folder_owner:  # a run (or sweep) claims its folder before anything is written there
      _target_: grail.commands.callbacks.RunFolderOwnerCallback
    mlflow_sweep:  # one MLflow parent run per multirun, the jobs' runs nested under it
      _target_: grail.commands.callbacks.MLflowSweepCallback
