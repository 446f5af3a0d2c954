# A recorded robot log instead of a simulation: simulator=replay simulator.path=<log>.
# CSV/Parquet (with a column mapping and units), ROS 1 bags (.bag), ROS 2 bags (a folder, or a
# .db3) and MCAP files (.mcap) with nav_msgs/Odometry (and optionally sensor_msgs/Imu).
# The log's rate is measured from its timestamps; the table keeps it, or is resampled to rate_hz
# (poses interpolated, velocities averaged into bins from a log >= 1.5x faster, else interpolated),
# and converted to the 13 body-frame values. Any steady rate is accepted; gaps and irregular intervals are refused.
defaults:
  - /schema/simulator/replay@_here_
  - _self_
path: ???               # the log file, or the folder of a ROS 2 bag
format: auto            # auto (from the name) | csv | parquet | rosbag1 | rosbag2 | mcap
rate_hz: null           # the table GRAIL analyses: null keeps the log's own rate; a number resamples to it
drive_rate_hz: 20.0     # plans are driven in the simulated maze (stages domain, execution) at this rate
max_jitter: 0.25        # refused above: the median deviation of the sample intervals from their median, / median
max_gap_s: 0.5          # refused: a longer gap between two samples (or a log slower than one sample per max_gap_s)
max_table_mb: 512       # a larger CSV/Parquet log is refused (it is read whole)
# CSV/Parquet: GRAIL name -> column in the file (unmapped names are looked up as they are).
# Needs t, x, y and yaw (or qx, qy, qz, qw); a velocity without a column is computed from the poses.
columns: {}              # e.g. {t: stamp_ms, yaw: heading_deg}; unmapped names are looked up as they are
units: {time: s, length: m, angle: rad, linear_velocity: m/s, angular_velocity: rad/s}
velocity_frame: body    # body | world: the frame the log's velocities are in
label_column: null      # a column of known actions, kept for evaluation (ARI) only
# ROS bags and MCAP files
odometry_topic: /odom
imu_topic: null         # e.g. /imu: its gyro gives wx, wy, wz, its orientation roll and pitch
cmd_vel_topic: null     # e.g. /cmd_vel (geometry_msgs/Twist or TwistStamped): each sample's label is the
                        #   last command before it, named like the actuation's actions (forward, left, ...)
cmd_vel_timeout_s: 0.5  # a command older than this counts as none: "still" (a base controller's timeout)
stamps: header          # header (message stamps) | log (the recorder's receive times)
# plan execution drives the plans in a simulated maze with this robot
robot: diffdrive        # (at execution.physics_hz)
