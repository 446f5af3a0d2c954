# The initial actuation sequence (75 s): one action at a time, as in the paper. A slow forward
# speed beside brisk turns, as for a cautious indoor base: the magnitudes differ by channel, which
# is what defeats clustering on raw values (Fig. 3B). A segment may add `scale: 0.8` to vary a speed.
# The action names reach the trajectory only as its evaluation column; the method never reads them.
defaults:
  - /schema/actuation/actuation@_here_
  - _self_
commands:
  forward: {u: 0.15}                 # m/s
  left: {wz: 0.7853981633974483}     # +pi/4 rad/s: counter-clockwise seen from above
  right: {wz: -0.7853981633974483}   # -pi/4 rad/s: clockwise
  still: {}
segments:
  - {action: still, duration_s: 2}
  - {action: forward, duration_s: 4}
  - {action: left, duration_s: 2}
  - {action: forward, duration_s: 3}
  - {action: still, duration_s: 1}
  - {action: right, duration_s: 3}
  - {action: forward, duration_s: 4}
  - {action: left, duration_s: 1}
  - {action: still, duration_s: 2}
  - {action: forward, duration_s: 2}
  - {action: right, duration_s: 2}
  - {action: forward, duration_s: 3}
  - {action: still, duration_s: 2}
  - {action: left, duration_s: 4}
  - {action: forward, duration_s: 4}
  - {action: right, duration_s: 2}
  - {action: still, duration_s: 2}
  - {action: left, duration_s: 2}
  - {action: forward, duration_s: 3}
  - {action: right, duration_s: 2}
  - {action: forward, duration_s: 2}
  - {action: still, duration_s: 2}
  - {action: left, duration_s: 2}
  - {action: right, duration_s: 4}
  - {action: still, duration_s: 1}
  - {action: forward, duration_s: 3}
  - {action: left, duration_s: 2}
  - {action: forward, duration_s: 2}
  - {action: still, duration_s: 1}
  - {action: right, duration_s: 2}
  - {action: left, duration_s: 2}
  - {action: still, duration_s: 2}
