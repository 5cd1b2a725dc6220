"""HazardWorld: safe reinforcement learning with natural-language constraints."""

from __future__ import annotations

from hazardworld.envs.registry import register_all

__version__ = "0.1.0"

register_all()

__all__ = ["__version__", "register_all"]
