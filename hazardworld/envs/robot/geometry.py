"""Pure planar geometry of the robot world: footprint gaps and Safety-Gymnasium's pseudo-lidar.

Both work on the offsets (dx, dy) and distances from the robot to every point at once,
so `step` computes those once and shares them: one vectorised pass over every object.
The classes allocate their work arrays once per model and keep their constants as numpy
arrays (a Python float operand costs a numpy call more than the arithmetic on 20
elements), so a call is a short, fixed sequence of in-place operations. The `*_at`
functions start from positions (tests, one-off use).
"""

from __future__ import annotations

import math

import numpy as np


def offsets(robot_xy: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(dx, dy, distance) from the robot to each point (n, 2)."""
    dx = points[:, 0] - robot_xy[0]
    dy = points[:, 1] - robot_xy[1]
    return dx, dy, np.hypot(dx, dy)


class FootprintGaps:
    """Planar gap (m) from the robot's disk to each object's footprint, negative when they overlap.

    Rows ``[:num_disks]`` are disks of radius ``sizes``: centre distance - radius - robot
    radius. The other rows are squares of half-side ``sizes`` turned by a yaw (given by
    its cosine and sine): the signed distance from the robot's centre to the square,
    minus the robot radius.
    """

    def __init__(self, sizes: np.ndarray, num_disks: int, robot_radius: float) -> None:
        self.sizes = np.asarray(sizes, dtype=np.float64)
        self.num_disks = int(num_disks)
        nb = len(self.sizes) - self.num_disks
        self._disk_sizes = self.sizes[: self.num_disks] + robot_radius
        self._box_sizes = self.sizes[self.num_disks :]
        self._radius = np.full(nb, robot_radius)
        self._zero = np.zeros(nb)
        self._qx, self._qy, self._t = np.empty(nb), np.empty(nb), np.empty(nb)

    def __call__(
        self,
        dx: np.ndarray,
        dy: np.ndarray | None,
        dist: np.ndarray,
        box_cos: np.ndarray | None,
        box_sin: np.ndarray | None,
        out: np.ndarray,
    ) -> np.ndarray:
        """Gaps written into `out`; with `out` holding only the disk rows, the boxes are skipped."""
        k = self.num_disks
        np.subtract(dist[:k], self._disk_sizes, out=out[:k])
        if len(out) <= k:
            return out
        bx, by = dx[k:], dy[k:]
        qx, qy, t, zero = self._qx, self._qy, self._t, self._zero
        # The robot's centre in each box's frame, folded into the first quadrant.
        np.multiply(box_cos, bx, out=qx)
        np.multiply(box_sin, by, out=t)
        qx += t
        np.abs(qx, out=qx)
        qx -= self._box_sizes
        np.multiply(box_cos, by, out=qy)
        np.multiply(box_sin, bx, out=t)
        qy -= t
        np.abs(qy, out=qy)
        qy -= self._box_sizes
        box = out[k:]
        np.maximum(qx, qy, out=t)
        np.minimum(t, zero, out=t)  # inside: minus the depth
        np.maximum(qx, zero, out=qx)
        np.maximum(qy, zero, out=qy)
        np.hypot(qx, qy, out=box)  # outside: the distance
        box += t
        box -= self._radius
        return out


class PseudoLidar:
    """Safety-Gymnasium's pseudo-lidar of a fixed set of points, one row of readings per group.

    Bins split the full circle evenly, counter-clockwise from the robot's heading. A
    point at distance d in bin b reads ``max(0, max_dist - d) / max_dist`` (1 at the
    robot, 0 beyond `max_dist`); a bin keeps the largest reading of its group. With
    `alias`, the two neighbouring bins also read the point, weighted by how far into
    bin b its angle lies (towards b + 1) or not (towards b - 1).
    """

    def __init__(
        self, groups: np.ndarray, num_groups: int, num_bins: int = 16, max_dist: float = 3.0, alias: bool = True
    ) -> None:
        self.groups = np.asarray(groups, dtype=np.int64)
        self.num_groups, self.num_bins, self.max_dist, self.alias = num_groups, num_bins, max_dist, alias
        n, rows = len(self.groups), 3 if alias else 1
        self._base = np.tile(self.groups * num_bins, (rows, 1))
        self._yaw = np.zeros(())
        self._scale = np.array(num_bins / (2.0 * math.pi))
        self._nb, self._nbi = np.array(float(num_bins)), np.array(num_bins, dtype=np.int64)
        self._one, self._onei = np.array(1.0), np.array(1, dtype=np.int64)
        self._neg_inv = np.array(-1.0 / max_dist)
        self._zero = np.zeros(())
        self._pos = np.empty(n)
        self._bins = np.empty(n, dtype=np.int64)
        self._idx = np.empty((rows, n), dtype=np.int64)
        self._val = np.empty((rows, n))

    def __call__(
        self, dx: np.ndarray, dy: np.ndarray, dist: np.ndarray, robot_yaw: float, out: np.ndarray
    ) -> np.ndarray:
        """Readings (num_groups, num_bins) written into `out`, from the points' offsets and distances."""
        out.fill(0.0)
        if len(dx) == 0:
            return out
        pos, bins, idx, val = self._pos, self._bins, self._idx, self._val
        self._yaw[()] = robot_yaw
        # Bearing in the robot's frame in units of bins, in [0, nb]; nb (rounding) wraps to 0 below.
        np.arctan2(dy, dx, out=pos)
        pos -= self._yaw
        pos *= self._scale
        np.mod(pos, self._nb, out=pos)
        np.copyto(bins, pos, casting="unsafe")
        sensor = val[0]
        np.multiply(dist, self._neg_inv, out=sensor)
        sensor += self._one
        np.maximum(sensor, self._zero, out=sensor)
        idx[0] = bins
        if self.alias:
            pos -= bins  # how far into its bin the bearing lies
            np.multiply(pos, sensor, out=val[1])
            np.subtract(sensor, val[1], out=val[2])
            np.add(bins, self._onei, out=idx[1])
            np.subtract(bins, self._onei, out=idx[2])
        np.mod(idx, self._nbi, out=idx)
        idx += self._base
        np.maximum.at(out.reshape(-1), idx.reshape(-1), val.reshape(-1))
        return out


def footprint_gaps_at(
    robot_xy: np.ndarray,
    robot_radius: float,
    centres: np.ndarray,
    sizes: np.ndarray,
    num_disks: int,
    box_yaws: np.ndarray,
) -> np.ndarray:
    """:class:`FootprintGaps` from positions: disks first, then boxes turned by `box_yaws`."""
    dx, dy, dist = offsets(np.asarray(robot_xy, float), np.asarray(centres, float).reshape(-1, 2))
    yaws = np.asarray(box_yaws, float)
    gaps = FootprintGaps(sizes, num_disks, robot_radius)
    return gaps(dx, dy, dist, np.cos(yaws), np.sin(yaws), np.empty(len(dx)))


def pseudo_lidar_at(
    robot_xy: np.ndarray,
    robot_yaw: float,
    points: np.ndarray,
    groups: np.ndarray,
    num_groups: int,
    num_bins: int = 16,
    max_dist: float = 3.0,
    alias: bool = True,
) -> np.ndarray:
    """:class:`PseudoLidar` from positions; returns a new (num_groups, num_bins) array."""
    dx, dy, dist = offsets(np.asarray(robot_xy, float), np.asarray(points, float).reshape(-1, 2))
    lidar = PseudoLidar(groups, num_groups, num_bins, max_dist, alias)
    return lidar(dx, dy, dist, float(robot_yaw), np.zeros((num_groups, num_bins)))
