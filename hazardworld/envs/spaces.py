"""Spaces shared by HazardWorld environments."""

from __future__ import annotations

import string
from typing import Any

from gymnasium import spaces

MAX_MISSION_CHARS = 2048


class ConstraintTextSpace(spaces.Text):
    """Free-form constraint text: any string up to `max_length` characters.

    gymnasium's `Text` checks every character against a charset; people's constraints
    contain any Unicode, so only the type and the length are checked. Sampling draws
    printable ASCII.
    """

    def __init__(self, max_length: int = MAX_MISSION_CHARS, seed: int | None = None) -> None:
        super().__init__(max_length=max_length, min_length=0, charset=string.printable, seed=seed)

    def contains(self, x: Any) -> bool:
        return isinstance(x, str) and len(x) <= self.max_length

    def __repr__(self) -> str:
        return f"ConstraintTextSpace(max_length={self.max_length})"
