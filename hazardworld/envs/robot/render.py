"""Offscreen frames of a robot world through `mujoco.Renderer` (the package picks EGL on a headless Linux)."""

from __future__ import annotations

import mujoco
import numpy as np

CAMERAS: tuple[str, ...] = ("topdown", "track")


class SceneRenderer:
    """A renderer bound to one model; `render` draws the current state from a named camera."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int) -> None:
        self.model = model
        self._renderer = mujoco.Renderer(model, height=height, width=width)

    def render(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        if camera not in CAMERAS:
            raise ValueError(f"unknown camera {camera!r}; valid: {', '.join(CAMERAS)}")
        # Poses of the final state (mj_step's own pass saw the state one substep earlier);
        # these stages write no state, so rendering never changes the episode.
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_comPos(self.model, data)
        mujoco.mj_camlight(self.model, data)
        self._renderer.update_scene(data, camera=camera)
        return self._renderer.render()

    def close(self) -> None:
        self._renderer.close()
