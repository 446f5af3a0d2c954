# Candidates (one LLM phrase per observation), VSMA (symbols/vsma=tfidf | embedding), grounding.
defaults:
  - vsma: tfidf
  - _self_
candidates:
  policy: all              # all: every observation is labelled (the paper); sample: a sample per cluster
  sample_per_cluster: 25
  prompt: candidate.txt    # template in prompts/: one observation per request
  max_tokens: 32           # a 1-3 word phrase: the answer budget of one observation
  rows_per_request: 25     # observations labelled by one request (rows_prompt); 1: a request each, as in the paper
  rows_prompt: candidate_rows.txt
  min_magnitude: 0.05      # |velocity| below this is "not moving"
  active_fraction: 0.05    # channels moving in >= 5% of observations appear in the prompt
grounding:
  cell_size_m: 1.0         # one translation step moves one grid cell
  turn_angle_deg: 90.0     # one rotation step turns a quarter
  still_duration_s: 1.0
# The unsupervised choice of transform.k, clustering.min_cluster_fraction and cluster_selection_epsilon
# (symbols.search.enabled=true). Each combination below and the run's own settings are clustered on one
# sample of the log and ranked, first key first: at most max_symbols clusters; more distinct grounded
# motions (sign patterns of the moving channels); then score = stability - noise - repeated, where
# stability is the mean ARI between the sample's clustering and those of `resamples` random subsets of
# resample_fraction of it, noise the share of rows left as noise, repeated the share of rows in clusters
# whose motion repeats a larger cluster's. The run's own settings start `margin` ahead on the score.
# No label or regime is read; search.csv in the run folder lists every candidate.
search:
  enabled: false
  k: [1.5, 3.0, 6.0, 10.0]
  min_cluster_fraction: [0.01, 0.02, 0.04]
  cluster_selection_epsilon: [0.2, 0.3]
  max_symbols: 6
  sample_rows: 3000
  resamples: 3
  resample_fraction: 0.8
  margin: 0.005
