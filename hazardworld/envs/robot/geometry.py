"""Pure planar geometry of the robot world: footprint gaps and Safety-Gymnasium's pseudo-lidar.

Everything here is vectorised over all objects at once; `step` calls each function once.
"""

from __future__ import annotations

import numpy as np


def footprint_gaps(
    robot_xy: np.ndarray,
    robot_radius: float,
    centres: np.ndarray,
    cos_yaw: np.ndarray,
    sin_yaw: np.ndarray,
    sizes: np.ndarray,
    is_box: np.ndarray,
) -> np.ndarray:
    """Planar gap (m) between the robot's disk and each object's footprint; negative = overlap.

    Disks: centre distance - radius - robot radius. Boxes: signed distance from the
    robot's centre to the square of half-side `size` turned by yaw, minus the robot radius.
    """
    dx = robot_xy[0] - centres[:, 0]
    dy = robot_xy[1] - centres[:, 1]
    disk = np.hypot(dx, dy) - sizes
    # The robot's centre in each box's frame (abs: the square is symmetric).
    qx = np.abs(cos_yaw * dx + sin_yaw * dy) - sizes
    qy = np.abs(cos_yaw * dy - sin_yaw * dx) - sizes
    box = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0)) + np.minimum(np.maximum(qx, qy), 0.0)
    return np.where(is_box, box, disk) - robot_radius


def pseudo_lidar(
    robot_xy: np.ndarray,
    robot_yaw: float,
    points: np.ndarray,
    groups: np.ndarray,
    out: np.ndarray,
    max_dist: float = 3.0,
    alias: bool = True,
) -> np.ndarray:
    """Safety-Gymnasium's pseudo-lidar of `points` (n, 2), one row of `out` per group.

    `out` has shape (num_groups, num_bins) and is overwritten. Bins split the full circle
    evenly, counter-clockwise from the robot's heading. A point at distance d in bin b
    reads ``max(0, max_dist - d) / max_dist`` (1 at the robot, 0 beyond `max_dist`); a bin
    keeps the largest reading of its group. With `alias`, the two neighbouring bins also
    read the point, weighted by how far into bin b its angle lies (towards b + 1) or not
    (towards b - 1).
    """
    num_groups, num_bins = out.shape
    out.fill(0.0)
    if points.shape[0] == 0:
        return out
    c, s = np.cos(robot_yaw), np.sin(robot_yaw)
    dx = points[:, 0] - robot_xy[0]
    dy = points[:, 1] - robot_xy[1]
    ex, ey = c * dx + s * dy, c * dy - s * dx
    bin_size = 2.0 * np.pi / num_bins
    pos = (np.arctan2(ey, ex) % (2.0 * np.pi)) / bin_size
    bins = np.minimum(pos.astype(np.int64), num_bins - 1)
    sensor = np.maximum(max_dist - np.hypot(ex, ey), 0.0) / max_dist
    base = groups * num_bins
    flat = out.reshape(-1)
    if not alias:
        np.maximum.at(flat, base + bins, sensor)
        return out
    frac = pos - bins
    idx = np.concatenate((base + bins, base + (bins + 1) % num_bins, base + (bins - 1) % num_bins))
    val = np.concatenate((sensor, frac * sensor, (1.0 - frac) * sensor))
    np.maximum.at(flat, idx, val)
    return out


def yaw_from_quat(quat: np.ndarray) -> np.ndarray:
    """Yaw (rotation about z) of unit quaternions (n, 4) in MuJoCo's (w, x, y, z) order."""
    w, x, y, z = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
