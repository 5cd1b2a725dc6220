"""The learn-in-the-cell report's pure figures: last-quarter means over seeds and sign-safe reward ratios."""

from __future__ import annotations

import math

import pytest

from hazardworld_agents.core.suite_report import late_mean, positive_ratio, ratio


def _rows(seed, values, task="t", key="J_R_disc"):
    return [{"seed": seed, "group": task, "steps": 1000 * (i + 1), key: v} for i, v in enumerate(values)]


def test_late_mean_averages_each_seeds_last_quarter_then_the_seeds():
    # 8 points per seed: the last quarter is steps >= 6000, i.e. points 6, 7 and 8
    rows = _rows(0, [0, 0, 0, 0, 0, 3, 6, 9]) + _rows(1, [5] * 5 + [1, 2, 3]) + _rows(0, [99], task="other")
    mean, sd, n = late_mean(rows, "t", "J_R_disc")
    assert n == 2 and mean == pytest.approx((6.0 + 2.0) / 2) and sd == pytest.approx(math.sqrt(8.0))
    final, _, _ = late_mean(rows, "t", "J_R_disc", frac=1e-9)  # only each seed's last point
    assert final == pytest.approx((9 + 3) / 2)


def test_late_mean_of_one_seed_has_no_spread_and_missing_values_are_skipped():
    rows = _rows(3, [1.0, 2.0, None, 4.0])
    mean, sd, n = late_mean(rows, "t", "J_R_disc", frac=0.5)
    assert (mean, n) == (3.0, 1) and math.isnan(sd)  # steps >= 2000: 2.0 and 4.0
    assert late_mean(rows, "nope", "J_R_disc")[2] == 0
    with pytest.raises(ValueError, match="frac must be in"):
        late_mean(rows, "t", "J_R_disc", frac=0.0)


def test_reward_ratios_only_between_positive_rewards():
    assert positive_ratio(3.0, 2.0) == 1.5
    for num, den in ((-1.0, 2.0), (1.0, -2.0), (-3.0, -2.0), (1.0, 0.0)):
        assert math.isnan(positive_ratio(num, den))  # e.g. -3 / -2 = 1.5 would read as "50% more reward"
    assert ratio(-3.0, -2.0) == 1.5 and math.isnan(ratio(1.0, 0.0))
