# PyBullet in DIRECT mode (no display): a differential-drive base in an empty room.
defaults:
  - /schema/simulator/pybullet@_here_
  - _self_
rate_hz: 20.0
physics_hz: 60       # 3 physics steps per 20 Hz sample: the odometry differs from 240 Hz by < 1/8 of the noise
noise_std: 0.02      # Gaussian sensor noise on every value but t (wheel-odometry scale, in its units)
robot: diffdrive
room_size_m: 30.0
max_linear_accel: 0.0   # base controller limits (m/s^2, rad/s^2); 0 = none
max_angular_accel: 0.0
