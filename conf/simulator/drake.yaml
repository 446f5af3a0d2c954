# Drake (pydrake's MultibodyPlant, SAP contact) instead of PyBullet: the same differential-drive
# base (grail/sim/models/diffdrive_drake.urdf), the same settings, the same 13-value table.
# Needs the optional extra: pip install -e '.[drake]'
defaults:
  - /schema/simulator/drake@_here_
  - _self_
rate_hz: 20.0
physics_hz: 240      # finer than PyBullet's 60: at 60 Hz SAP contact drifts the yaw ~16 mrad from PyBullet's over the 75 s sequence (~4 at 240)
noise_std: 0.02      # Gaussian sensor noise on every value but t, as for PyBullet
robot: diffdrive
room_size_m: 30.0
max_linear_accel: 0.0   # base controller limits (m/s^2, rad/s^2); 0 = none
max_angular_accel: 0.0
