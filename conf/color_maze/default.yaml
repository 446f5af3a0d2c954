# The colour-maze experiment of the paper's Fig. 11 (its mazes: task=color_maze). GRAIL writes a
# domain that keeps to white cells, then is asked to invert black and white; tabular Q-learning on
# the same mazes and moves is trained for white, retrained for black from its old Q-table, and
# trained for black from scratch.
invert_prompt: invert.txt         # "Give me the same domain with only a single difference. ..."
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
