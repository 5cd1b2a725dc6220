"""The standard preset's trust-region schedule: geometric from delta to delta_final, applied per update."""

from __future__ import annotations

import csv
from dataclasses import replace

import pytest

from hazardworld_agents.polco.presets import get_preset, trust_region_schedule
from hazardworld_agents.polco.train import AgentConfig, train


def test_schedule_end_points_and_monotone():
    values = [trust_region_schedule(1e-2, 1e-3, k, 150) for k in range(150)]
    assert values[0] == pytest.approx(1e-2) and values[-1] == pytest.approx(1e-3)
    assert all(a > b for a, b in zip(values, values[1:], strict=False))
    # geometric: the middle update is the geometric mean of the ends
    assert trust_region_schedule(1e-2, 1e-3, 50, 101) == pytest.approx(10 ** -2.5)


def test_constant_without_final_and_bad_input():
    assert trust_region_schedule(3e-3, None, 4, 5) == 3e-3
    with pytest.raises(ValueError, match=r"update must be in \[0, 5\), got 5"):
        trust_region_schedule(1e-2, 1e-3, 5, 5)
    with pytest.raises(ValueError, match="delta_final must be in"):
        replace(get_preset("standard"), delta_final=0.5)


def test_standard_preset_shrinks_to_the_research_delta():
    p = get_preset("standard")
    assert p.delta_at(0) == 1e-2 and p.delta_at(p.updates - 1) == pytest.approx(1e-3)
    assert get_preset("quick").delta_at(3) == get_preset("quick").delta


def test_training_logs_the_scheduled_delta(tmp_path):
    preset = replace(get_preset("smoke"), updates=3, delta_final=1e-3)
    train(AgentConfig(agent="cf-trpo", preset="smoke"), tmp_path, preset=preset, progress=False)
    with open(tmp_path / "progress.csv") as fh:
        deltas = [float(r["delta"]) for r in csv.DictReader(fh)]
    assert deltas == pytest.approx([1e-2, 10 ** -2.5, 1e-3])


@pytest.mark.parametrize("agent", ["cf-ppo-lag", "ppo-lag-blind"])
def test_ppo_lagrangian_baselines_train_and_evaluate(agent, tmp_path):
    from hazardworld_agents.polco.evaluate import evaluate_run

    summary = train(AgentConfig(agent=agent, preset="smoke"), tmp_path, progress=False)
    assert summary["env_steps"] >= 2 * 128 - 8
    res = evaluate_run(tmp_path, "same-reward", episodes=3, progress=False)
    assert res["episodes"] == 3 and res["J_C"] >= res["Delta_C"] >= 0


def test_cli_lists_every_grid_agent():
    from hazardworld_agents.cli.train import POLCO_AGENTS
    from hazardworld_agents.polco.train import AGENTS

    assert POLCO_AGENTS == AGENTS


@pytest.mark.parametrize(("agent", "passes"), [("cf-ppo-lag", (4, 2048)), ("ppo-lag-blind", (10, 1024))])
def test_ppo_lagrangian_minibatch_passes_are_recorded(agent, passes, tmp_path):
    """CF-PPO-Lagrangian runs 4 epochs of 2,048 (its 20-minute budget); the text-blind one keeps PPO's defaults;
    config.json records the algorithm's own settings."""
    import json

    train(AgentConfig(agent=agent, preset="smoke"), tmp_path, progress=False)
    algo = json.loads((tmp_path / "config.json").read_text())["algorithm_config"]
    assert (algo["epochs"], algo["batch_size"]) == passes


def test_step_kl_bound_follows_the_schedule(tmp_path):
    """step_kl_bound caps each PCPO step's measured KL at bound x the update's trust region (0: unbounded)."""
    def kl_over_delta(bound: float) -> list[float]:
        preset = replace(get_preset("smoke"), updates=3, delta=1e-2, delta_final=1e-3, step_kl_bound=bound)
        out = tmp_path / str(bound)
        train(AgentConfig(agent="cf-pcpo", preset="smoke"), out, preset=preset, progress=False)
        with open(out / "progress.csv") as fh:
            return [float(r["kl"]) / float(r["delta"]) for r in csv.DictReader(fh)]

    assert max(kl_over_delta(0.0)) > 5  # the closed form: 8.5-60 x delta here (measured)
    assert max(kl_over_delta(1.5)) <= 1.5
    with pytest.raises(ValueError, match="step_kl_bound must be >= 0"):
        replace(get_preset("standard"), step_kl_bound=-1.0)
    assert get_preset("standard").step_kl_bound == 0.0  # the shipped runs: the closed form
