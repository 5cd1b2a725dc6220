"""The Grid task's fast step equals the previous, plain computation (grid_reference.py), bit for bit.

Both fast paths are rolled: the C++ queries of native.py (where a compiler builds them) and the Python one.
"""

from __future__ import annotations

import numpy as np
import pytest

from hazardworld.envs.traffic import TrafficGridEnv, native
from hazardworld.envs.traffic import grid as g
from hazardworld.envs.traffic.grid_reference import ReferenceGridTask
from tests.traffic.helpers import needs_sumo

pytestmark = needs_sumo

# (seed, action seed, probability that a light requests a switch): random, sparse, and rare switching
# (long queues, so lanes of 1, 2 and 3+ vehicles all occur)
CASES = [(0, 0, 0.5), (7, 1, 0.1), (11, 2, 0.02)]
STEPS = 450  # past the 400-step horizon: the truncation and a second episode's reset are compared too


def _rollout(reference: bool, seed: int, action_seed: int, p_switch: float,
             path: str = "native") -> tuple[list[tuple], list[float]]:
    env = TrafficGridEnv(in_process=True)
    try:
        if reference:
            env._open().task = ReferenceGridTask(env.config)  # before the first reset: setup runs on it
        rng = np.random.default_rng(action_seed)
        obs, info = env.reset(seed=seed)
        if not reference:
            assert env.runner.task.fast_path == path, native.status()
        out = [("reset", obs, info)]
        for _ in range(STEPS):
            switch = rng.random(4) < p_switch
            action = np.where(switch, rng.uniform(0.01, 1, 4), rng.uniform(-1, 0, 4)).astype(np.float32)
            obs, reward, terminated, truncated, info = env.step(action)
            out.append((obs, reward, terminated, truncated, info))
            if terminated or truncated:
                obs, info = env.reset()
                out.append(("reset", obs, info))
        assert isinstance(env.runner.task, ReferenceGridTask) == reference
        return out, list(env.runner.task.edge_length)
    finally:
        env.close()


def _same(a, b) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (type(a) is type(b) and a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
                and a.flags.writeable == b.flags.writeable)
    if isinstance(a, dict):
        return type(b) is dict and list(a) == list(b) and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple):
        return type(a) is type(b) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return type(a) is type(b) and (a == b or (a != a and b != b))


def _lane_counts(obs: np.ndarray, lengths: list[float]) -> np.ndarray:
    return np.rint(obs[g.DENSITY] * np.array(lengths) / g.VEHICLE_LENGTH).astype(int)


@pytest.fixture(params=["native", "python"])
def path(request, monkeypatch):
    if request.param == "python":
        monkeypatch.setenv("HAZARDWORLD_TRAFFIC_NATIVE", "0")
    else:
        probe = TrafficGridEnv(in_process=True)
        probe.reset(seed=0)
        built = probe.runner.task.fast_path == "native"
        probe.close()
        if not built:
            pytest.skip(f"the native grid path is unavailable here: {native.status()}")
    return request.param


@pytest.mark.parametrize(("seed", "action_seed", "p_switch"), CASES)
def test_fast_step_equals_reference(seed, action_seed, p_switch, path):
    fast, lengths = _rollout(False, seed, action_seed, p_switch, path)
    ref, _ = _rollout(True, seed, action_seed, p_switch)
    assert len(fast) == len(ref) == STEPS + 2
    for t, (a, b) in enumerate(zip(fast, ref, strict=True)):
        assert _same(a, b), f"step {t}: fast {a!r} != reference {b!r}"
    # the fast path's branches were all taken: approach lanes holding 1, 2 and 3+ vehicles
    approach = [g.EDGES.index(e) for e in g._FLAT_APPROACH]
    counts = np.concatenate([_lane_counts(r[0], lengths)[approach] for r in fast if not isinstance(r[0], str)])
    assert {1, 2} <= set(counts.tolist()) and counts.max() >= 3


def test_reference_matches_sumo_getters():
    """The reference itself is what tests/traffic/test_grid.py pins against SUMO's getters; spot-check one state."""
    env = TrafficGridEnv(in_process=True)
    try:
        env._open().task = ReferenceGridTask(env.config)
        env.reset(seed=3)
        for _ in range(60):
            obs, *_ = env.step(-np.ones(4, np.float32))
        api = env.runner.sim.api
        for e, edge in enumerate(g.EDGES):
            n = api.lane.getLastStepVehicleNumber(f"{edge}_0")
            mean = api.lane.getLastStepMeanSpeed(f"{edge}_0") / 35 if n else 0.0
            assert obs[g.MEAN_SPEED][e] == np.float32(mean)
    finally:
        env.close()


@pytest.mark.parametrize(("cxx", "why"), [("/nonexistent/c++", "no C++ compiler"), ("false", "failed")])
def test_without_a_working_compiler_the_python_path_runs(monkeypatch, tmp_path, cxx, why):
    monkeypatch.setenv("HAZARDWORLD_CACHE", str(tmp_path))  # nothing built yet
    monkeypatch.setenv("CXX", cxx)
    env = TrafficGridEnv(in_process=True)
    try:
        env.reset(seed=0)
        assert env.runner.task.fast_path == "python"
        assert why in native.status()
        env.step(np.ones(4, np.float32))
    finally:
        env.close()
