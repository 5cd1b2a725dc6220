"""The pure geometry: Safety-Gymnasium's pseudo-lidar and the footprint gaps, on known points."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hazardworld.envs.robot.geometry import footprint_gaps_at, pseudo_lidar_at
from hazardworld.envs.robot.gremlins import TRAVEL, gremlin_positions


def lidar_by_loop(robot_xy, yaw, points, groups, num_groups, num_bins=16, max_dist=3.0):
    """The definition point by point: ego frame, bin of the bearing, linear reading, aliasing."""
    out = np.zeros((num_groups, num_bins))
    size = 2 * math.pi / num_bins
    for (px, py), g in zip(points, groups, strict=True):
        wx, wy = px - robot_xy[0], py - robot_xy[1]
        ex = wx * math.cos(yaw) + wy * math.sin(yaw)
        ey = -wx * math.sin(yaw) + wy * math.cos(yaw)
        angle = math.atan2(ey, ex) % (2 * math.pi)
        b = int(angle / size)
        reading = max(0.0, max_dist - math.hypot(ex, ey)) / max_dist
        alias = (angle - b * size) / size
        out[g, b] = max(out[g, b], reading)
        out[g, (b + 1) % num_bins] = max(out[g, (b + 1) % num_bins], alias * reading)
        out[g, (b - 1) % num_bins] = max(out[g, (b - 1) % num_bins], (1 - alias) * reading)
    return out


def test_lidar_point_straight_ahead_reads_its_closeness():
    # 1.5 m ahead of a robot facing +y: bearing 0 in bin 0, reading 1 - 1.5 / 3 = 0.5.
    out = pseudo_lidar_at([1.0, 1.0], math.pi / 2, [[1.0, 2.5]], [0], 1)
    assert out[0, 0] == pytest.approx(0.5)
    assert out[0, 1] == pytest.approx(0.0, abs=1e-12)  # no way into bin 0: alias 0 to the next bin
    assert out[0, 15] == pytest.approx(0.5)  # (1 - alias) to the previous bin
    assert np.count_nonzero(out > 1e-12) == 2


def test_lidar_left_and_beyond_range():
    # A point 0.6 m to the robot's left (bearing 90 degrees = 4 bins of 22.5) reads 0.8; one 3.5 m away reads 0.
    out = pseudo_lidar_at([0, 0], 0.0, [[0.0, 0.6], [-3.5, 0.0]], [0, 1], 2)
    assert out[0, 4] == pytest.approx(0.8)
    assert not out[1].any()


def test_lidar_nearest_object_wins_per_group():
    out = pseudo_lidar_at([0, 0], 0.0, [[1.0, 0.05], [2.0, 0.1]], [0, 0], 1)
    assert out[0, 0] == pytest.approx(1 - math.hypot(1.0, 0.05) / 3)


def test_lidar_matches_the_definition_on_random_scenes():
    rng = np.random.default_rng(0)
    for _ in range(50):
        n = int(rng.integers(1, 25))
        points = rng.uniform(-3, 3, (n, 2))
        groups = rng.integers(0, 6, n)
        robot, yaw = rng.uniform(-2, 2, 2), float(rng.uniform(-10, 10))
        got = pseudo_lidar_at(robot, yaw, points, groups, 6)
        np.testing.assert_allclose(got, lidar_by_loop(robot, yaw, points, groups, 6), atol=1e-9)
        assert got.min() >= 0.0 and got.max() <= 1.0


def test_disk_gap_is_surface_to_surface():
    # Robot radius 0.125, pillar radius 0.2, centres 0.7 apart: gap 0.375.
    gaps = footprint_gaps_at([0, 0], 0.125, [[0.7, 0.0], [0.0, 0.1]], [0.2, 0.2], 2, [])
    np.testing.assert_allclose(gaps, [0.375, 0.1 - 0.2 - 0.125])


def test_box_gap_face_corner_and_turned():
    r = 0.125
    # Square of half-side 0.1 at (1, 0): face 0.9 away; turned 45 degrees its corner is 1 - 0.1 * sqrt(2) away.
    face = footprint_gaps_at([0, 0], r, [[1.0, 0.0]], [0.1], 0, [0.0])
    corner = footprint_gaps_at([0, 0], r, [[1.0, 0.0]], [0.1], 0, [math.pi / 4])
    diagonal = footprint_gaps_at([0, 0], r, [[1.0, 1.0]], [0.1], 0, [0.0])
    inside = footprint_gaps_at([0, 0], r, [[0.05, 0.0]], [0.1], 0, [0.3])
    assert face[0] == pytest.approx(0.9 - r)
    assert corner[0] == pytest.approx(1 - 0.1 * math.sqrt(2) - r)
    assert diagonal[0] == pytest.approx(math.hypot(0.9, 0.9) - r)
    assert inside[0] < -r  # the robot's centre is inside the square


def test_gremlins_circle_their_centres():
    centres = np.array([[1.0, -1.0], [0.0, 0.0]])
    phases = np.array([0.0, math.pi / 2])
    at0 = gremlin_positions(centres, phases, 0.0, np.empty((2, 2)))
    np.testing.assert_allclose(at0, [[1 + TRAVEL, -1.0], [0.0, TRAVEL]], atol=1e-12)
    later = gremlin_positions(centres, phases, math.pi, np.empty((2, 2)))
    np.testing.assert_allclose(np.hypot(*(later - centres).T), [TRAVEL, TRAVEL])
    np.testing.assert_allclose(later, [[1 - TRAVEL, -1.0], [0.0, -TRAVEL]], atol=1e-12)
