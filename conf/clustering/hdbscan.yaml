defaults:
  - /schema/clustering/hdbscan@_here_
  - _self_
min_cluster_size: null       # null: min_cluster_fraction of the samples (at least 30); a number: that many
min_cluster_fraction: 0.02   # a motion holds for at least 2 % of the log (30 samples of 1,500)
min_samples: null
cluster_selection_epsilon: 0.2   # clusters closer than this (in transformed units, of +-pi) are one
cluster_selection_method: eom
metric: euclidean
allow_single_cluster: false
max_fit_rows: 10000   # a longer log is fitted on a seeded sample of this many rows (sizes count rows of it), the
                      #   rest assigned by HDBSCAN's approximate_predict, and candidates.policy=all labels the sample;
                      #   every log in tests/data/real (at most 9,666 rows) is fitted whole; an hour at 50 Hz
                      #   (180,000 rows) is measured against 60 s and 2 GiB by make bench SECTIONS=scale; null: every row
