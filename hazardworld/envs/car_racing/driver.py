"""A scripted, noisy driver for CarRacingBrake-v0: the source of the shipped (synthetic) demonstrations.

It reads the simulator's state (the car's pose and speed, the track's centre line), which a policy on pixels
never sees: it steers at a point `lookahead` tiles ahead, holds a target speed with the gas, and brakes
when it is too fast for the coming bend. Noise makes it human-like and constraint-mismatched: Gaussian steering
noise, and nervous brake taps (a tap starts with probability `tap_rate` per step and lasts `tap_steps` steps),
so that it brakes more often than the 5 onsets the constraint allows.

A style may instead hold the brake through a bend's entry (`brake_hold`): once it brakes for a bend it keeps
braking until it is down to the corner speed, so that each bend gives one onset and a run of braking frames
rather than a few taps on and off the threshold (the `near_bends` style, which the `near` baseline is cloned
from: agents/RESULTS-space.md, "Car Racing `near`").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DriverStyle:
    target_speed: float = 45.0  # m/s-ish units of CarRacing's hull velocity
    corner_speed: float = 28.0  # speed to brake down to before a sharp bend
    lookahead: int = 5  # tiles ahead to steer at
    steer_gain: float = 2.0
    steer_noise: float = 0.15  # std of the Gaussian added to the steering
    tap_rate: float = 0.01  # chance per step that a nervous brake tap starts
    tap_steps: int = 4
    corner_brake: bool = True  # brake (not just lift) before sharp bends
    bend_angle: float = 0.6  # radians: a bend this sharp, 3 * lookahead tiles ahead, asks for the corner speed
    brake_margin: float = 8.0  # brake when faster than the speed limit by more than this
    brake_hold: bool = False  # once braking for a bend, hold the brake until down to the corner speed
    brake_force: float = 0.6  # the brake pedal when braking for a bend (nervous taps press 0.5)

    def __post_init__(self) -> None:
        for name in ("target_speed", "corner_speed", "steer_gain", "steer_noise", "tap_rate", "bend_angle",
                     "brake_margin", "brake_force"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")
        if not 0 <= self.tap_rate <= 1 or self.lookahead < 1 or self.tap_steps < 1:
            raise ValueError(f"need 0 <= tap_rate <= 1, lookahead >= 1, tap_steps >= 1; got {self!r}")


# Styles used for the demonstrations and for the Car Racing baseline policies (behaviour cloning of each).
STYLES: dict[str, DriverStyle] = {
    "human": DriverStyle(),  # the synthetic "human": noisy, brakes too often
    "cost": DriverStyle(target_speed=30.0, tap_rate=0.0, corner_brake=False),  # never brakes: J_C = 0, slow
    "reward": DriverStyle(target_speed=60.0, corner_speed=30.0, tap_rate=0.02),  # fast, brakes a lot
    "near": DriverStyle(tap_rate=0.003),  # brakes at bends and rarely otherwise (measured: ~8.5 per 1000 steps)
    # the `near` baseline's source: no taps, one held brake per sharp bend, about 5 onsets per 1000 steps. The
    # pedal is the default 0.6: a clone of a 0.3 hold, sampled with its noise, crossed 0 inside the hold and
    # measured 15.3 onsets an episode (0.6: 4.0; 1.0: 6.8 and 9.0 on two episode sets; RESULTS-space.md)
    "near_bends": DriverStyle(tap_rate=0.0, bend_angle=0.8, brake_force=0.6, brake_hold=True),
}


class NoisyDriver:
    """`act(env)` -> (steer, gas, brake) for the current state of a CarRacingBrakeEnv (or a wrapper of one)."""

    def __init__(self, style: DriverStyle | str = "human", seed: int = 0) -> None:
        if isinstance(style, str):
            if style not in STYLES:
                raise ValueError(f"unknown driver style {style!r}; valid: {', '.join(STYLES)}")
            style = STYLES[style]
        self.style = style
        self.rng = np.random.default_rng(seed)
        self._tap_left = 0
        self._holding = False  # brake_hold: braking for a bend until down to the corner speed

    def act(self, env) -> np.ndarray:
        s = self.style
        inner = env.unwrapped.inner
        car, track = inner.car, inner.track
        x, y = car.hull.position
        heading = car.hull.angle
        fwd = np.array([-math.sin(heading), math.cos(heading)])
        pts = np.array([(t[2], t[3]) for t in track])
        i = int(np.argmin(((pts - (x, y)) ** 2).sum(1)))
        target = pts[(i + s.lookahead) % len(pts)] - (x, y)
        err = math.atan2(fwd[0] * target[1] - fwd[1] * target[0], fwd @ target)  # > 0: target to the left
        steer = float(np.clip(-s.steer_gain * err + self.rng.normal(0.0, s.steer_noise), -1.0, 1.0))
        far = pts[(i + 3 * s.lookahead) % len(pts)] - pts[i]
        bend = abs(math.atan2(fwd[0] * far[1] - fwd[1] * far[0], fwd @ far))
        speed = float(np.linalg.norm(car.hull.linearVelocity))
        sharp = bend > s.bend_angle
        limit = s.corner_speed if sharp else s.target_speed
        gas = 0.5 if speed < limit else 0.0
        if s.brake_hold:  # a sharp bend starts it; only the corner speed ends it (not the bend's angle flickering)
            start = sharp and speed > limit + s.brake_margin
            self._holding = s.corner_brake and (start or (self._holding and speed > s.corner_speed))
            brake = s.brake_force if self._holding else 0.0
            gas = 0.0 if self._holding else gas
        else:
            brake = s.brake_force if (s.corner_brake and speed > limit + s.brake_margin) else 0.0
        if self._tap_left == 0 and self.rng.random() < s.tap_rate:
            self._tap_left = s.tap_steps
        if self._tap_left > 0:
            self._tap_left -= 1
            brake, gas = 0.5, 0.0
        return np.array([steer, gas, brake], dtype=np.float32)
