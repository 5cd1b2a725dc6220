"""The ant robot: gymnasium's ant model (it ships with gymnasium), 8 motors, simulated by MuJoCo.

Sources: the model is ``gymnasium/envs/mujoco/assets/ant.xml`` unchanged (torso sphere and
four two-joint legs, motors of gear 150 with controls in [-1, 1], RK4 at 0.01 s), stepped
with gymnasium's ``Ant-v5`` frame skip of 5 (0.05 s an env step, one
``mj_step(model, data, 5)`` call). CPO's ant (``envs/mujoco/ant_env.py``, rllab) falls
when the torso height ``qpos[2]`` leaves [0.2, 1.0] or the state is not finite; its
observation is ``qpos`` (15: torso position, orientation quaternion, 8 joint angles),
``qvel`` (14) and the torso's subtree centre of mass (3: the whole ant's), 32 numbers.
Its reset noise is rllab's: ``qpos0 + 0.01 N(0, 1)``, ``qvel = 0.1 N(0, 1)``.

The heading (for the Gather sensors) is the torso's yaw from its quaternion. CPO's
``AntGatherEnv`` read ``qpos[6]`` (``ORI_IND = 6``), one quaternion component, as the
angle, which rllab's own comment calls "not accurate for quaternions"; the yaw is what
that index meant.

After each step the positions and centre of mass are recomputed for the final state
(``mj_kinematics`` and ``mj_comPos``: ``mj_step`` leaves them one substep old). Several
ants step in a thread pool (``mj_step`` releases the GIL), a contiguous slice of the
batch per thread; each ant's own computation is the same as alone, so results do not
depend on the batch or the thread count.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import gymnasium
import mujoco
import numpy as np

from hazardworld.envs.mujoco.arena import add_walls, compile_spec
from hazardworld.envs.mujoco.bodies import Bodies, Rows, row_list

ANT_XML = Path(gymnasium.__file__).resolve().parent / "envs" / "mujoco" / "assets" / "ant.xml"
FRAME_SKIP = 5  # gymnasium Ant-v5
HEALTHY_Z = (0.2, 1.0)
QPOS_NOISE, QVEL_NOISE = 0.01, 0.1  # rllab's MujocoEnv.reset_mujoco


def ant_model(walls: float | None, render_size: tuple[int, int]) -> mujoco.MjModel:
    if not ANT_XML.is_file():
        raise FileNotFoundError(f"gymnasium's ant model is missing: {ANT_XML} (reinstall gymnasium[mujoco])")
    spec = mujoco.MjSpec.from_file(str(ANT_XML))
    if walls is not None:
        add_walls(spec, walls)
    return compile_spec(spec, render_size)


def quaternion_yaw(quat: np.ndarray) -> np.ndarray:
    """Yaw (rad) of (w, x, y, z) quaternions, shape (..., 4) -> (...)."""
    w, x, y, z = quat[..., 0], quat[..., 1], quat[..., 2], quat[..., 3]
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def default_threads(n: int) -> int:
    return max(1, min(n, os.cpu_count() or 1))


class AntBodies(Bodies):
    """``n`` ants, one ``MjData`` each; state arrays mirror each data's ``qpos``, ``qvel`` and com."""

    obs_dim = 15 + 14 + 3
    dt = FRAME_SKIP * 0.01

    def __init__(
        self, n: int, walls: float | None = None, render_size: tuple[int, int] = (480, 480), threads: int = 1
    ) -> None:
        super().__init__(n)
        if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
            raise ValueError(f"threads must be a positive int, got {threads!r}")
        self.model = ant_model(walls, render_size)
        if abs(self.model.opt.timestep * FRAME_SKIP - self.dt) > 1e-12:
            raise ValueError(f"{ANT_XML}: timestep {self.model.opt.timestep} is not 0.01 s")
        self.datas = [mujoco.MjData(self.model) for _ in range(n)]
        self.torso = self.model.body("torso").id
        self.qpos = np.zeros((n, self.model.nq))
        self.qvel = np.zeros((n, self.model.nv))
        self.threads = min(threads, n)
        self._pool: ThreadPoolExecutor | None = None
        self._bind_views()

    def _bind_views(self) -> None:
        # Each MjData's fields as fixed views, made once: an attribute access builds a new array each time,
        # and in the threads every such Python step holds the GIL the other thread is waiting for.
        t = self.torso
        self._views = [(d, d.ctrl, d.qpos, d.qvel, d.subtree_com[t]) for d in self.datas]

    def reset(self, idx: Rows, rngs: Sequence[np.random.Generator]) -> None:
        m = self.model
        for i, rng in zip(row_list(idx), rngs, strict=True):
            d = self.datas[i]
            mujoco.mj_resetData(m, d)
            d.qpos[:] = m.qpos0 + rng.normal(size=m.nq) * QPOS_NOISE
            d.qvel[:] = rng.normal(size=m.nv) * QVEL_NOISE
            mujoco.mj_forward(m, d)
        self._read(idx)
        self.circle_velocity[idx] = 0.0

    def step(self, actions: np.ndarray, idx: Rows) -> None:
        before = self.com[idx, :2].copy()
        rows = row_list(idx)
        controls = np.asarray(actions, dtype=np.float64)
        if self.threads > 1 and len(rows) > 1:
            if self._pool is None:
                self._pool = ThreadPoolExecutor(self.threads, thread_name_prefix="hazardworld-ant")
            chunks = np.array_split(np.arange(len(rows)), min(self.threads, len(rows)))
            for f in [self._pool.submit(self._advance, rows, controls, c) for c in chunks]:
                f.result()
        else:
            self._advance(rows, controls, range(len(rows)))
        self._read(idx)
        self.circle_velocity[idx] = (self.com[idx, :2] - before) / self.dt

    def _advance(self, rows: list[int], controls: np.ndarray, which: Sequence[int]) -> None:
        m, views, copy = self.model, self._views, np.copyto
        step, kinematics, com_pos = mujoco.mj_step, mujoco.mj_kinematics, mujoco.mj_comPos
        for k in which:
            d, ctrl = views[rows[k]][:2]
            copy(ctrl, controls[k])
            step(m, d, FRAME_SKIP)
            kinematics(m, d)
            com_pos(m, d)

    def _read(self, idx: Rows) -> None:
        qpos, qvel, com, views, copy = self.qpos, self.qvel, self.com, self._views, np.copyto
        for i in row_list(idx):
            _, _, d_qpos, d_qvel, d_com = views[i]
            copy(qpos[i], d_qpos)
            copy(qvel[i], d_qvel)
            copy(com[i], d_com)
        q = qpos[idx]
        self.heading[idx] = quaternion_yaw(q[:, 3:7])
        self.circle_xy[idx] = com[idx, :2]  # CPO's SafeMujocoEnv circle mode: get_body_com("torso")
        z = q[:, 2]
        # NaN fails both comparisons; an infinite velocity shows in the sum
        healthy = (z >= HEALTHY_Z[0]) & (z <= HEALTHY_Z[1]) & np.isfinite(q.sum(axis=1) + qvel[idx].sum(axis=1))
        self.fallen[idx] = ~healthy

    def observation(self) -> np.ndarray:
        return np.concatenate((self.qpos, self.qvel, self.com), axis=1)

    def render_data(self, i: int) -> mujoco.MjData:
        return self.datas[i]

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_pool"] = None  # threads do not pickle; the next batched step starts new ones
        del state["_views"]  # views of the old MjData: the copies are rebound
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._bind_views()
