# Candidates (one LLM phrase per observation), VSMA (symbols/vsma=tfidf | embedding), grounding.
defaults:
  - /schema/symbols/symbols@_here_
  - vsma: tfidf
  - _self_
candidates:
  policy: all              # all: one call per observation (the paper); sample: per cluster
  sample_per_cluster: 25
  prompt: candidate.txt    # template in prompts/
  min_magnitude: 0.05      # |velocity| below this is "not moving"
  active_fraction: 0.05    # channels moving in >= 5% of observations appear in the prompt
grounding:
  cell_size_m: 1.0         # one translation step moves one grid cell
  turn_angle_deg: 90.0     # one rotation step turns a quarter
  still_duration_s: 1.0
