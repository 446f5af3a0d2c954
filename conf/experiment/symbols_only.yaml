# @package _global_
# The symbol stage alone: simulate, cluster, label, choose and ground (no domain, no planning).
defaults:
  - override /domain: null
  - override /planner: null
  - override /execution: null
