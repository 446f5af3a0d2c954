"""Rebuild the converted real logs in this folder from their public sources (see each SOURCE.md).

Usage: python tests/data/real/convert.py <name> <source file or folder>
  plaza1_mower  <gtsam checkout>/examples/Data/Plaza1_DR.txt
  kitti00_car   <evo checkout>/test/data      (KITTI_00_gt.txt and KITTI_00_gt_times.txt)
  comma2k19_rav4 <comma2k19 checkout>/Example_1/b0c9d2329ad1606b|2018-08-02--08-34-47/40

The two ROS bags (husky_rl_test1, jackal_rl_test2) are kept as they were published. Each CSV
written here is what ``simulator=replay`` reads: ``t, x, y, (z,) yaw`` and the velocities the
source measured; a velocity the source does not have is left out, so GRAIL derives it from the
poses and says so.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).parent


def _write(name: str, frame: pd.DataFrame) -> Path:
    path = HERE / name / f"{name}.csv"
    frame.to_csv(path, index=False, float_format="%.6g")
    return path


def plaza1(source: Path) -> pd.DataFrame:
    """CMU ranging-radio data set "Plaza 1" dead reckoning: per sample the distance travelled and the
    heading change since the previous sample. u and wz are those over the interval; the pose is
    their integral (midpoint heading)."""
    data = np.loadtxt(source)
    t, distance, turn = data[1:, 0], data[1:, 1], data[1:, 2]
    dt = np.diff(data[:, 0])
    yaw = np.cumsum(turn)
    mid = yaw - turn / 2
    x, y = np.cumsum(distance * np.cos(mid)), np.cumsum(distance * np.sin(mid))
    return pd.DataFrame({"t": t - data[0, 0], "x": x, "y": y, "yaw": np.arctan2(np.sin(yaw), np.cos(yaw)),
                         "u": distance / dt, "wz": turn / dt})


def kitti00(source: Path) -> pd.DataFrame:
    """KITTI odometry sequence 00 ground truth: camera poses (x right, y down, z ahead) at the
    camera's frame times. The ground plane is the camera's x-z plane: x ahead = z_cam, y left =
    -x_cam, z up = -y_cam; yaw is the heading of the camera's optical axis in that plane."""
    poses = np.loadtxt(source / "KITTI_00_gt.txt").reshape(-1, 3, 4)
    times = np.loadtxt(source / "KITTI_00_gt_times.txt")
    forward = poses[:, :, 2]  # the optical axis in the first camera's frame
    return pd.DataFrame({"t": times, "x": poses[:, 2, 3], "y": -poses[:, 0, 3], "z": -poses[:, 1, 3],
                         "yaw": np.arctan2(-forward[:, 0], forward[:, 2])})


def comma2k19(source: Path) -> pd.DataFrame:
    """comma2k19 example segment (Toyota RAV4, highway 280): the fused global pose (ECEF) at the
    camera's 20 Hz frame times, the CAN wheel speed and the phone IMU's gyro (forward, right, down),
    both averaged into each frame's interval. Pose in a local east-north-up frame at the first frame."""
    def load(rel: str) -> np.ndarray:
        return np.load(source / rel, allow_pickle=False)

    t = load("global_pose/frame_times")
    ecef = load("global_pose/frame_positions")
    quat = load("global_pose/frame_orientations")  # w, x, y, z: the device frame in ECEF
    lat, lon = _geodetic(ecef[0])
    enu = _ecef_to_enu(lat, lon)
    local = (ecef - ecef[0]) @ enu.T
    from scipy.spatial.transform import Rotation

    rotation = Rotation.from_quat(quat[:, [1, 2, 3, 0]])
    ahead = rotation.apply([1.0, 0.0, 0.0]) @ enu.T  # the device's forward axis, east-north-up
    edges = np.r_[t[0] - 0.025, (t[1:] + t[:-1]) / 2, t[-1] + 0.025]

    def binned(stamps: np.ndarray, values: np.ndarray) -> np.ndarray:
        index = np.digitize(stamps, edges) - 1
        keep = (index >= 0) & (index < len(t))
        sums = np.bincount(index[keep], values[keep], minlength=len(t))
        counts = np.bincount(index[keep], minlength=len(t))
        return np.interp(np.arange(len(t)), np.flatnonzero(counts), sums[counts > 0] / counts[counts > 0])

    speed = binned(load("processed_log/CAN/speed/t"), load("processed_log/CAN/speed/value")[:, 0])
    gyro_t, gyro = load("processed_log/IMU/gyro/t"), load("processed_log/IMU/gyro/value")
    return pd.DataFrame({"t": t - t[0], "x": local[:, 0], "y": local[:, 1], "z": local[:, 2],
                         "yaw": np.arctan2(ahead[:, 1], ahead[:, 0]), "u": speed,
                         "wx": binned(gyro_t, gyro[:, 0]), "wy": binned(gyro_t, -gyro[:, 1]),
                         "wz": binned(gyro_t, -gyro[:, 2])})


def _geodetic(ecef: np.ndarray) -> tuple[float, float]:
    """Latitude and longitude (rad) of an ECEF point (WGS84, Bowring's one-step formula)."""
    a, e2 = 6378137.0, 6.69437999014e-3
    b = a * np.sqrt(1 - e2)
    x, y, z = ecef
    p = np.hypot(x, y)
    theta = np.arctan2(z * a, p * b)
    lat = np.arctan2(z + (e2 * a**2 / b**2) * b * np.sin(theta) ** 3, p - e2 * a * np.cos(theta) ** 3)
    return float(lat), float(np.arctan2(y, x))


def _ecef_to_enu(lat: float, lon: float) -> np.ndarray:
    return np.array([[-np.sin(lon), np.cos(lon), 0.0],
                     [-np.sin(lat) * np.cos(lon), -np.sin(lat) * np.sin(lon), np.cos(lat)],
                     [np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)]])


CONVERTERS = {"plaza1_mower": plaza1, "kitti00_car": kitti00, "comma2k19_rav4": comma2k19}

if __name__ == "__main__":
    name, source = sys.argv[1], Path(sys.argv[2])
    print(_write(name, CONVERTERS[name](source)))
