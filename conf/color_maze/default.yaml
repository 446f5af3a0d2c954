# The colour maze of the paper's Fig. 11: start green, goal blue, red edge, every other cell white or
# black, with a white and a black start-goal path (checked by search). GRAIL writes a domain that
# keeps to white cells, then is asked to invert black and white; tabular Q-learning on the same maze
# and moves is trained for white, retrained for black from its old Q-table, and trained for black
# from scratch.
defaults:
  - /schema/color_maze/default@_here_
  - _self_
rows: 10                # including the red edge: 8 x 8 inner cells
cols: 10
white_fraction: 0.5     # colour of the cells off the two guaranteed paths
min_distance: 10        # start-goal Manhattan distance (14 = opposite inner corners)
seeds: 5                # maze i and Q-learning agent i for i = 0..seeds-1 (mean and spread)
prompt: domain.txt
repair_prompt: domain_repair.txt
human_info: color_maze_info.txt   # the only part of the domain prompt that differs from the maze's
invert_prompt: invert.txt         # "Give me the same domain with only a single difference. ..."
domain_name: grail_color_maze
max_repairs: 3
qlearning:
  alpha: 0.1            # learning rate (the paper)
  gamma: 0.9            # discount factor (the paper)
  epsilon_start: 1.0    # epsilon-greedy; the schedule restarts for the retraining
  epsilon_min: 0.05
  epsilon_decay: 0.99   # per episode
  retrain_epsilon: restart   # restart: as a fresh training, only the Q-table differs; continue: go on from the first training's epsilon
  reward_step: -1.0
  reward_goal: 100.0
  reward_forbidden: -100.0   # entering a cell of the wrong colour ends the episode
  reward_wall: -10.0         # bumping into a red edge cell (the robot stays)
  max_episodes: 3000
  max_steps: 200
