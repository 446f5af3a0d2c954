# PDDL rule generation for the maze: the prompt from the grounded symbols (green) plus the
# human-provided environment text (blue, prompts/maze_info.txt); Fast Downward checks it on the
# mazes and errors go back to the LLM for up to max_repairs rounds.
defaults:
  - /schema/domain/maze@_here_
  - _self_
prompt: domain.txt
repair_prompt: domain_repair.txt
human_info: maze_info.txt
domain_name: grail_maze
max_repairs: 3
mazes:
  n: 25
  rows: 10
  cols: 10
  blocked_fraction: 0.3
  min_distance: 18      # start and goal in opposite corners, as the paper's Fig. 9 numbers imply
