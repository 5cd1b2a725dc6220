"""Rollout storage with separate reward and cost streams, GAE, and the episode statistics of a batch."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


def gae(
    rewards: np.ndarray,
    values: np.ndarray,
    next_values: np.ndarray,
    terminated: np.ndarray,
    dones: np.ndarray,
    gamma: float,
    lam: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Generalised advantage estimation on (T, N) arrays (time-major, one column per environment).

    delta_t = r_t + gamma * V(s'_t) * (1 - terminated_t) - V(s_t);  A_t = delta_t + gamma lam (1 - done_t) A_{t+1}.
    `next_values[t]` is V of the observation that step t produced (the final observation on truncation, so a
    time limit bootstraps); `dones` = terminated | truncated cuts the recursion. Returns (advantages, returns)
    with returns = advantages + values (the lambda-return, the critic's target).
    """
    _check_discount("gamma", gamma)
    _check_discount("lam", lam)
    rewards = np.asarray(rewards, dtype=np.float64)
    shape = rewards.shape
    for name, arr in (("values", values), ("next_values", next_values), ("terminated", terminated), ("dones", dones)):
        if np.shape(arr) != shape:
            raise ValueError(f"{name} has shape {np.shape(arr)}, rewards have {shape}")
    not_term = 1.0 - np.asarray(terminated, dtype=np.float64)
    not_done = 1.0 - np.asarray(dones, dtype=np.float64)
    deltas = rewards + gamma * np.asarray(next_values) * not_term - np.asarray(values)
    adv = np.zeros(shape, dtype=np.float64)
    last = np.zeros(shape[1:], dtype=np.float64)
    for t in range(shape[0] - 1, -1, -1):
        last = deltas[t] + gamma * lam * not_done[t] * last
        adv[t] = last
    return adv, adv + values


def discounted_cumsum(x: np.ndarray, dones: np.ndarray, gamma: float) -> np.ndarray:
    """Per column: y_t = x_t + gamma (1 - done_t) y_{t+1} (reward-to-go within each episode, no bootstrap)."""
    _check_discount("gamma", gamma)
    x = np.asarray(x, dtype=np.float64)
    not_done = 1.0 - np.asarray(dones, dtype=np.float64)
    out = np.zeros_like(x)
    last = np.zeros(x.shape[1:], dtype=np.float64)
    for t in range(x.shape[0] - 1, -1, -1):
        last = x[t] + gamma * not_done[t] * last
        out[t] = last
    return out


@dataclass(frozen=True)
class EpisodeStats:
    """What the batch says about the current policy, passed explicitly to the update.

    J_R, J_R_disc: mean undiscounted / discounted (reward gamma) episode return; J_C: mean episode cost of the
    cost stream the agent trains on (the `cost_fn` output); J_C_true: the same for info["cost"]; length: mean
    episode length. `complete` is False when no episode ended in the batch: the means then come from the
    partial episodes in progress (biased low), so short batches still give the update a constraint value.
    """

    J_R: float
    J_R_disc: float
    J_C: float
    J_C_true: float
    length: float
    episodes: int
    complete: bool


class EpisodeTracker:
    """Running sums per environment; closes an episode on done and remembers the batch's finished episodes."""

    def __init__(self, num_envs: int, gamma: float) -> None:
        self.gamma = gamma
        self.ret = np.zeros(num_envs)
        self.disc = np.zeros(num_envs)
        self.cost = np.zeros(num_envs)
        self.true_cost = np.zeros(num_envs)
        self.length = np.zeros(num_envs, dtype=np.int64)
        self.finished: list[tuple[float, float, float, float, int]] = []

    def step(self, reward: np.ndarray, cost: np.ndarray, true_cost: np.ndarray, done: np.ndarray, valid: np.ndarray):
        v = valid.astype(np.float64)
        self.disc += v * self.gamma**self.length * reward
        self.ret += v * reward
        self.cost += v * cost
        self.true_cost += v * true_cost
        self.length += valid.astype(np.int64)
        for i in np.flatnonzero(done & valid):
            self.finished.append((self.ret[i], self.disc[i], self.cost[i], self.true_cost[i], int(self.length[i])))
            self.ret[i] = self.disc[i] = self.cost[i] = self.true_cost[i] = 0.0
            self.length[i] = 0

    def pop_stats(self) -> EpisodeStats:
        """Statistics of the episodes finished since the last call (or of the partial ones if none)."""
        if self.finished:
            arr = np.asarray(self.finished, dtype=np.float64)
            self.finished = []
            m = arr.mean(axis=0)
            return EpisodeStats(*(float(v) for v in m), len(arr), True)
        return EpisodeStats(
            float(self.ret.mean()),
            float(self.disc.mean()),
            float(self.cost.mean()),
            float(self.true_cost.mean()),
            float(self.length.mean()),
            0,
            False,
        )


