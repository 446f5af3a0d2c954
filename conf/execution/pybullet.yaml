# Close the loop: the robot drives the plans in a PyBullet maze with its grounded motor primitives.
enabled: true
mazes: 2                # how many of the mazes to drive (0 = none; task.n = every one); the semantic check always runs
physics_hz: 60          # physics steps per second while driving: 3 per 20 Hz control step is all the controller needs
correction: true        # between steps: turn to the nearest grid heading, drive to the cell centre (no turn in place: forward only)
semantic_check: true    # each primitive from each heading vs what its PDDL action predicts
workers: 0
