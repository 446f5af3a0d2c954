# One MLflow tracking server for many runs, machines or sweep jobs (runs and artifacts go through it):
#   mlflow server --backend-store-uri sqlite:///mlflow.db --artifacts-destination ./mlartifacts \
#                 --host 127.0.0.1 --port 5000
#   grail tracking=mlflow_server tracking.tracking_uri=http://127.0.0.1:5000
defaults:
  - /schema/tracking/mlflow@_here_
  - _self_
enabled: true
tracking_uri: ${oc.env:MLFLOW_TRACKING_URI,http://127.0.0.1:5000}
experiment: grail
