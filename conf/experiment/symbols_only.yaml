# @package _global_
# The symbol stage alone (the default pipeline today).
objective: ari
