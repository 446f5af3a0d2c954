# Minimal compute cost: prune the least important rules as long as every task stays solvable,
# whatever the plans' extra length (set max_cost_increase_pct to cap it).
defaults:
  - /schema/objective/compute_cost@_here_
  - _self_
name: compute_cost
max_cost_increase_pct: null
