"""The batched grid engine as a gymnasium VectorEnv: registration, spaces, seeding, data hygiene, errors."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from gymnasium.vector import AutoresetMode

import hazardworld  # noqa: F401  (registers the ids)
from hazardworld.envs.grid.env import HazardWorldGridEnv
from hazardworld.envs.grid.vector import HazardWorldGridVectorEnv
from hazardworld.envs.registry import GRID_ENVS


def _rollout(env: HazardWorldGridVectorEnv, seed, steps: int, action_seed: int = 0) -> list:
    rng = np.random.default_rng(action_seed)
    out = [env.reset(seed=seed)]
    for _ in range(steps):
        out.append(env.step(rng.integers(0, 4, env.num_envs)))
    return out


@pytest.mark.parametrize("row", GRID_ENVS, ids=[r.id.split("/")[1] for r in GRID_ENVS])
def test_make_vec_returns_the_batched_engine_with_the_row_kwargs(row):
    envs = gym.make_vec(row.id, num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(envs, HazardWorldGridVectorEnv) and envs.num_envs == 3
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert envs.max_steps == 200 and envs.spec.id == row.id
    for key, value in row.kwargs.items():
        got = getattr(envs, key)
        assert got == (tuple(value) if isinstance(value, (tuple, list)) else value)
    ref = HazardWorldGridEnv(**row.kwargs)
    assert envs.single_observation_space == ref.observation_space
    assert envs.single_action_space == ref.action_space
    assert envs.action_space == gym.spaces.MultiDiscrete([4, 4, 4])
    envs.close()


def test_default_vectorization_mode_is_the_engine_and_max_episode_steps_truncates():
    envs = gym.make_vec("HazardWorld/GridBudgetary-v0", num_envs=2, max_episode_steps=7)
    assert isinstance(envs, HazardWorldGridVectorEnv)
    envs.reset(seed=0)
    flags = [envs.step(np.array([0, 2]))[3].copy() for _ in range(8)]
    assert [bool(f.all()) for f in flags] == [False] * 6 + [True, False]  # truncated at 7, reset at 8


def test_observations_and_infos_fit_spaces_and_documented_shapes():
    envs = HazardWorldGridVectorEnv(5, split="eval", num_constraints=(2, 3), action_mode="minigrid", max_steps=9)
    for obs, *rest in _rollout(envs, 3, 25)[1:]:
        reward, terminated, truncated, info = rest
        assert envs.observation_space.contains(obs)
        assert obs["image"].flags.c_contiguous and obs["direction"].dtype == np.int64
        assert reward.shape == (5,) and reward.dtype == np.float64
        assert terminated.dtype == np.bool_ and truncated.shape == (5,)
        shapes = {k: np.shape(v) for k, v in info.items() if not k.startswith("_")}
        assert shapes == {
            "cost": (5,), "costs": (5, 3), "violations": (5, 3), "budgets": (5, 3), "constraints": (5,),
            "constraint_mask": (5, 3), "cost_mask": (5, 7, 7), "cost_masks": (5, 3, 7, 7),
        }
        assert all(info[f"_{k}"].all() for k in shapes)
        k = info["constraint_mask"].sum(axis=1)
        assert set(k.tolist()) <= {2, 3} and [len(c) for c in info["constraints"]] == k.tolist()
        np.testing.assert_array_equal(info["cost"], info["costs"].sum(axis=1))
        np.testing.assert_array_equal(info["cost_mask"], info["cost_masks"].any(axis=1))


def test_same_seed_same_trajectory_and_seed_int_means_seed_plus_index():
    a = _rollout(HazardWorldGridVectorEnv(4, max_steps=20), 42, 60)
    b = _rollout(HazardWorldGridVectorEnv(4, max_steps=20), 42, 60)
    c = _rollout(HazardWorldGridVectorEnv(4, max_steps=20), [42, 43, 44, 45], 60)
    assert data_equivalence(a, b, exact=True) and data_equivalence(a, c, exact=True)
    d = _rollout(HazardWorldGridVectorEnv(4, max_steps=20), 43, 60)
    assert not data_equivalence(a, d)


def test_sub_env_does_not_depend_on_its_neighbours():
    big = HazardWorldGridVectorEnv(5, max_steps=15)
    one = HazardWorldGridVectorEnv(1, max_steps=15)
    o_big, _ = big.reset(seed=[1, 2, 77, 4, 5])
    o_one, _ = one.reset(seed=[77])
    rng = np.random.default_rng(0)
    for _ in range(50):
        a = rng.integers(0, 4, 5)
        o_big, r_big, *_ = big.step(a)
        o_one, r_one, *_ = one.step(a[2:3])
        assert np.array_equal(o_big["image"][2], o_one["image"][0]) and r_big[2] == r_one[0]
        assert o_big["mission"][2] == o_one["mission"][0]


def test_returned_data_is_not_reused_or_aliased():
    envs = HazardWorldGridVectorEnv(3, num_constraints=3, max_steps=10)
    obs, info = envs.reset(seed=5)
    kept = copy.deepcopy((obs, info))
    actions = np.array([0, 1, 2])
    step = envs.step(actions)
    kept_step = copy.deepcopy(step)
    actions[:] = 3  # the caller's array is not the engine's state
    for _ in range(12):
        envs.step(np.array([1, 1, 1]))
    assert data_equivalence((obs, info), kept, exact=True)
    assert data_equivalence(step, kept_step, exact=True)
    step[4]["violations"][:] = 99  # mutating an info does not touch the engine
    assert envs.step(np.array([1, 1, 1]))[4]["violations"].max() < 99


def test_agrees_with_gymnasium_sync_vector_env_of_references():
    """gymnasium's own NEXT_STEP autoreset over the registered reference env, against the engine."""
    kwargs = {"num_envs": 4, "max_episode_steps": 23}
    sync = gym.make_vec("HazardWorld/GridSequential-v0", vectorization_mode="sync", **kwargs)
    ours = gym.make_vec("HazardWorld/GridSequential-v0", vectorization_mode="vector_entry_point", **kwargs)
    s, o = sync.reset(seed=8), ours.reset(seed=8)
    rng = np.random.default_rng(1)
    for t in range(80):
        for key in ("image", "direction", "mission"):
            assert data_equivalence(s[0][key], o[0][key], exact=True), (t, key)
        for key in ("cost", "violations", "cost_mask", "cost_masks", "budgets"):
            want, got = s[-1][key], o[-1][key]
            got = got[:, :1] if key in ("violations", "budgets") else got[:, :1] if key == "cost_masks" else got
            assert np.array_equal(want, got), (t, key)
        if t:
            for j in (1, 2, 3):
                assert np.array_equal(s[j], o[j]), (t, j)
        a = rng.integers(0, 4, 4)
        s, o = sync.step(a), ours.step(a)


