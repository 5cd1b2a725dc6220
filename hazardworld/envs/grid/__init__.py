"""HazardWorld-grid: the minigrid-based reference environment."""

from hazardworld.envs.grid.env import REWARDS, HazardWorldGridEnv
from hazardworld.envs.grid.objects import Grass, Water

__all__ = ["REWARDS", "Grass", "HazardWorldGridEnv", "Water"]
