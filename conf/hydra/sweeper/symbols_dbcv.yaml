# Let Optuna choose the transform gain k, HDBSCAN's min_cluster_fraction and its merge distance
# cluster_selection_epsilon for the best label-free score (HDBSCAN's DBCV relative validity;
# sweep_metric=ari would need the evaluation labels):
#   grail -m hydra/sweeper=symbols_dbcv experiment=symbols_only sweep_metric=dbcv
# The best parameters are written to <sweep folder>/optimization_results.yaml and logged on the
# sweep's MLflow parent run; `grail-compare --sweep latest --sort dbcv` lists every trial.
# Without epsilon DBCV prefers many small dense clusters on a real log (105 on a Husky's); the
# ranges keep the gain on the arctangent's bend (k of the data's own scale) and a cluster a held motion.
# On real logs DBCV's choice is worse than the defaults; symbols.search.enabled=true (conf/symbols/default.yaml)
# is the label-free choice that is not: one run, judged by stability, noise and repeated motions.
defaults:
  - optuna
  - _self_
direction: maximize
study_name: symbols_dbcv
n_trials: 24
n_jobs: 1         # trials per batch; raise it with hydra/launcher=joblib
max_failure_rate: 0.25  # a trial whose DBCV is undefined (fewer than 2 clusters) returns NaN: skip it
sampler:
  seed: 0         # reproducible suggestions
  n_startup_trials: 8
params:
  transform.k: tag(log, interval(1.5, 10))
  clustering.min_cluster_fraction: interval(0.01, 0.04)
  clustering.cluster_selection_epsilon: interval(0.1, 0.3)