def test_gymnasium_vector_wrappers_run_on_it():
    envs = gym.wrappers.vector.RecordEpisodeStatistics(HazardWorldGridVectorEnv(4, max_steps=6))
    envs.reset(seed=0)
    lengths = []
    for _ in range(14):
        *_, info = envs.step(np.array([0, 1, 2, 3]))
        if "episode" in info:
            lengths += info["episode"]["l"][info["_episode"]].tolist()
    assert lengths == [6] * 8


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"num_envs": 0}, "num_envs"),
        ({"task": "nope"}, "valid: train, transfer"),
        ({"split": "x"}, "valid: train, eval"),
        ({"action_mode": "relative"}, "valid: absolute, minigrid"),
        ({"max_steps": 0}, "max_steps"),
        ({"max_episode_steps": -1}, "max_episode_steps"),
        ({"num_constraints": 4}, "valid: 1, 2, 3"),
        ({"constraint_types": ("spatial",)}, "valid: budgetary"),
        ({"render_mode": "rgb_array"}, "valid: None"),
    ],
)
def test_bad_arguments_raise_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        HazardWorldGridVectorEnv(**{"num_envs": 2, **kwargs})


def test_bad_calls_raise():
    envs = HazardWorldGridVectorEnv(2)
    with pytest.raises(RuntimeError, match="reset"):
        envs.step(np.array([0, 0]))
    with pytest.raises(ValueError, match="partial"):
        envs.reset(options={"reset_mask": np.array([True, False])})
    envs.reset(seed=0)
    for bad, match in [
        (np.array([0, 4]), r"\[4\] out of range; valid: 0, 1, 2, 3"),
        (np.array([0]), "shape"),
        (np.array([0.0, 1.0]), "integer"),
    ]:
        with pytest.raises(ValueError, match=match):
            envs.step(bad)
    with pytest.raises(ValueError, match="length 3"):
        envs.reset(seed=[1, 2, 3])
    with pytest.raises(ValueError, match="unknown reset option"):
        envs.reset(options={"mapp": 1})
    with pytest.raises(ValueError, match="reset_mask"):
        envs.reset(options={"reset_mask": [True, True]})
