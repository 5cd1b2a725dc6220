"""Which finished episodes of a vector env count in an evaluation, chosen without looking at them.

Taking the first k episodes to *finish* across n sub-envs favours short episodes: an agent that
collects every reward quickly, or that dies early, is over-counted. Here each sub-env counts
its first ceil(k / n) episodes, and the records are taken in (episode slot, sub-env) order.

>>> quota = EpisodeQuota(num_envs=2, episodes=3)
>>> for env, record in [(0, "a0"), (0, "a1"), (0, "a2"), (1, "b0"), (1, "b1")]:
...     if quota.wants(env):
...         quota.add(env, record)
>>> quota.full, quota.records()
(True, ['a0', 'b0', 'a1'])
"""

from __future__ import annotations

from typing import Any


class EpisodeQuota:
    def __init__(self, num_envs: int, episodes: int) -> None:
        if num_envs < 1 or episodes < 1:
            raise ValueError(f"num_envs and episodes must be >= 1, got {num_envs!r} and {episodes!r}")
        self.episodes = episodes
        self.per_env = -(-episodes // num_envs)
        self.played = [0] * num_envs
        self._slotted: list[tuple[int, int, Any]] = []

    def wants(self, env: int) -> bool:
        """Whether the episode sub-env `env` just finished counts."""
        return self.played[env] < self.per_env

    def add(self, env: int, record: Any) -> None:
        if not self.wants(env):
            raise ValueError(f"sub-env {env} already played its {self.per_env} episodes")
        self._slotted.append((self.played[env], env, record))
        self.played[env] += 1

    @property
    def full(self) -> bool:
        return all(p >= self.per_env for p in self.played)

    @property
    def total(self) -> int:
        """Episodes that will have been played when full (some beyond `episodes` are dropped)."""
        return self.per_env * len(self.played)

    def records(self) -> list[Any]:
        """The first `episodes` records in (slot, sub-env) order."""
        return [r for _, _, r in sorted(self._slotted, key=lambda t: t[:2])[: self.episodes]]
