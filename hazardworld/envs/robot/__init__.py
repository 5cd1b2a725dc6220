"""HazardWorld-robot: the MuJoCo task layer (builder / task / robot / one module per object type)."""

import os
import sys

# Offscreen rendering needs EGL on a headless Linux; this must be chosen before mujoco is
# first imported (the submodules below import it). A user's own MUJOCO_GL wins.
if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

from hazardworld.envs.robot.builder import HazardWorldRobotEnv  # noqa: E402
from hazardworld.envs.robot.layout import RobotLayout, generate_layout  # noqa: E402

__all__ = ["HazardWorldRobotEnv", "RobotLayout", "generate_layout"]
