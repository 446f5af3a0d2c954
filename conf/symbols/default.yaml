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
