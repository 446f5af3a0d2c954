# Per-channel z-score, the usual preprocessing, for comparison.
defaults:
  - /schema/transform/standard@_here_
  - _self_
channels: [u, v, w, wx, wy, wz]
