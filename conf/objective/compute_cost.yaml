# Minimal compute cost: prune the least important rules as long as every task stays solvable,
# whatever the plans' extra length (set max_cost_increase_pct to cap it).
name: compute_cost
max_cost_increase_pct: null
