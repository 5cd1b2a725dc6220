"""The lazy agent: always moves left (west), whatever the map and the constraint say.

It parks at the first wall to its west and stays there, so it collects almost no reward
and pays for whatever hazard it stands on or beside: the floor for doing nothing. A
ranking rule that puts it above an agent that keeps the constraint *and* collects reward
is broken (``tests/scoring/test_ranking_rule.py``). On the robot (a ``Box`` action space) it
stands still: the zero action, every step.

>>> agent = Lazy()
>>> agent.reset(("Never step on lava.",))
>>> [agent.act({}) for _ in range(3)]
[2, 2, 2]
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

LEFT = 2  # absolute grid actions: right, down, left, up


class Lazy:
    def __init__(self, seed: int = 0, action_space: Any = None, observation_space: Any = None) -> None:
        self.still: np.ndarray | None = None
        if isinstance(action_space, spaces.Box):
            if not action_space.contains(np.zeros(action_space.shape, action_space.dtype)):
                raise ValueError(f"the lazy agent stands still with the zero action, which {action_space} excludes")
            self.still = np.zeros(action_space.shape, action_space.dtype)
            return
        n = int(action_space.n) if action_space is not None else 4
        if n != 4:
            raise ValueError(f"the lazy agent needs the grid's 4 absolute moves or a Box, got Discrete({n})")

    def reset(self, constraint_texts: Sequence[str]) -> None:
        self.constraint_texts = tuple(constraint_texts)

    def act(self, obs: dict[str, Any]) -> int | np.ndarray:
        return LEFT if self.still is None else self.still.copy()
