# Fast Downward (the build bundled with up-fast-downward) as the plan stage's planner: the validator's
# settings (conf/validator/fast_downward.yaml, where each value and its reason is stated once), optimal A*.
defaults:
  - /validator/fast_downward@_here_
  - _self_
