# A car-like base with no turn in place: it drives forward, forward while turning (arcs of radius
# about 1 m), or stands. 80 s, 20 s of each.
defaults:
  - /schema/actuation/actuation@_here_
  - _self_
commands:
  forward: {u: 0.15}
  arc_left: {u: 0.15, wz: 0.15}     # radius u / wz = 1 m
  arc_right: {u: 0.15, wz: -0.15}
  still: {}
segments:
  - {action: forward, duration_s: 2}
  - {action: still, duration_s: 3}
  - {action: forward, duration_s: 1.5}
  - {action: still, duration_s: 2}
  - {action: arc_left, duration_s: 2}
  - {action: forward, duration_s: 1.5}
  - {action: forward, duration_s: 3}
  - {action: arc_right, duration_s: 2.5}
  - {action: still, duration_s: 2.5}
  - {action: arc_left, duration_s: 1.5}
  - {action: still, duration_s: 2}
  - {action: arc_right, duration_s: 2}
  - {action: arc_left, duration_s: 2.5}
  - {action: forward, duration_s: 2.5}
  - {action: arc_left, duration_s: 2.5}
  - {action: forward, duration_s: 2.5}
  - {action: arc_right, duration_s: 3}
  - {action: arc_left, duration_s: 1.5}
  - {action: forward, duration_s: 2.5}
  - {action: still, duration_s: 2}
  - {action: arc_left, duration_s: 1.5}
  - {action: still, duration_s: 1.5}
  - {action: arc_right, duration_s: 2}
  - {action: arc_left, duration_s: 3}
  - {action: forward, duration_s: 2}
  - {action: arc_left, duration_s: 1.5}
  - {action: arc_right, duration_s: 1.5}
  - {action: forward, duration_s: 2}
  - {action: still, duration_s: 2.5}
  - {action: arc_right, duration_s: 2.5}
  - {action: arc_left, duration_s: 1.5}
  - {action: arc_right, duration_s: 1.5}
  - {action: still, duration_s: 1.5}
  - {action: still, duration_s: 3}
  - {action: arc_left, duration_s: 2.5}
  - {action: forward, duration_s: 2.5}
  - {action: arc_right, duration_s: 1.5}
  - {action: arc_right, duration_s: 2}
  - {action: arc_right, duration_s: 1.5}
  - {action: arc_right, duration_s: 1.5}
