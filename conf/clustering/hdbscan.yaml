defaults:
  - /schema/clustering/hdbscan@_here_
  - _self_
min_cluster_size: 30
min_samples: null
cluster_selection_epsilon: 0.0
cluster_selection_method: eom
metric: euclidean
allow_single_cluster: false
