# The paper's transform: f(x) = 2*atan(k*x), after a deadband |x| < deadband -> 0.
defaults:
  - /schema/transform/arctan@_here_
  - _self_
k: 10.0
deadband: 0.05      # |x| below this is no motion (above the sensor noise)
channels: [u, v, w, wx, wy, wz]   # every velocity channel: the robot's own data says which move
