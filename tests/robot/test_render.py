"""Rendering through mujoco.Renderer (EGL); skipped where no GL context can be made."""

from __future__ import annotations

import numpy as np
import pytest

from hazardworld.envs.robot import HazardWorldRobotEnv


def _env(**kwargs) -> HazardWorldRobotEnv:
    env = HazardWorldRobotEnv(render_mode="rgb_array", render_size=(160, 120), **kwargs)
    env.reset(seed=0)
    try:
        env.render()
    except Exception as exc:  # no EGL/OSMesa/GLFW context on this machine
        pytest.skip(f"no OpenGL context for mujoco.Renderer: {exc}")
    return env


def test_topdown_and_tracking_frames():
    top = _env()
    frame = top.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert frame.std() > 5  # not a blank image
    track = _env(camera="track")
    assert not np.array_equal(track.render(), frame)
    top.close()
    track.close()


def test_rendering_does_not_change_the_episode():
    a = _env()
    b = HazardWorldRobotEnv()
    b.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(30):
        act = rng.uniform(-1, 1, 2).astype(np.float32)
        oa = a.step(act)[0]
        a.render()
        ob = b.step(act)[0]
        np.testing.assert_array_equal(oa, ob)
    a.close()


def test_render_without_mode_returns_none():
    env = HazardWorldRobotEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning):
        assert env.render() is None


def test_render_follows_a_model_switch():
    from hazardworld.envs.robot import RobotLayout

    env = _env()
    before = env.render()
    env.reset(seed=0, options={"layout": RobotLayout((0.0, 0.0, 0.0), [[1.0, 1.0]])})  # no objects: a new model
    after = env.render()
    assert after.shape == before.shape and not np.array_equal(after, before)
    env.close()
