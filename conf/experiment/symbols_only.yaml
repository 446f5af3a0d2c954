# @package _global_
# The symbol stage alone: simulate, cluster, label, choose and ground (no domain, no planning).
stages: [simulate, symbols]
