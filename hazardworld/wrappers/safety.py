"""Safety-Gymnasium's 6-tuple step API on top of a HazardWorld environment."""

from __future__ import annotations

from typing import Any

import gymnasium


class SafetyGymnasiumStep(gymnasium.Wrapper):
    """`step` returns ``(obs, reward, cost, terminated, truncated, info)``, cost = ``info["cost"]``.

    This is the API of Safety-Gymnasium and OmniSafe; `reset` is unchanged.
    """

    def step(self, action: Any):  # type: ignore[override]
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, float(info["cost"]), terminated, truncated, info
