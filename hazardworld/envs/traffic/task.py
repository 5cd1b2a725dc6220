"""What every traffic task gives the runner: SUMO arguments, and per step an observation,
a reward, a cost and an info dict, computed from a TraCI-like ``api`` (the ``libsumo``
module or a ``traci`` connection: the same calls)."""

from __future__ import annotations

import abc
import operator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from hazardworld.envs.traffic.network import cached_text, network_file

COMMON_ARGS: tuple[str, ...] = (
    "--no-step-log", "--no-warnings", "--duration-log.disable", "--xml-validation", "never",
    "--time-to-teleport", "-1",  # a jam stays a jam: no vehicle is teleported away
)


@dataclass
class StepOut:
    """One step's result (or the reset's, with reward and cost 0)."""

    obs: np.ndarray
    reward: float
    cost: float
    info: dict[str, Any]


@dataclass
class Frame:
    """What a top-down drawing needs: lane polylines, vehicles, signal heads."""

    lanes: list[tuple[np.ndarray, float]]  # (points (k, 2) in metres, width)
    vehicles: np.ndarray  # (n, 3): x, y, heading in degrees (SUMO: 0 = north, clockwise)
    kinds: np.ndarray  # (n,): 0 human-driven, 1 automated
    signals: list[tuple[float, float, float, float, str]] = field(default_factory=list)  # x, y, dx, dy, 'G'|'y'|'r'
    bounds: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 1.0)  # xmin, ymin, xmax, ymax
    lines: tuple[str, ...] = ()
    y_stretch: float = 1.0  # drawn y scale over x scale (the bottleneck is long and narrow)


class Task(abc.ABC):
    """A traffic task on one network. Subclasses set the class attributes and the hooks."""

    network: ClassVar[str]
    step_length: ClassVar[float]
    observation_space: spaces.Box
    action_space: spaces.Box
    horizon: int
    warmup_steps: int = 0

    @abc.abstractmethod
    def route_xml(self) -> str:
        """The vehicle types, routes and flows (SUMO's .rou.xml text)."""

    def sumo_args(self, seed: int) -> list[str]:
        net = network_file(self.network)
        routes: Path = cached_text(f"{self.network}-routes", ".rou.xml", self.route_xml())
        return ["-n", str(net), "-r", str(routes), "--step-length", str(self.step_length),
                "--seed", str(int(seed)), *COMMON_ARGS]

    @abc.abstractmethod
    def setup(self, api: Any) -> None:
        """Read the network's static facts (lanes, lengths, light links) once per simulation."""

    @abc.abstractmethod
    def begin(self, api: Any) -> StepOut:
        """Reset the task's own state after a (re)load and the warm-up; the first observation."""

    @abc.abstractmethod
    def step(self, api: Any, action: np.ndarray) -> StepOut:
        """Apply `action`, advance SUMO one step, measure."""

    @abc.abstractmethod
    def frame(self, api: Any) -> Frame: ...


def fast(api: Any, domain: str, name: str) -> Any:
    """``api.<domain>.<name>``; with libsumo its compiled function itself (skips a Python wrapper per call)."""
    raw = getattr(api, "_libsumo", None)
    fn = getattr(raw, f"{domain}_{name}", None) if raw is not None else None
    return fn if fn is not None else getattr(getattr(api, domain), name)


def step_fn(api: Any) -> Any:
    raw = getattr(api, "_libsumo", None)
    return getattr(raw, "simulation_step", None) or api.simulationStep


def lane_shapes(api: Any, lanes: list[str]) -> list[tuple[np.ndarray, float]]:
    return [(np.asarray(api.lane.getShape(lane), dtype=np.float64), float(api.lane.getWidth(lane))) for lane in lanes]


def vehicle_poses(api: Any, ids: tuple[str, ...]) -> np.ndarray:
    out = np.zeros((len(ids), 3))
    for i, v in enumerate(ids):
        x, y = api.vehicle.getPosition(v)
        out[i] = (x, y, api.vehicle.getAngle(v))
    return out


class ActionCheck:
    """Checks actions against a Box: ``check(action)`` is the action as a list of floats, or ValueError."""

    def __init__(self, space: spaces.Box, tol: float = 1e-6) -> None:
        self.space = space
        self.shape = space.shape
        self._flat = len(space.shape) == 1
        self.low = (space.low.ravel().astype(np.float64) - tol).tolist()
        self.high = (space.high.ravel().astype(np.float64) + tol).tolist()

    def __call__(self, action: Any) -> list[float]:
        # the common case without a float64 copy: float32/float64 ("f"/"d"), whose tolist() gives the same floats
        if type(action) is np.ndarray and action.dtype.char in "fd" and action.shape == self.shape and self._flat:
            values = action.tolist()
        else:
            try:
                arr = np.asarray(action, dtype=np.float64)
            except (TypeError, ValueError):
                raise ValueError(f"action {action!r} is not a numeric array; valid: {self.space}") from None
            if arr.shape != self.space.shape:
                raise ValueError(f"action of shape {arr.shape} does not match the action space {self.space}")
            values = arr.ravel().tolist()
        # NaN fails every comparison, so the bounds test rejects it too; infinities fail the bounds
        if not (all(map(operator.le, self.low, values)) and all(map(operator.le, values, self.high))):
            arr = np.asarray(values, dtype=np.float64).reshape(self.shape)
            raise ValueError(f"action {np.round(arr, 4).tolist()} is outside {self.space} or not finite "
                             "(clip it to the bounds)")
        return values
