"""The shortcuts of a step give the results of the plain code: the fused Gather step, the ant's one-row path."""

from __future__ import annotations

import math
import pickle

import gymnasium
import numpy as np
import pytest

import hazardworld  # noqa: F401
from hazardworld.envs.mujoco.bodies import row_list
from hazardworld.envs.mujoco.task import Task

# catches, bombs with a reward and falls within a short run
GATHER_KWARGS = {"catch_range": 2.5, "bomb_reward": -1.0, "apple_reward": 2}


def _plain_step(env, action):
    """The single env's step through ``Task.step`` and ``observation`` (what step_observe shortcuts)."""
    from hazardworld.envs.mujoco.env import check_actions

    a = check_actions(action, env._low, env._high, env.clip_actions, None)
    core = env.core
    core.bodies.step(a[None], slice(0, 1))
    result = core.task.step(core.bodies, slice(0, 1))
    obs = np.concatenate((core.bodies.observation(), core.task.observation(core.bodies)), axis=1)
    return obs[0], result


@pytest.mark.parametrize("env_id", ["HazardWorld/AntGather-v0", "HazardWorld/PointGather-v0"])
def test_fused_gather_step_equals_step_then_observation(env_id):
    fused = gymnasium.make(env_id, **GATHER_KWARGS).unwrapped
    plain = gymnasium.make(env_id, **GATHER_KWARGS).unwrapped
    space = fused.action_space
    rng = np.random.default_rng(3)
    events = np.zeros(3, dtype=int)
    for episode in range(3):
        fused.reset(seed=episode)
        plain.reset(seed=episode)
        for t in range(150):
            a = rng.uniform(space.low * 2, space.high * 2, space.shape).astype(np.float32)
            if env_id.startswith("HazardWorld/Ant") and t == 100:
                for env in (fused, plain):  # make it fall: the step scores only the fall
                    env.core.bodies.datas[0].qpos[2] = 3.0
            obs, reward, terminated, _, info = fused.step(a)
            pobs, result = _plain_step(plain, a)
            assert obs.tobytes() == pobs.tobytes(), (episode, t)
            assert reward == float(result.reward[0]) and terminated == bool(result.terminated[0]), (episode, t)
            assert info["cost"] == float(result.cost[0])
            assert (info["apples"], info["bombs"]) == (int(result.extras["apples"][0]), int(result.extras["bombs"][0]))
            assert plain.task.alive.tobytes() == fused.task.alive.tobytes()
            events += (info["apples"] > 0, info["bombs"] > 0, terminated)
            if terminated:
                break
    assert events[0] > 0 and events[1] > 0, events  # apples and bombs were caught
    assert events[2] > 0 or env_id.startswith("HazardWorld/Point"), events  # the ant fell


def test_gather_default_step_observe_of_the_base_class_matches():
    env = gymnasium.make("HazardWorld/PointGather-v0", **GATHER_KWARGS).unwrapped
    env.reset(seed=4)
    env.step(np.array([0.5, 0.1], dtype=np.float32))
    snapshot = pickle.dumps(env)
    task, bodies = env.task, env.core.bodies
    fused, fused_obs = task.step_observe(bodies, slice(0, 1))
    other = pickle.loads(snapshot)
    plain, plain_obs = Task.step_observe(other.task, other.core.bodies, slice(0, 1))
    assert fused_obs.tobytes() == plain_obs.tobytes()
    for name in ("reward", "cost", "terminated"):
        assert getattr(fused, name).tobytes() == getattr(plain, name).tobytes()
        assert getattr(fused, name).dtype == getattr(plain, name).dtype
    assert {k: v.tobytes() for k, v in fused.extras.items()} == {k: v.tobytes() for k, v in plain.extras.items()}


@pytest.mark.parametrize("env_id", ["HazardWorld/AntGather-v0", "HazardWorld/AntCircle-v0"])
def test_ant_one_row_path_equals_the_batch_path(env_id):
    # a batch of two identical ants runs the batch code; a batch of one the one-row code
    one = gymnasium.make_vec(env_id, num_envs=1, vectorization_mode="vector_entry_point").unwrapped
    two = gymnasium.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", threads=2).unwrapped
    one.reset(seed=[5])
    two.reset(seed=[5, 5])
    b1, b2 = one.core.bodies, two.core.bodies
    rng = np.random.default_rng(0)
    for t in range(40):
        a = rng.uniform(-1, 1, (1, 8)).astype(np.float32)
        if t == 30:
            b1.datas[0].qpos[2] = 3.0  # far above the healthy height: both fall
            b2.datas[0].qpos[2] = b2.datas[1].qpos[2] = 3.0
        b1.step(a.astype(np.float64), slice(0, 1))
        b2.step(np.repeat(a, 2, axis=0).astype(np.float64), slice(0, 2))
        for name in ("_state", "heading", "circle_velocity", "fallen"):
            mine, batch = getattr(b1, name), getattr(b2, name)
            assert mine[0].tobytes() == batch[0].tobytes() == batch[1].tobytes(), (t, name)
        assert b1.fallen[0] == (t == 30) or t > 30


def test_ant_state_views_survive_pickling():
    env = gymnasium.make("HazardWorld/AntCircle-v0").unwrapped
    env.reset(seed=2)
    env.step(np.zeros(8, dtype=np.float32))
    copy = pickle.loads(pickle.dumps(env))
    b = copy.core.bodies
    assert np.shares_memory(b.qpos, b._state) and np.shares_memory(b.com, b._state)
    assert np.shares_memory(b.circle_xy, b._state)
    a = np.full(8, 0.3, dtype=np.float32)
    assert copy.step(a)[0].tobytes() == env.step(a)[0].tobytes()
    assert row_list(slice(0, 1)) == [0]


def test_narrow_sensor_span_reads_objects_behind_as_nothing():
    # an object behind the robot gives a bin index far below 0 for a narrow span (the old code raised IndexError)
    env = gymnasium.make("HazardWorld/PointGather-v0", sensor_span=0.5).unwrapped
    env.reset(seed=0)
    task, b = env.task, env.core.bodies
    task.k = 3
    task.is_apple = np.zeros(3, dtype=bool)
    task.xy = np.array([[(3.0, 0.0), (-3.0, 0.0), (0.0, 3.0)]])  # ahead, behind, to the left
    task.alive = np.ones((1, 3), dtype=bool)
    b.qpos[0] = (0.0, 0.0, 0.0)
    b._refresh(np.array([0]))
    com = b.com[0, :2]
    bombs = env.core.observation()[0, 19:29]
    angle = math.atan2(0.0 - com[1], 3.0 - com[0])
    assert np.flatnonzero(bombs).tolist() == [int((angle + 0.25) / 0.05)] == [5]
    assert bombs[5] == 1 - math.hypot(3.0 - com[0], com[1]) / 6
    assert env.core.observation()[0, 9:19].tolist() == [0.0] * 10
