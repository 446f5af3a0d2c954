# PyBullet in DIRECT mode (no display): a differential-drive base in an empty room.
defaults:
  - /schema/simulator/pybullet@_here_
  - _self_
rate_hz: 20.0
physics_hz: 240
noise_std: 0.002     # Gaussian sensor noise on every value but t (same units as the value)
robot: diffdrive
room_size_m: 30.0
