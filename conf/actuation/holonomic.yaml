# @package _global_
# An omnidirectional base (the paper's MOVO has one): it also strafes and moves backward.
# 84 s, one action at a time, 12 s of each. Choosing it also chooses the omni robot model.
defaults:
  - /schema/actuation/actuation@actuation
  - _self_
simulator:
  robot: omni
actuation:
  commands:
    forward: {u: 0.15}
    backward: {u: -0.15}
    strafe_left: {v: 0.15}      # +y: to the left
    strafe_right: {v: -0.15}
    left: {wz: 0.7853981633974483}
    right: {wz: -0.7853981633974483}
    still: {}
  segments:
    - {action: strafe_right, duration_s: 3}
    - {action: left, duration_s: 2}
    - {action: backward, duration_s: 3}
    - {action: still, duration_s: 2}
    - {action: forward, duration_s: 3}
    - {action: strafe_right, duration_s: 2}
    - {action: forward, duration_s: 1.5}
    - {action: right, duration_s: 3}
    - {action: strafe_right, duration_s: 2}
    - {action: right, duration_s: 1.5}
    - {action: left, duration_s: 1.5}
    - {action: forward, duration_s: 1.5}
    - {action: strafe_left, duration_s: 2}
    - {action: right, duration_s: 1.5}
    - {action: strafe_right, duration_s: 2.5}
    - {action: left, duration_s: 2}
    - {action: right, duration_s: 2}
    - {action: still, duration_s: 2.5}
    - {action: strafe_right, duration_s: 1.5}
    - {action: still, duration_s: 1.5}
    - {action: strafe_right, duration_s: 1}
    - {action: left, duration_s: 1.5}
    - {action: strafe_left, duration_s: 2.5}
    - {action: backward, duration_s: 2.5}
    - {action: forward, duration_s: 1.5}
    - {action: still, duration_s: 1.5}
    - {action: left, duration_s: 1.5}
    - {action: strafe_left, duration_s: 3}
    - {action: forward, duration_s: 1.5}
    - {action: backward, duration_s: 2}
    - {action: strafe_left, duration_s: 1.5}
    - {action: right, duration_s: 3}
    - {action: left, duration_s: 3}
    - {action: forward, duration_s: 2}
    - {action: left, duration_s: 0.5}
    - {action: forward, duration_s: 1}
    - {action: right, duration_s: 1}
    - {action: strafe_left, duration_s: 1.5}
    - {action: backward, duration_s: 2}
    - {action: strafe_left, duration_s: 1.5}
    - {action: backward, duration_s: 2.5}
    - {action: still, duration_s: 2}
    - {action: still, duration_s: 2.5}
