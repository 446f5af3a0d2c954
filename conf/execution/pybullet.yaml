# Close the loop: the robot drives the plans in a PyBullet maze with its grounded motor primitives.
defaults:
  - /schema/execution/execution@_here_
  - _self_
enabled: true
mazes: 25               # how many of the mazes to drive (0 = none)
correction: true        # between steps: turn to the nearest grid heading, drive to the cell centre
semantic_check: true    # each primitive from each heading vs what its PDDL action predicts
workers: 0
