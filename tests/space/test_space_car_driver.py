"""The scripted driver's `near_bends` style, which the Car Racing `near` baseline is cloned from, and the styles
that were there before it, which must drive exactly as they did (agents/RESULTS-space.md, "Car Racing `near`")."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

pytest.importorskip("Box2D", reason="Car Racing needs the car-racing extra (box2d)")

from hazardworld.envs.car_racing.demos import record_driver  # noqa: E402
from hazardworld.envs.car_racing.driver import STYLES, DriverStyle  # noqa: E402
from hazardworld_agents.space.behaviour_cloning import KIND_STYLES, main  # noqa: E402

# SHA-256 of the actions each style takes in a 200-step episode of seed 0, taken from the driver before
# `near_bends` and its fields existed (commit b4787ae): adding a style must not change what the others do
BEFORE_NEAR_BENDS = {
    "human": "139b983aceec4d8618df2aefa8af96898a7b5ed791e96a9d4efd6d5ab182f836",
    "cost": "a22736f1a8fd0749fd210bcdda859b38028103e2acfeb68de7433a00fc37e96c",
    "reward": "0f96be1c69ac3beb6a4253354f693aeb1db14be0fbb8e0948c9c2a34982c897c",
    "near": "5782945ff45c5f58982d307010a797a0f60c38983a6cb6e361cc8ed8721612f7",
}


def _actions(style: str, steps: int, seed: int) -> tuple[np.ndarray, list[int]]:
    rec = record_driver(style, 1, steps, seed=seed)
    return np.stack([s[1] for s in rec.steps]), [i for i, s in enumerate(rec.steps) if s[3] > 0]


@pytest.mark.parametrize("style", sorted(BEFORE_NEAR_BENDS))
def test_the_earlier_driver_styles_are_byte_identical(style):
    actions, _ = _actions(style, 200, seed=0)
    assert hashlib.sha256(actions.tobytes()).hexdigest() == BEFORE_NEAR_BENDS[style]


def test_the_new_fields_default_to_the_earlier_driver():
    d = DriverStyle()
    assert (d.bend_angle, d.brake_margin, d.brake_force, d.brake_hold) == (0.6, 8.0, 0.6, False)
    assert all(not s.brake_hold for name, s in STYLES.items() if name != "near_bends")
    with pytest.raises(ValueError, match="brake_force"):
        DriverStyle(brake_force=-0.1)


def test_near_bends_brakes_about_five_times_per_1000_steps_in_long_held_runs():
    style = STYLES["near_bends"]
    assert style.tap_rate == 0 and style.brake_hold and style.corner_brake  # brakes only for bends
    # seed 1001 is the second of the recorded demonstrations (seeds 1000-1009); measured with the 0.6 pedal:
    # 5 onsets, 23 braking frames. Seeds 1000-1003: 5, 5, 6, 6 onsets, 4.6-5.2 braking frames an onset.
    actions, onsets = _actions("near_bends", 1000, seed=1001)
    braking = actions[:, 2] > 0
    assert 3 <= len(onsets) <= 7
    assert braking.sum() >= 4 * len(onsets)  # a held brake: runs of frames, not taps (a tap is one frame)
    assert set(np.unique(actions[braking, 2]).tolist()) == {np.float32(style.brake_force)}
    assert not (actions[braking, 1] > 0).any()  # no gas while braking


def test_the_near_baseline_is_cloned_from_near_bends():
    assert KIND_STYLES == {"cost": "cost", "reward": "reward", "near": "near_bends"}
    assert set(KIND_STYLES.values()) <= set(STYLES)
    with pytest.raises(SystemExit):  # one file cannot be every kind's demonstrations
        main(["--kind", "near", "--kind", "cost", "--demos", "x.npz"])