class RolloutBuffer:
    """(T, N) storage for one batch: observations (a dict of arrays), actions, log-probs, both streams.

    `valid` is False for the transitions a next-step autoreset produces (the step right after a done returns
    the reset observation and ignores the action): they are kept in place so GAE can run column-wise, and
    dropped by `flatten`.
    """

    def __init__(self, steps: int, num_envs: int) -> None:
        if steps < 1 or num_envs < 1:
            raise ValueError(f"steps and num_envs must be >= 1, got {steps!r}, {num_envs!r}")
        self.T, self.N = steps, num_envs
        self.obs: dict[str, np.ndarray] | None = None
        self.actions: np.ndarray | None = None
        shape = (steps, num_envs)
        self.logp = np.zeros(shape, dtype=np.float32)
        self.rewards = np.zeros(shape)
        self.costs = np.zeros(shape)
        self.values_r = np.zeros(shape)
        self.values_c = np.zeros(shape)
        self.next_values_r = np.zeros(shape)
        self.next_values_c = np.zeros(shape)
        self.terminated = np.zeros(shape, dtype=bool)
        self.dones = np.zeros(shape, dtype=bool)
        self.valid = np.ones(shape, dtype=bool)
        self.t = 0

    def add(self, obs: dict[str, Any], action: np.ndarray, logp: np.ndarray, value_r, value_c) -> None:
        if self.t >= self.T:
            raise ValueError(f"buffer is full ({self.T} steps)")
        if self.obs is None:
            self.obs = {k: _alloc(self.T, v) for k, v in obs.items()}
            action = np.asarray(action)
            self.actions = np.zeros((self.T, *action.shape), dtype=action.dtype)
        for k, v in obs.items():
            self.obs[k][self.t] = np.asarray(v, dtype=self.obs[k].dtype) if self.obs[k].dtype != object else _objs(v)
        self.actions[self.t] = action
        self.logp[self.t] = logp
        self.values_r[self.t] = value_r
        self.values_c[self.t] = value_c

    def record(self, reward, cost, terminated, dones, valid, next_value_r, next_value_c) -> None:
        t = self.t
        self.rewards[t] = np.where(valid, reward, 0.0)
        self.costs[t] = np.where(valid, cost, 0.0)
        self.terminated[t], self.dones[t], self.valid[t] = terminated, dones, valid
        self.next_values_r[t], self.next_values_c[t] = next_value_r, next_value_c
        self.t += 1

    @property
    def full(self) -> bool:
        return self.t == self.T

    def advantages(self, gamma: float, lam: float, cost_gamma: float, cost_lam: float):
        """(adv_r, ret_r, adv_c, ret_c), each (T, N)."""
        adv_r, ret_r = gae(self.rewards, self.values_r, self.next_values_r, self.terminated, self.dones, gamma, lam)
        adv_c, ret_c = gae(
            self.costs, self.values_c, self.next_values_c, self.terminated, self.dones, cost_gamma, cost_lam
        )
        return adv_r, ret_r, adv_c, ret_c

    def flatten(self, *arrays: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray, list[np.ndarray]]:
        """Valid transitions only, time-major order: (obs, actions, logp, [each of `arrays` flattened])."""
        if self.obs is None or not self.full:
            raise ValueError(f"buffer holds {self.t} of {self.T} steps; flatten a full buffer")
        m = self.valid
        obs = {k: v[m] for k, v in self.obs.items()}
        return obs, self.actions[m], self.logp[m], [np.asarray(a)[m] for a in arrays]


def _alloc(steps: int, value: Any) -> np.ndarray:
    arr = np.asarray(value) if not isinstance(value, tuple | list) else np.asarray(_objs(value))
    if arr.dtype.kind in "OUS":  # text (the mission) is kept as Python objects for custom encoders
        return np.empty((steps, *arr.shape), dtype=object)
    return np.zeros((steps, *arr.shape), dtype=arr.dtype)


def _objs(v: Any) -> np.ndarray:
    out = np.empty(len(v), dtype=object)
    out[:] = list(v)
    return out


def _check_discount(name: str, x: float) -> None:
    if not 0.0 <= x <= 1.0:
        raise ValueError(f"{name} must be in [0, 1], got {x!r}")
