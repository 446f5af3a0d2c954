# A differential-drive base that also drives forward while turning (the paper's future work):
# arcs of radius about 0.4 m beside the four single actions. 84 s, 14 s of each.
defaults:
  - /schema/actuation/actuation@_here_
  - _self_
commands:
  forward: {u: 0.15}
  arc_left: {u: 0.15, wz: 0.39269908169872414}   # forward + pi/8 rad/s
  arc_right: {u: 0.15, wz: -0.39269908169872414}
  left: {wz: 0.7853981633974483}
  right: {wz: -0.7853981633974483}
  still: {}
segments:
  - {action: right, duration_s: 2.5}
  - {action: arc_right, duration_s: 1.5}
  - {action: right, duration_s: 2}
  - {action: forward, duration_s: 2}
  - {action: arc_left, duration_s: 2.5}
  - {action: right, duration_s: 2}
  - {action: left, duration_s: 1.5}
  - {action: still, duration_s: 2}
  - {action: forward, duration_s: 2}
  - {action: right, duration_s: 2.5}
  - {action: arc_left, duration_s: 3}
  - {action: arc_right, duration_s: 1.5}
  - {action: arc_left, duration_s: 3}
  - {action: arc_right, duration_s: 2}
  - {action: forward, duration_s: 1.5}
  - {action: arc_right, duration_s: 2}
  - {action: arc_left, duration_s: 2}
  - {action: left, duration_s: 2.5}
  - {action: arc_left, duration_s: 2}
  - {action: arc_right, duration_s: 2}
  - {action: right, duration_s: 2.5}
  - {action: forward, duration_s: 2.5}
  - {action: right, duration_s: 2}
  - {action: arc_left, duration_s: 1.5}
  - {action: forward, duration_s: 2.5}
  - {action: right, duration_s: 0.5}
  - {action: left, duration_s: 1.5}
  - {action: arc_right, duration_s: 2.5}
  - {action: left, duration_s: 3}
  - {action: still, duration_s: 2.5}
  - {action: forward, duration_s: 3}
  - {action: left, duration_s: 2}
  - {action: forward, duration_s: 0.5}
  - {action: arc_right, duration_s: 2.5}
  - {action: still, duration_s: 1.5}
  - {action: left, duration_s: 2.5}
  - {action: still, duration_s: 1.5}
  - {action: left, duration_s: 1}
  - {action: still, duration_s: 2}
  - {action: still, duration_s: 2}
  - {action: still, duration_s: 2.5}
