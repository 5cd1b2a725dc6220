"""Batched rollouts from a gymnasium VectorEnv, with a pluggable cost signal and autoreset handling."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import gymnasium
import numpy as np
import torch
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

from hazardworld_agents.core.buffer import EpisodeStats, EpisodeTracker, RolloutBuffer
from hazardworld_agents.core.encoders import as_obs_dict
from hazardworld_agents.core.policies import Actor, Critic

CostFn = Callable[[Mapping[str, Any], Mapping[str, Any]], np.ndarray]


def true_cost(obs: Mapping[str, Any], info: Mapping[str, Any]) -> np.ndarray:
    """The default cost hook: the environment's info["cost"], shape (N,)."""
    if "cost" not in info:
        raise ValueError(f"the environment's info has no 'cost' key (keys: {', '.join(sorted(info)) or 'none'})")
    return np.asarray(info["cost"], dtype=np.float64)


def env_spec(env_id: str) -> gymnasium.envs.registration.EnvSpec:
    """The registered spec of a HazardWorld or toy id; an unknown id is a ValueError naming it."""
    import hazardworld  # noqa: F401  (registers the HazardWorld ids)
    import hazardworld_agents.core.toy_envs  # noqa: F401  (registers the toy ids)

    try:
        return gymnasium.spec(env_id)
    except gymnasium.error.Error as exc:
        raise ValueError(f"unknown environment id {env_id!r}: {exc}") from None


def make_vector_env(env_id: str, num_envs: int, **kwargs: Any) -> VectorEnv:
    """`gymnasium.make_vec` with the id's native batched engine where registered, else a SyncVectorEnv."""
    if num_envs < 1:
        raise ValueError(f"num_envs must be >= 1, got {num_envs!r}")
    spec = env_spec(env_id)
    mode = "vector_entry_point" if spec.vector_entry_point is not None else "sync"
    return gymnasium.make_vec(env_id, num_envs=num_envs, vectorization_mode=mode, **kwargs)


def autoreset_mode(env: VectorEnv) -> AutoresetMode:
    mode = env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
    mode = AutoresetMode(mode) if not isinstance(mode, AutoresetMode) else mode
    if mode == AutoresetMode.DISABLED:
        raise ValueError(f"autoreset mode {mode.value!r} is not supported; valid: NextStep, SameStep")
    return mode


VALUE_CHUNK = 4096  # observations per critic forward pass after a rollout


