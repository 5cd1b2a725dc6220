"""Runners: one task on one SUMO simulation, in this process or in a child process.

* :class:`LocalRunner` drives SUMO from this process: through libsumo (fastest; one per
  process) or through TraCI (the ``sumo`` binary as a child, over a socket).
* :class:`ProcessRunner` runs a :class:`LocalRunner` with libsumo in a child process
  (``python -m hazardworld.envs.traffic.host``) and talks to it over a socket pair. It is
  how a second, third, ... libsumo environment in one process avoids the first one's
  simulation; every call has a deadline, and a child that dies or stops answering raises
  :class:`TrafficSimulationError` instead of hanging.

:func:`open_runner` picks one. Every runner answers ``reset(seed)``, ``step(action)``,
``frame()``, ``save_state()`` (the episode's seed and actions), ``load_state(state)`` (replays
them) and ``close()``.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import tempfile
from multiprocessing.connection import Connection
from typing import Any

import numpy as np

from hazardworld.envs.traffic.bottleneck import BottleneckConfig, BottleneckTask
from hazardworld.envs.traffic.grid import GridConfig, GridTask
from hazardworld.envs.traffic.sumo import (
    LibsumoSimulation,
    SumoNotFoundError,
    TraciSimulation,
    TrafficSimulationError,
    check_backend,
    libsumo_free,
    open_simulation,
    sumo_errors,
)
from hazardworld.envs.traffic.task import Frame, StepOut, Task

TASKS: dict[str, tuple[type[Task], type]] = {
    "grid": (GridTask, GridConfig),
    "bottleneck": (BottleneckTask, BottleneckConfig),
}
PLACEMENTS: tuple[str, ...] = ("libsumo", "libsumo-subprocess", "traci")


def make_task(name: str, config: Any) -> Task:
    if name not in TASKS:
        raise ValueError(f"unknown traffic task {name!r}; valid: {', '.join(TASKS)}")
    task_cls, config_cls = TASKS[name]
    if not isinstance(config, config_cls):
        raise TypeError(f"task {name!r} needs a {config_cls.__name__}, got {type(config).__name__}")
    return task_cls(config)


def _reraise(exc: BaseException) -> None:
    raise exc


class LocalRunner:
    """A task on a simulation driven from this process."""

    def __init__(self, task_name: str, config: Any, backend: str = "libsumo", timeout_s: float = 60.0,
                 sumo_binary: str | None = None) -> None:
        self.task = make_task(task_name, config)
        self.sim = open_simulation(backend, timeout_s, sumo_binary)
        self.placement = backend
        self.started = False
        self.seed: int | None = None
        self.actions: list[list[float]] = []  # since the last reset, for save_state

    def _guard(self, what: str, fn: Any, *args: Any) -> Any:
        try:
            return fn(*args)
        except (TrafficSimulationError, SumoNotFoundError):
            self.close()
            raise
        except sumo_errors() as exc:
            detail = self.sim.stderr_tail() if isinstance(self.sim, TraciSimulation) else ""
            self.close()
            raise TrafficSimulationError(
                f"SUMO failed during {what} ({self.placement}): {type(exc).__name__}: {exc}"
                + (f"; SUMO said: {detail}" if detail else "")
            ) from exc

    def _load(self, seed: int) -> None:
        args = self.task.sumo_args(seed)
        if self.started:
            self.sim.load(args)
        else:
            self.sim.start(args)
            self.started = True
            self.task.setup(self.sim.api)
        self.seed = seed

    def reset(self, seed: int) -> StepOut:
        def run() -> StepOut:
            self._load(seed)
            self.actions = []
            return self.task.begin(self.sim.api)

        return self._guard("reset", run)

    def step(self, action: list[float]) -> StepOut:
        if not self.started:
            raise TrafficSimulationError("the simulation is not running (closed after an error?): call reset()")
        try:  # the common case without _guard's call; a failure goes through it, handled the same way
            out = self.task.step(self.sim.api, action)
        except Exception as exc:  # noqa: BLE001 - re-raised by _guard
            self._guard("step", _reraise, exc)
            raise
        self.actions.append(list(action))
        return out

    def frame(self) -> Frame:
        return self._guard("render", self.task.frame, self.sim.api)

    def save_state(self) -> dict[str, Any]:
        """The episode so far as (SUMO seed, actions): replaying them rebuilds the state exactly.

        SUMO's own saveState/loadState was not exact here (its route-reading RNG differs
        between a started and a reloaded simulation), and a same-seed replay is.
        """
        if not self.started:
            raise TrafficSimulationError("no running episode to save: call reset()")
        return {"seed": self.seed, "actions": [list(a) for a in self.actions]}

    def load_state(self, state: dict[str, Any]) -> StepOut:
        out = self.reset(int(state["seed"]))
        for action in state["actions"]:
            out = self.step(action)
        return out

    def pid(self) -> int:
        sim_pid = getattr(self.sim, "pid", None)
        return int(sim_pid) if sim_pid is not None else os.getpid()

    def close(self) -> None:
        self.started = False
        self.sim.close()


class ProcessRunner:
    """A libsumo :class:`LocalRunner` in a child process; the same methods, over a socket pair."""

    placement = "libsumo-subprocess"

    def __init__(self, task_name: str, config: Any, timeout_s: float = 60.0, startup_timeout_s: float = 120.0) -> None:
        self.timeout_s = float(timeout_s)
        parent, child = socket.socketpair()
        self._stderr = tempfile.TemporaryFile()
        try:
            self.proc: subprocess.Popen | None = subprocess.Popen(
                [sys.executable, "-m", "hazardworld.envs.traffic.host", str(child.fileno())],
                pass_fds=(child.fileno(),), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=self._stderr,
            )
        finally:
            child.close()
        self.conn: Connection | None = Connection(parent.detach())
        self._call("start", (task_name, config, self.timeout_s), timeout=startup_timeout_s)

    def _stderr_tail(self, limit: int = 800) -> str:
        self._stderr.seek(0)
        return self._stderr.read().decode("utf-8", "replace").strip()[-limit:]

    def _dead(self, why: str) -> TrafficSimulationError:
        code = self.proc.poll() if self.proc is not None else None
        tail = self._stderr_tail()
        self.close(kill=True)
        return TrafficSimulationError(
            f"the SUMO host process {why}" + (f" (exit code {code})" if code is not None else "")
            + (f": {tail}" if tail else "")
        )

    def _call(self, method: str, args: tuple = (), timeout: float | None = None) -> Any:
        if self.conn is None or self.proc is None:
            raise TrafficSimulationError("the SUMO host process is closed (after an error?): call reset()")
        try:
            self.conn.send((method, args))
        except OSError:
            raise self._dead("is gone") from None
        limit = self.timeout_s if timeout is None else timeout
        if not self.conn.poll(limit):
            raise self._dead(f"did not answer {method!r} within {limit} s")
        try:
            status, payload = self.conn.recv()
        except (EOFError, OSError):
            raise self._dead(f"died during {method!r}") from None
        if status == "ok":
            return payload
        kind, message = payload
        if kind != "TrafficSimulationError":
            self.close()
        raise (SumoNotFoundError if kind == "SumoNotFoundError" else TrafficSimulationError)(message)

    def reset(self, seed: int) -> StepOut:
        return self._call("reset", (seed,))

    def step(self, action: np.ndarray) -> StepOut:
        return self._call("step", (action,))

    def frame(self) -> Frame:
        return self._call("frame")

    def save_state(self) -> dict[str, Any]:
        return self._call("save_state")

    def load_state(self, state: dict[str, Any]) -> StepOut:
        return self._call("load_state", (state,))

    def pid(self) -> int:
        if self.proc is None:
            raise TrafficSimulationError("the SUMO host process is closed")
        return int(self.proc.pid)

    def close(self, kill: bool = False) -> None:
        conn, self.conn = self.conn, None
        proc, self.proc = self.proc, None
        if conn is not None:
            if not kill:
                try:
                    conn.send(("close", ()))
                    conn.poll(min(self.timeout_s, 10.0))
                except OSError:
                    pass
            conn.close()
        if proc is not None:
            try:
                proc.wait(timeout=0 if kill else min(self.timeout_s, 10.0))
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()

    def __del__(self) -> None:
        if getattr(self, "proc", None) is not None:
            self.close(kill=True)


Runner = LocalRunner | ProcessRunner


def open_runner(task_name: str, config: Any, backend: str = "libsumo", in_process: bool | None = None,
                timeout_s: float = 60.0, sumo_binary: str | None = None) -> Runner:
    """A runner for `task_name`: libsumo here if free (or `in_process=True`), else in a child; or TraCI."""
    check_backend(backend)
    if backend == "traci":
        if in_process is not None:
            raise ValueError("in_process applies to backend='libsumo' only (TraCI always runs SUMO as a child)")
        return LocalRunner(task_name, config, "traci", timeout_s, sumo_binary)
    if sumo_binary is not None:
        raise ValueError("sumo_binary applies to backend='traci' only (libsumo is linked in)")
    if in_process or (in_process is None and libsumo_free()):
        try:
            return LocalRunner(task_name, config, "libsumo", timeout_s)
        except TrafficSimulationError:
            if in_process:  # asked for this process's libsumo, and another simulation holds it
                raise
    return ProcessRunner(task_name, config, timeout_s)


__all__ = ["PLACEMENTS", "TASKS", "LibsumoSimulation", "LocalRunner", "ProcessRunner", "make_task", "open_runner"]
