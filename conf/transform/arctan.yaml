# The paper's transform with a scale from the data: f(x) = 2*atan(k*x/s), after a deadband |x| < deadband -> 0.
defaults:
  - /schema/transform/arctan@_here_
  - _self_
k: 3.0
deadband: 0.05      # |x| below this is no motion (above the sensor noise)
channels: [u, v, w, wx, wy, wz]   # every velocity channel: the robot's own data says which move
scale: percentile   # s: the scale_percentile of the moving magnitudes, shared by the channels of one kind
                    #   (linear, angular); none: s = 1, the paper's 2*atan(k*x) on SI values (with k: 10)
scale_percentile: 50
