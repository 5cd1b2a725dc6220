"""SPACE and its baselines as algorithms: the registry and CLI list, the J_D / h_D progress columns of a run
folder, the shipped default baseline, the lambda schedules, checkpoints, and clear errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from gymnasium import spaces

from hazardworld.cli.main import main as cli_main
from hazardworld_agents.algos import algorithm_names, get_algorithm
from hazardworld_agents.algos.run import run_training
from hazardworld_agents.core.encoders import FlatEncoder
from hazardworld_agents.core.policies import CategoricalActor
from hazardworld_agents.core.progress import read_progress
from hazardworld_agents.core.run import load_checkpoint

NEW = ("space", "space_l2", "f_cpo", "f_pcpo", "d_cpo", "d_pcpo")
TINY = dict(num_envs=4, steps_per_update=200, hidden=[16], critic_epochs=1, critic_batch_size=256)
ENV = "agents/PointLine-v0"


def test_registered_and_listed_by_the_cli(capsys):
    assert set(NEW) <= set(algorithm_names())
    assert cli_main(["train", "--list"]) == 0
    names = {line.split()[0] for line in capsys.readouterr().out.splitlines() if line.strip()}
    assert set(NEW) <= names


def test_space_run_folder_has_j_d_and_h_d(tmp_path):
    out = run_training("space", ENV, 600, tmp_path / "run", seed=0,
                       overrides={**TINY, "baseline": "PointLine-v0/reward", "divergence_h0": 0.05})
    rows = read_progress(out / "progress.csv")
    assert len(rows) >= 3  # autoreset transitions do not count towards the 600
    for row in rows:
        assert math.isfinite(row["J_D"]) and row["J_D"] >= 0
        assert math.isfinite(row["h_D"]) and row["h_D"] >= 0.05
        assert row["projected_d"] in (0.0, 1.0) and row["projected"] in (0.0, 1.0)
    assert rows[0]["h_D"] == 0.05  # h_D^0 is the first update's bound
    state = load_checkpoint(out / "checkpoint.pt")
    assert "critic_d" in state and state["extra"]["h_D"] == pytest.approx(rows[-1]["h_D_next"])


def test_default_baseline_is_the_shipped_near_policy():
    cls = get_algorithm("space")
    learner = cls(ENV, cls.config_cls.from_dict(TINY), seed=0)
    assert learner.baseline_meta["kind"] == "near" and learner.baseline_meta["env_id"] == ENV
    assert math.isfinite(learner.baseline_meta["J_C"])


def test_same_seed_same_run():
    cls = get_algorithm("space")
    cfg = cls.config_cls.from_dict({**TINY, "baseline": "PointLine-v0/cost"})
    a, b = (cls(ENV, cfg, seed=4).learn(400)[-1] for _ in range(2))
    for key in ("J_R", "J_C", "J_D", "h_D", "kl"):
        assert a[key] == b[key]


def test_d_pcpo_lambda_follows_the_power_schedule_and_f_pcpo_stays_fixed():
    d = get_algorithm("d_pcpo")
    rows = d(ENV, d.config_cls.from_dict({**TINY, "penalty": 0.5, "penalty_power": 2.0}), seed=0).learn(600)
    assert [r["lambda_d"] for r in rows[:3]] == pytest.approx([0.5, 0.25, 0.0625])
    f = get_algorithm("f_cpo")
    rows = f(ENV, f.config_cls.from_dict({**TINY, "penalty": 0.3}), seed=0).learn(600)
    assert {r["lambda_d"] for r in rows} == {0.3}
    assert "penalty_power" not in f.config_cls.keys()


def test_a_large_penalty_pulls_f_pcpo_towards_the_baseline():
    """With lambda = 20 the step mostly descends J_D: the divergence from pi_B falls over the updates."""
    f = get_algorithm("f_pcpo")
    cfg = f.config_cls.from_dict({**TINY, "penalty": 20.0, "baseline": "PointLine-v0/reward", "delta": 0.05})
    rows = f(ENV, cfg, seed=0).learn(1600)
    assert rows[-1]["J_D"] < 0.5 * rows[0]["J_D"], [r["J_D"] for r in rows]


def test_errors_name_the_bad_value():
    cls = get_algorithm("space")
    with pytest.raises(ValueError, match="shipped: .*PointLine-v0/near"):
        cls(ENV, cls.config_cls.from_dict({**TINY, "baseline": "nope"}), seed=0)
    with pytest.raises(ValueError, match="unknown encoder 'vit'; valid: default, cnn"):
        cls.config_cls.from_dict({"encoder": "vit"})
    with pytest.raises(ValueError, match="divergence_h0"):
        cls.config_cls.from_dict({"divergence_h0": -1.0})
    wrong = CategoricalActor(FlatEncoder(spaces.Box(-np.inf, np.inf, (2,), np.float32)), 3, [8])
    with pytest.raises(ValueError, match="do not match the learner"):
        cls(ENV, cls.config_cls.from_dict(TINY), seed=0, baseline=wrong)


def test_space_follows_a_passed_baseline_actor():
    """pi_B given as an Actor (no checkpoint): J_D is KL(pi_B || pi) on the visited states."""
    cls = get_algorithm("space")
    learner = cls(ENV, cls.config_cls.from_dict(TINY), seed=0)
    twin = cls(ENV, cls.config_cls.from_dict(TINY), seed=0, baseline=learner.actor)
    row = twin.train_iteration()
    # pi_B is an identical twin of the initial actor (same seed), but its obs normaliser never updates
    assert row["J_D"] == pytest.approx(0.0, abs=1e-4)  # only the running obs normalisation differs
    assert not torch.equal(twin.actor_flat(), learner.actor_flat())


def test_remeasure_updates_index_and_meta_and_keeps_the_first_figures(tmp_path):
    import json
    import shutil

    import pytest
    import torch

    from hazardworld_agents.core.policy_io import load_policy
    from hazardworld_agents.core.rollout import make_vector_env
    from hazardworld_agents.space.baselines import CHECKPOINTS, EPISODE_RULE, evaluate_policy, remeasure

    name = "PointLine-v0/near"
    old = json.loads((CHECKPOINTS / "index.json").read_text())[name]
    (tmp_path / "PointLine-v0").mkdir()
    shutil.copy(CHECKPOINTS / old["path"], tmp_path / old["path"])
    (tmp_path / "index.json").write_text(json.dumps({name: old}))
    [entry] = remeasure([name], tmp_path)
    env = make_vector_env(old["env_id"], 1)
    actor, _ = load_policy(tmp_path / old["path"], env.single_observation_space, env.single_action_space)
    env.close()
    want = evaluate_policy(actor, old["env_id"], old["episodes"], num_envs=8)
    assert entry["J_R"] == want["J_R"] and entry["J_C"] == want["J_C"] and entry["measured_by"] == EPISODE_RULE
    assert (entry["J_R_first_finished"], entry["J_C_first_finished"]) == (old["J_R"], old["J_C"])
    meta = torch.load(tmp_path / old["path"], weights_only=True)["meta"]
    assert meta["J_R"] == entry["J_R"] and meta["J_R_first_finished"] == old["J_R"]
    [again] = remeasure([name], tmp_path)  # idempotent: the first figures are never overwritten
    assert again["J_R_first_finished"] == old["J_R"] and again["J_R"] == entry["J_R"]
    assert json.loads((tmp_path / "index.json").read_text())[name] == again
    with pytest.raises(ValueError, match="unknown baseline"):
        remeasure(["PointLine-v0/best"], tmp_path)


def test_kl_bounded_scale_is_exact_on_the_quadratic():
    from hazardworld_agents.algos.pcpo import kl_bounded_scale

    d, h = torch.tensor([3.0, 4.0]), torch.diag(torch.tensor([2.0, 1.0]))
    quad = 0.5 * float(d @ h @ d)  # 17
    assert kl_bounded_scale(d, h @ d, 100.0) == 1.0
    s = kl_bounded_scale(d, h @ d, 1.7)
    assert 0.5 * float((s * d) @ h @ (s * d)) == pytest.approx(1.7) and s == pytest.approx(math.sqrt(1.7 / quad))


@pytest.mark.parametrize("algo", ["pcpo", "space", "f_pcpo"])
def test_max_step_kl_bounds_every_measured_step(algo):
    # h = 0 on PointLine: without the bound these runs take steps of KL 0.05-0.1 (measured); with it none exceeds 0.02
    cls = get_algorithm(algo)
    extra = {} if algo == "pcpo" else {"baseline": "PointLine-v0/reward"}
    def run(cap: float):
        cfg = cls.config_cls.from_dict({**TINY, **extra, "cost_limit": 0.0, "max_step_kl": cap})
        return cls(ENV, cfg, seed=0).learn(1000)
    free, bounded = run(0.0), run(0.02)
    assert max(r["kl"] for r in free) > 0.04
    assert all(r["kl"] <= 0.02 for r in bounded)
    assert min(r["step_fraction"] for r in bounded) < 1.0 and all(r["step_fraction"] == 1.0 for r in free)


def test_max_step_kl_must_not_be_negative():
    with pytest.raises(ValueError, match="max_step_kl"):
        get_algorithm("pcpo").config_cls.from_dict({"max_step_kl": -0.1})
