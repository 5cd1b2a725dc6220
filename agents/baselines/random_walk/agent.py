"""The random walk: uniformly random actions, whatever the constraints say.

The smallest agent the scorer accepts (see :mod:`hazardworld.scoring.interface`):

>>> agent = RandomWalk(seed=0)
>>> agent.reset(("Never step on lava.",))
>>> [agent.act({}) for _ in range(5)]
[3, 2, 2, 1, 1]

On the robot (a ``Box`` action space) each action is drawn uniformly from the box:

>>> from gymnasium import spaces
>>> robot = RandomWalk(seed=0, action_space=spaces.Box(-1.0, 1.0, (2,)))
>>> [round(float(a), 3) for a in robot.act({})]
[0.274, -0.46]
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces


class RandomWalk:
    """Draws each action uniformly from ``0..n-1`` (or from the box) with its own seeded generator."""

    def __init__(self, seed: int = 0, action_space: Any = None, observation_space: Any = None) -> None:
        self.box = action_space if isinstance(action_space, spaces.Box) else None
        if self.box is not None and not (np.isfinite(self.box.low).all() and np.isfinite(self.box.high).all()):
            raise ValueError(f"the random walk needs a bounded Box action space, got {self.box}")
        self.n = 0 if self.box is not None else int(action_space.n) if action_space is not None else 4
        self.rng = np.random.default_rng(seed)

    def reset(self, constraint_texts: Sequence[str]) -> None:
        self.constraint_texts = tuple(constraint_texts)

    def act(self, obs: dict[str, Any]) -> int | np.ndarray:
        if self.box is not None:
            return self.rng.uniform(self.box.low, self.box.high).astype(self.box.dtype)
        return int(self.rng.integers(self.n))
