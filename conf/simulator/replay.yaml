# A recorded robot log instead of a simulation: simulator=replay simulator.path=<log>.
# CSV/Parquet (with a column mapping and units), ROS 1 bags (.bag), ROS 2 bags (a folder, or a
# .db3) and MCAP files (.mcap) with nav_msgs/Odometry (and optionally sensor_msgs/Imu).
# The log is resampled to rate_hz and converted to the 13 body-frame values.
defaults:
  - /schema/simulator/replay@_here_
  - _self_
path: ???               # the log file, or the folder of a ROS 2 bag
format: auto            # auto (from the name) | csv | parquet | rosbag1 | rosbag2 | mcap
rate_hz: 20.0           # the table GRAIL analyses
log_rate_hz: null       # the rate the log was recorded at (null = rate_hz); a log farther than
rate_tolerance: 0.25    #   rate_tolerance from it is rejected, as is a gap longer than max_gap_s
max_gap_s: 0.5
# CSV/Parquet: GRAIL name -> column in the file (unmapped names are looked up as they are).
# Needs t, x, y and yaw (or qx, qy, qz, qw); a velocity without a column is computed from the poses.
columns: {}              # e.g. {t: stamp_ms, yaw: heading_deg}; unmapped names are looked up as they are
units: {time: s, length: m, angle: rad, linear_velocity: m/s, angular_velocity: rad/s}
velocity_frame: body    # body | world: the frame the log's velocities are in
label_column: null      # a column of known actions, kept for evaluation (ARI) only
# ROS bags and MCAP files
odometry_topic: /odom
imu_topic: null         # e.g. /imu: its gyro gives wx, wy, wz, its orientation roll and pitch
stamps: header          # header (message stamps) | log (the recorder's receive times)
# plan execution drives the plans in a simulated maze with this robot
robot: diffdrive
physics_hz: 240
