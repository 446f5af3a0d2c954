# The initial actuation sequence: one action at a time, as in the paper (75 s).
# The action names are for evaluation only: the method sees nothing but the odometry.
defaults:
  - /schema/actuation/actuation@_here_
  - _self_
commands:
  forward: {u: 0.5, v: 0.0, wz: 0.0}
  left: {u: 0.0, v: 0.0, wz: 0.7853981634}    # +pi/4 rad/s: counter-clockwise
  right: {u: 0.0, v: 0.0, wz: -0.7853981634}  # -pi/4 rad/s: clockwise
  still: {u: 0.0, v: 0.0, wz: 0.0}
segments:
  - {action: still, duration_s: 2}
  - {action: forward, duration_s: 3}
  - {action: left, duration_s: 2}
  - {action: forward, duration_s: 3}
  - {action: still, duration_s: 1}
  - {action: right, duration_s: 2}
  - {action: forward, duration_s: 4}
  - {action: left, duration_s: 2}
  - {action: still, duration_s: 2}
  - {action: forward, duration_s: 3}
  - {action: right, duration_s: 2}
  - {action: forward, duration_s: 3}
  - {action: still, duration_s: 1}
  - {action: left, duration_s: 2}
  - {action: forward, duration_s: 2}
  - {action: right, duration_s: 2}
  - {action: still, duration_s: 2}
  - {action: forward, duration_s: 4}
  - {action: left, duration_s: 2}
  - {action: left, duration_s: 2}
  - {action: still, duration_s: 1}
  - {action: forward, duration_s: 3}
  - {action: right, duration_s: 2}
  - {action: still, duration_s: 2}
  - {action: forward, duration_s: 3}
  - {action: right, duration_s: 2}
  - {action: still, duration_s: 2}
  - {action: forward, duration_s: 2}
  - {action: left, duration_s: 2}
  - {action: still, duration_s: 2}
  - {action: right, duration_s: 2}
  - {action: forward, duration_s: 2}
  - {action: still, duration_s: 2}
  - {action: forward, duration_s: 2}
