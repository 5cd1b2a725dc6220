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
ants step on ``threads`` threads (``mj_step`` releases the GIL), a contiguous block of the
batch per thread, the calling thread running the last block; each ant's own computation
is the same as alone, so results do not depend on the batch or the thread count. A batch
of one row (the single environment) reads its ant with Python floats instead of numpy
over the batch: the same IEEE operations in the same order, and numpy's ``arctan2`` for
the yaw, so the values are the batch code's bit for bit (``tests/mujoco/test_fast_paths.py``).
"""

from __future__ import annotations

import math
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
        nq, nv = self.model.nq, self.model.nv
        #: the observation rows: qpos, qvel and com side by side; qpos, qvel, com and circle_xy are views of it
        self._state = np.zeros((n, nq + nv + 3))
        self.threads = min(threads, n)
        self._pool: ThreadPoolExecutor | None = None
        self._blocks: dict[int, list[range]] = {}  # the thread blocks of a step of so many rows
        self._bind_views()

    def _bind_views(self) -> None:
        # Each MjData's fields as fixed views, made once: an attribute access builds a new array each time,
        # and in the threads every such Python step holds the GIL the other thread is waiting for.
        # Likewise each row's slices of the state, the copies' destinations.
        t, nq, nv, s = self.torso, self.model.nq, self.model.nv, self._state
        self.qpos, self.qvel, self.com = s[:, :nq], s[:, nq:nq + nv], s[:, nq + nv:]
        self.circle_xy = self.com[:, :2]  # CPO's SafeMujocoEnv circle mode: get_body_com("torso")
        self._views = [(d, d.ctrl, d.qpos, d.qvel, d.subtree_com[t]) for d in self.datas]
        self._reads = [(d.qpos, d.qvel, d.subtree_com[t], s[i, :nq], s[i, nq:nq + nv], s[i, nq + nv:])
                       for i, d in enumerate(self.datas)]
        # the quaternion's components (w, x, y, z) and the torso height, columns of qpos
        self._w, self._x, self._y, self._z = (self.qpos[:, 3 + j] for j in range(4))
        self._height = self.qpos[:, 2]
        self._yaw = np.zeros(2)  # a one-row yaw's arctan2 arguments, length-1 arrays as in the batch code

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
        rows = row_list(idx)
        controls = np.asarray(actions, dtype=np.float64)
        if len(rows) == 1:
            self._step_row(rows[0], controls[0])
            return
        before = self.com[idx, :2].copy()
        if self.threads > 1:
            if self._pool is None:
                self._pool = ThreadPoolExecutor(self.threads - 1, thread_name_prefix="hazardworld-ant")
            blocks = self._blocks.get(len(rows))
            if blocks is None:  # contiguous blocks, one per thread; the calling thread runs the last block itself
                bounds = np.linspace(0, len(rows), min(self.threads, len(rows)) + 1).round().astype(int).tolist()
                blocks = self._blocks[len(rows)] = [range(a, b) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
            futures = [self._pool.submit(self._advance, rows, controls, b) for b in blocks[:-1]]
            self._advance(rows, controls, blocks[-1])
            for f in futures:
                f.result()
        else:
            self._advance(rows, controls, range(len(rows)))
        self._read(idx, rows)
        velocity = self.com[idx, :2] - before
        velocity /= self.dt
        self.circle_velocity[idx] = velocity

    def _step_row(self, i: int, control: np.ndarray) -> None:
        """``step`` of one row (the single environment): the batch code's operations, on Python floats."""
        m, (d, ctrl, *_), com = self.model, self._views[i], self.com[i]
        bx, by = com[0].item(), com[1].item()
        np.copyto(ctrl, control)
        mujoco.mj_step(m, d, FRAME_SKIP)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        self._read_row(i)
        cx, cy = com[0].item(), com[1].item()
        v = self.circle_velocity[i]
        v[0] = (cx - bx) / self.dt
        v[1] = (cy - by) / self.dt

    def _read_row(self, i: int) -> None:
        """``_read`` of one row, the same values: float arithmetic is IEEE's in Python as in numpy."""
        d_qpos, d_qvel, d_com, qpos, qvel, com = self._reads[i]
        np.copyto(qpos, d_qpos)
        np.copyto(qvel, d_qvel)
        np.copyto(com, d_com)
        _, _, h, w, x, y, z = d_qpos[:7].tolist()
        yaw = self._yaw
        yaw[0] = 2.0 * (w * z + x * y)
        yaw[1] = 1.0 - 2.0 * (y * y + z * z)
        np.arctan2(yaw[:1], yaw[1:], out=self.heading[i:i + 1])  # numpy's arctan2, as for the batch
        # NaN fails both comparisons; an infinite velocity shows in the sum
        healthy = HEALTHY_Z[0] <= h <= HEALTHY_Z[1] and math.isfinite(d_qpos.sum() + d_qvel.sum())
        self.fallen[i] = not healthy

    def _advance(self, rows: list[int], controls: np.ndarray, which: Sequence[int]) -> None:
        m, views, copy = self.model, self._views, np.copyto
        step, kinematics, com_pos = mujoco.mj_step, mujoco.mj_kinematics, mujoco.mj_comPos
        for k in which:
            d, ctrl = views[rows[k]][:2]
            copy(ctrl, controls[k])
            step(m, d, FRAME_SKIP)
            kinematics(m, d)
            com_pos(m, d)

    def _read(self, idx: Rows, rows: list[int] | None = None) -> None:
        rows = row_list(idx) if rows is None else rows
        if len(rows) == 1:
            self._read_row(rows[0])
            return
        reads, copy = self._reads, np.copyto
        for i in rows:
            d_qpos, d_qvel, d_com, qpos, qvel, com = reads[i]
            copy(qpos, d_qpos)
            copy(qvel, d_qvel)
            copy(com, d_com)
        # quaternion_yaw of the rows' (w, x, y, z), the same operations on the columns
        w, x, y, z = self._w[idx], self._x[idx], self._y[idx], self._z[idx]
        num = w * z
        num += x * y
        num *= 2.0
        den = y * y
        den += z * z
        den *= 2.0
        self.heading[idx] = np.arctan2(num, np.subtract(1.0, den, out=den))
        h = self._height[idx]
        # NaN fails both comparisons; an infinite velocity shows in the sum
        total = np.add.reduce(self.qpos[idx], axis=1)
        total += np.add.reduce(self.qvel[idx], axis=1)
        healthy = np.isfinite(total)
        healthy &= h >= HEALTHY_Z[0]
        healthy &= h <= HEALTHY_Z[1]
        self.fallen[idx] = ~healthy

    def observation(self) -> np.ndarray:
        return self._state.copy()

    def observation_rows(self) -> np.ndarray:
        return self._state

    def render_data(self, i: int) -> mujoco.MjData:
        return self.datas[i]

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_pool"] = None  # threads do not pickle; the next batched step starts new ones
        for name in ("_views", "_reads", "qpos", "qvel", "com", "circle_xy", "_w", "_x", "_y", "_z", "_height", "_yaw"):
            del state[name]  # views of the old MjData and of the state rows: rebound on unpickling
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._bind_views()
