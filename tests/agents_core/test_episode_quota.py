"""Evaluations count episodes chosen without looking at them: short episodes are not over-counted."""

from __future__ import annotations

import numpy as np
import pytest

from hazardworld_agents.core.episode_quota import EpisodeQuota
from hazardworld_agents.polco.evaluate import run_episodes


class TwoSpeedEnv:
    """Next-step-autoreset stand-in for the grid VectorEnv: even sub-envs end every episode after
    one step with reward 1, odd ones after ten steps with reward 0 (a fast winner, a slow loser)."""

    def __init__(self, num_envs: int) -> None:
        self.num_envs = num_envs
        self.t = np.zeros(num_envs, dtype=int)
        self.pending = np.zeros(num_envs, dtype=bool)
        self.info = {"constraints": [[{"type": "budgetary"}]] * num_envs, "budgets": [[0.0]] * num_envs,
                     "costs": [[0.0]] * num_envs}

    def reset(self, seed=None):
        self.t[:] = 0
        return {}, self.info

    def step(self, action):
        self.t[self.pending] = 0
        self.t[~self.pending] += 1
        limit = np.where(np.arange(self.num_envs) % 2 == 0, 1, 10)
        done = (self.t >= limit) & ~self.pending
        reward = np.where(done & (limit == 1), 1.0, 0.0)
        self.pending = done
        return {}, reward, done, np.zeros(self.num_envs, dtype=bool), self.info


def test_fast_episodes_are_not_over_counted():
    records = run_episodes(TwoSpeedEnv(8), lambda obs: np.zeros(8, dtype=int), episodes=40, seed=0)
    assert len(records) == 40
    assert np.mean([r["J_R"] for r in records]) == 0.5  # first-to-finish would give 36 of 40 fast ones: 0.9
    assert sorted({r["length"] for r in records}) == [1, 10]


def test_quota_order_and_errors():
    q = EpisodeQuota(num_envs=3, episodes=4)
    assert q.per_env == 2 and q.total == 6
    for env in (2, 2, 0, 1, 0, 1):
        q.add(env, env)
    assert q.full and not q.wants(0) and q.records() == [0, 1, 2, 0]
    with pytest.raises(ValueError, match="sub-env 0 already played its 2 episodes"):
        q.add(0, "late")
    with pytest.raises(ValueError, match="episodes must be >= 1, got 3 and 0"):
        EpisodeQuota(3, 0)
