# The colour maze of the paper's Fig. 11: start green, goal blue, red edge, every other cell white or
# black, with a white and a black start-goal path (checked by search); keep to white cells.
_target_: grail.tasks.color_maze.ColorMazeTask   # its settings' schema: ColorMazeTask.schema
n: 5                    # maze i and Q-learning agent i for i = 0..n-1 (mean and spread)
rows: 10                # including the red edge: 8 x 8 inner cells
cols: 10
white_fraction: 0.5     # colour of the cells off the two guaranteed paths
min_distance: 10        # start-goal Manhattan distance (14 = opposite inner corners)
human_info: color_maze_info.txt   # the only part of the domain prompt that differs from the maze's
domain_name: grail_color_maze
seed: ${seed}
