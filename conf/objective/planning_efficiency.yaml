# Optimal planning efficiency: keep every rule whose removal raises the plan cost; prune only
# rules (least important first) whose removal keeps every task solved at the same total cost.
name: planning_efficiency
max_cost_increase_pct: 0.0