class Collector:
    """Steps a VectorEnv with the actor, fills a RolloutBuffer, tracks episodes and the cumulative true cost.

    Next-step autoreset (gymnasium's default): the step after a done returns the reset observation and ignores
    the action; that transition is marked invalid. Same-step autoreset: the done step already returns the reset
    observation, so the bootstrap value of a truncated episode comes from info["final_obs"].
    """

    def __init__(self, env: VectorEnv, cost_fn: CostFn = true_cost, gamma: float = 0.99, seed: int | None = None):
        self.env = env
        self.mode = autoreset_mode(env)
        self.cost_fn = cost_fn
        self.n = env.num_envs
        self.tracker = EpisodeTracker(self.n, gamma)
        obs, _ = env.reset(seed=seed)
        self.obs = as_obs_dict(obs)
        self.pending_reset = np.zeros(self.n, dtype=bool)
        self.cumulative_true_cost = 0.0
        self.cumulative_cost = 0.0
        self.env_steps = 0  # valid transitions so far
        space = env.single_action_space
        self._box = isinstance(space, spaces.Box)
        self._low, self._high = (space.low, space.high) if self._box else (None, None)

    @torch.no_grad()
    def collect(
        self, actor: Actor, critic_r: Critic, critic_c: Critic, steps: int
    ) -> tuple[RolloutBuffer, EpisodeStats]:
        """`steps` vector steps (steps * N transitions, minus autoreset ones) with the current policy.

        Only the actor runs per step; both critics run once over the whole batch afterwards (a few large
        forward passes instead of two small ones per step): V(s_t) for every stored observation, and the
        bootstrap V(s_{t+1}) is the next row's V (the last step's from the final observation batch). Under
        next-step autoreset the row after a done holds that episode's final observation, so this is exact;
        under same-step autoreset the done envs' final observations are valued as they come.
        """
        buf = RolloutBuffer(steps, self.n)
        encoders = {id(m.encoder): m.encoder for m in (actor, critic_r, critic_c)}
        finals: list[tuple[int, np.ndarray, np.ndarray, np.ndarray]] = []  # (t, done, V_r, V_c), same-step only
        zeros = np.zeros(self.n)
        for t in range(steps):
            obs = self.obs
            valid = ~self.pending_reset
            for enc in encoders.values():
                if hasattr(enc, "update_stats"):
                    enc.update_stats({k: v[valid] if isinstance(v, np.ndarray) else v for k, v in obs.items()})
            dist = actor.dist(obs)
            action = dist.sample()
            logp = actor.log_prob(dist, action)
            buf.add(obs, action.numpy(), logp.numpy(), zeros, zeros)
            env_action = action.numpy()
            if self._box:
                env_action = np.clip(env_action, self._low, self._high)
            next_obs, reward, terminated, truncated, info = self.env.step(env_action)
            next_obs = as_obs_dict(next_obs)
            reward = np.asarray(reward, dtype=np.float64)
            cost = np.asarray(self.cost_fn(next_obs, info), dtype=np.float64).reshape(self.n)
            tcost = true_cost(next_obs, info) if self.cost_fn is not true_cost else cost
            terminated = np.asarray(terminated, dtype=bool)
            done = terminated | np.asarray(truncated, dtype=bool)
            if self.mode == AutoresetMode.SAME_STEP and done.any():
                final = as_obs_dict(_final_obs(info, done))
                finals.append((t, done, critic_r(final).numpy(), critic_c(final).numpy()))
            buf.record(reward, cost, terminated & valid, done | ~valid, valid, zeros, zeros)
            self.tracker.step(reward, cost, tcost, done, valid)
            self.cumulative_cost += float(cost[valid].sum())
            self.cumulative_true_cost += float(tcost[valid].sum())
            self.env_steps += int(valid.sum())
            self.obs = next_obs
            if self.mode == AutoresetMode.NEXT_STEP:
                self.pending_reset = done & valid
        self._fill_values(buf, critic_r, critic_c, finals)
        return buf, self.tracker.pop_stats()

    def _fill_values(
        self, buf: RolloutBuffer, critic_r: Critic, critic_c: Critic,
        finals: list[tuple[int, np.ndarray, np.ndarray, np.ndarray]],
    ) -> None:
        steps = buf.T
        flat = {k: v.reshape(steps * self.n, *v.shape[2:]) for k, v in buf.obs.items()}
        for critic, values, next_values, col in (
            (critic_r, buf.values_r, buf.next_values_r, 2),
            (critic_c, buf.values_c, buf.next_values_c, 3),
        ):
            v = batched_values(critic, flat).reshape(steps, self.n)
            values[:] = v
            next_values[:-1] = v[1:]
            next_values[-1] = critic(self.obs).numpy()
            for t, done, *final in finals:
                next_values[t] = np.where(done, final[col - 2], next_values[t])


def batched_values(critic: Critic, obs: Mapping[str, Any], chunk: int = VALUE_CHUNK) -> np.ndarray:
    """critic(obs) over a large batch, `chunk` rows at a time (bounded memory for image encoders)."""
    n = len(next(iter(obs.values())))
    out = np.empty(n)
    for start in range(0, n, chunk):
        part = {k: v[start : start + chunk] for k, v in obs.items()}
        out[start : start + chunk] = critic(part).numpy()
    return out


def _final_obs(info: Mapping[str, Any], done: np.ndarray) -> Any:
    """Stack info["final_obs"] for the done envs, filling the others with a done env's (their values are unused)."""
    finals = info["final_obs"]
    idx = np.flatnonzero(done)
    fill = finals[idx[0]]
    items = [finals[i] if done[i] else fill for i in range(len(done))]
    if isinstance(fill, Mapping):
        return {
            k: np.stack([np.asarray(it[k]) for it in items])
            if not isinstance(fill[k], str)
            else tuple(it[k] for it in items)
            for k in fill
        }
    return np.stack(items)
