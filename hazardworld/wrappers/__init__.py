"""Wrappers for HazardWorld environments."""

from hazardworld.wrappers.safety import SafetyGymnasiumStep

__all__ = ["SafetyGymnasiumStep"]
