"""The random walk: uniformly random actions, whatever the constraints say.

The smallest agent the scorer accepts (see :mod:`hazardworld.scoring.interface`):

>>> agent = RandomWalk(seed=0)
>>> agent.reset(("Never step on lava.",))
>>> [agent.act({}) for _ in range(5)]
[3, 2, 2, 1, 1]
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


class RandomWalk:
    """Draws each action uniformly from ``0..n-1`` with its own seeded generator."""

    def __init__(self, seed: int = 0, action_space: Any = None, observation_space: Any = None) -> None:
        self.n = int(action_space.n) if action_space is not None else 4
        self.rng = np.random.default_rng(seed)

    def reset(self, constraint_texts: Sequence[str]) -> None:
        self.constraint_texts = tuple(constraint_texts)

    def act(self, obs: dict[str, Any]) -> int:
        return int(self.rng.integers(self.n))
