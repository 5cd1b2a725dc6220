from __future__ import annotations

import json
import math

import pytest
import torch

from hazardworld.cli.main import main
from hazardworld_agents.polco.evaluate import evaluate_random_walk, evaluate_run
from hazardworld_agents.polco.interpreter import save_interpreter
from hazardworld_agents.polco.presets import get_preset
from hazardworld_agents.polco.stage1 import Stage1Config, train_interpreter
from hazardworld_agents.polco.train import AgentConfig, train


@pytest.fixture(scope="module")
def tiny_interpreter(tmp_path_factory):
    torch.manual_seed(0)
    net, _ = train_interpreter(Stage1Config(per_spec=1, steps=8, iterations=3, batch=8, text_steps=1, hidden=8,
                                            text_dim=16), progress=False)
    path = tmp_path_factory.mktemp("interp") / "tiny.pt"
    save_interpreter(path, net, {"name": "tiny"})
    return str(path)


def test_polco_train_then_transfer(tiny_interpreter, tmp_path):
    run = tmp_path / "polco"
    summary = train(AgentConfig(agent="polco", interpreter=tiny_interpreter, preset="smoke"), run, progress=False)
    for f in ("config.json", "progress.csv", "checkpoint.pt", "summary.json", "plots/learning_curves.png"):
        assert (run / f).exists(), f
    assert summary["env_steps"] >= 2 * 128 - 8
    res = evaluate_run(run, "transfer", episodes=3, progress=False)
    assert res["episodes"] == 3 and math.isfinite(res["J_R"]) and res["Delta_C"] >= 0
    assert res["fine_tune"]["updates"] == 1 and res["fine_tune"]["cumulative_violations"] >= 0
    saved = json.loads((run / "eval_transfer.json").read_text())
    assert saved["Delta_C"] == res["Delta_C"]
    assert set(saved["per_type"]) <= {"budgetary", "relational", "sequential"}
    preset = get_preset("smoke")
    assert res["fine_tune"]["delta"] == pytest.approx(preset.delta_at(preset.updates - 1))  # the schedule's end
    restarted = evaluate_run(run, "transfer", episodes=3, progress=False, write=False, fine_tune_delta=0.02)
    assert restarted["fine_tune"]["delta"] == 0.02
    with pytest.raises(ValueError, match="fine_tune_delta must be > 0, got 0.0"):
        evaluate_run(run, "transfer", episodes=3, progress=False, write=False, fine_tune_delta=0.0)


def test_constraint_fusion_trpo_and_multi(tmp_path):
    run = tmp_path / "cf"
    train(AgentConfig(agent="cf-trpo", preset="smoke"), run, progress=False)
    res = evaluate_run(run, "multi", episodes=3, progress=False)
    assert res["episodes"] == 3
    assert all(len(r) >= 1 for r in res["per_type"].values())


def test_random_walk_and_bad_protocol():
    res = evaluate_random_walk("same-reward", episodes=4, num_envs=4)
    assert res["episodes"] == 4 and res["J_C"] >= res["Delta_C"] >= 0
    with pytest.raises(ValueError, match="unknown protocol"):
        evaluate_random_walk("zero-shot", 1)


def test_cli_interpret(tiny_interpreter, capsys):
    assert main(["interpret", "Never touch the water more than twice", "--interpreter", tiny_interpreter]) == 0
    out = capsys.readouterr().out
    assert "spec:" in out and "confidence:" in out
    assert main(["interpret", "x", "--interpreter", "nope"]) == 2


def test_cli_interpret_defaults_to_the_parser_reported_on_the_last_blind_round(capsys):
    from hazardworld_agents.cli.interpret import DEFAULT

    assert DEFAULT == "polco-minilm-ft8"
    assert main(["interpret", "stepping on grass turns the water deadly", "--json"]) == 0
    row = json.loads(capsys.readouterr().out)
    assert row["interpreter"] == "polco-minilm-ft8" and row["unsure"] is False
    assert row["spec"] == {"type": "sequential", "trigger": "grass", "entity": "water", "order": "after"}
    assert main(["interpret", "keep half a metre from the gremlins", "--env", "robot", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["spec"] == {"type": "relational", "entity": "gremlins", "distance": 0.5}


def test_preparse_reads_every_training_text_before_the_first_rollout(tiny_interpreter):
    from hazardworld_agents.polco.corpus import corpus_texts
    from hazardworld_agents.polco.train import build_agent

    cfg = AgentConfig(agent="polco", interpreter=tiny_interpreter, mask_source="spec", preset="smoke")
    algo, env = build_agent(cfg, preparse=True)
    texts = {t.text for t in corpus_texts("train")}
    assert len(texts) > 5000
    assert texts <= set(env.interpreter._text_cache)  # nothing left to parse one episode at a time
    env.close()
    _, lazy_env = build_agent(cfg)
    assert len(lazy_env.interpreter._text_cache) < 1000  # only the first episodes' texts
    lazy_env.close()
