defaults:
  - /schema/tracking/mlflow@_here_
  - _self_
enabled: true
tracking_uri: ${paths.mlflow_uri}   # default: SQLite under outputs/; any MLflow URI works
experiment: grail
