"""MLflow tracking: the run's side (:mod:`.tracker`, never imports mlflow) and its MLflow process (:mod:`.worker`)."""
