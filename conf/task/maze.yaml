# The paper's task family (Sec. 5): random 10x10 mazes, 30 % of the cells blocked, reach the goal.
_target_: grail.tasks.maze.MazeTask   # its settings' schema: MazeTask.schema
n: 25
rows: 10
cols: 10
blocked_fraction: 0.3
min_distance: 18        # start and goal in opposite corners, as the paper's Fig. 9 numbers imply
goal_facing: false
human_info: maze_info.txt   # prompts/: the maze's predicates, directions, PDDL version (Fig. 5D, blue)
domain_name: grail_maze
training_size: 6        # the generalized planner's training mazes are 6 x 6 (they go into its prompt)
training_blocked_fraction: 0.3
seed: ${seed}
