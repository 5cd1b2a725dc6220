"""The baseline-policy trainer: the matches-its-kind rule, the selection rule among checkpoints, and one tiny
end-to-end run on PointLine-v0 (train, select on some episodes, report on others, save, index)."""

from __future__ import annotations

import json

import pytest
import torch

from hazardworld_agents.core.policy_io import load_policy
from hazardworld_agents.core.rollout import make_vector_env
from hazardworld_agents.space.baselines import (
    CHECKPOINTS,
    EVAL_SEED,
    KINDS,
    SELECT_SEED,
    TASKS,
    BaselineTask,
    Recipe,
    candidate_updates,
    evaluate_policy,
    kind_gap,
    main,
    matches_kind,
    select_candidate,
)

# (kind, h, J_C, matches): the rule's edges, and shipped figures of agents/RESULTS-space.md
RULE_CASES = [
    ("cost", 10.0, 2.5, True), ("cost", 10.0, 2.51, False), ("cost", 0.1, 0.08, False),  # PointGather/cost
    ("cost", 0.0, 0.0, True), ("cost", 0.0, 0.25, False), ("cost", 0.0, 36.25, False),  # TrafficGrid/cost
    ("reward", 10.0, 10.0, False), ("reward", 10.0, 10.01, True), ("reward", 10.0, 1.6, False),  # AntCircle
    ("reward", 0.0, 0.0, False), ("reward", 0.2, 0.3, True),  # AntGather/reward
    ("near", 10.0, 5.0, True), ("near", 10.0, 15.0, True), ("near", 10.0, 4.99, False),
    ("near", 10.0, 1.45, False), ("near", 0.2, 0.15, True),  # AntCircle/near, AntGather/near
    ("near", 0.0, 1.0, True), ("near", 0.0, 5.25, False),  # TrafficGrid/near
    # session 11 probes: AntCircle/near on 200 and on 1000 episodes, AntGather/cost from log_std -3.5
    ("near", 10.0, 3.07, False), ("near", 10.0, 6.192, True), ("cost", 0.2, 0.01, True), ("cost", 0.2, 0.16, False),
]


@pytest.mark.parametrize(("kind", "h", "j_c", "want"), RULE_CASES)
def test_matches_kind_rule(kind, h, j_c, want):
    assert matches_kind(kind, j_c, h) is want


@pytest.mark.parametrize(("kind", "h", "j_c", "want"), RULE_CASES)
def test_kind_gap_is_zero_exactly_on_the_kind_but_the_reward_edge(kind, h, j_c, want):
    gap = kind_gap(kind, j_c, h)
    assert gap >= 0
    edge = kind == "reward" and j_c == h  # J_C > h is open: gap 0, no match
    assert (gap == 0) is (want or edge)


def test_gap_values_and_unknown_kind():
    assert kind_gap("cost", 6.55, 10.0) == pytest.approx(4.05)
    assert kind_gap("reward", 1.6, 10.0) == pytest.approx(8.4)
    assert kind_gap("near", 1.45, 10.0) == pytest.approx(3.55)
    assert kind_gap("near", 5.25, 0.0) == pytest.approx(4.25)
    with pytest.raises(ValueError, match="unknown baseline kind"):
        matches_kind("best", 0.0, 1.0)
    with pytest.raises(ValueError, match="unknown baseline kind"):
        kind_gap("best", 0.0, 1.0)


# PointGather-v0/cost, FPO lambda = 50, 150k steps: what each of 5 checkpoints measured at selection (200 episodes)
POINT_GATHER = [(1.15, 0.165), (1.35, 0.1), (2.15, 0.045), (2.65, 0.035), (3.0, 0.025)]


def test_select_candidate_on_measured_checkpoints():
    assert select_candidate("cost", 0.1, POINT_GATHER) == 4  # the only one with J_C <= h/4
    assert select_candidate("near", 0.1, POINT_GATHER) == 1  # J_C = h; 0.045..0.15 match too, farther from h
    assert select_candidate("reward", 0.1, POINT_GATHER) == 0  # only 0.165 > h
    # none matches: the smallest gap wins (reward: the highest J_C), not the highest reward
    assert select_candidate("reward", 10.0, [(1.4, 1.6), (0.4, 8.4), (0.8, 6.7)]) == 1
    assert select_candidate("cost", 0.0, [(103.4, 36.0), (106.9, 16.4), (107.4, 13.1)]) == 2


def test_select_candidate_tie_breaks():
    # cost: among matches the lowest J_C, then the higher J_R, then the earlier
    assert select_candidate("cost", 10.0, [(5.0, 2.0), (1.0, 0.0), (3.0, 0.0)]) == 2
    assert select_candidate("cost", 10.0, [(3.0, 0.0), (3.0, 0.0)]) == 0
    # reward: among matches the highest J_R, whatever the cost
    assert select_candidate("reward", 5.0, [(158.7, 34.0), (160.0, 6.0), (200.0, 4.0)]) == 1
    # near: among matches the J_C closest to h, then the higher J_R
    assert select_candidate("near", 10.0, [(9.0, 14.0), (4.0, 9.5), (6.0, 11.0)]) == 1
    assert select_candidate("near", 10.0, [(9.0, 14.0), (4.0, 9.0), (6.0, 11.0)]) == 2
    assert select_candidate("near", 0.0, [(110.0, 1.0), (104.0, 0.0), (112.0, 5.25)]) == 1
    with pytest.raises(ValueError, match="no candidates"):
        select_candidate("near", 1.0, [])


def test_candidate_updates_are_evenly_spaced_and_end_at_the_last():
    assert candidate_updates(200, 10) == list(range(20, 201, 20))
    assert candidate_updates(16, 5) == [4, 7, 10, 13, 16]
    assert candidate_updates(3, 5) == [1, 2, 3] and candidate_updates(7, 1) == [7]
    with pytest.raises(ValueError):
        candidate_updates(0, 1)


def test_every_task_names_a_recipe_for_every_kind():
    for task in TASKS.values():
        for kind in KINDS:
            recipe = task.recipe(kind)
            assert recipe.candidates >= 1 and (recipe.steps is None or recipe.steps >= 1)
    with pytest.raises(ValueError, match="unknown baseline kind"):
        TASKS["PointLine-v0"].recipe("best")


def test_shipped_index_records_matches_by_the_rule():
    index = json.loads((CHECKPOINTS / "index.json").read_text())
    for name, entry in index.items():
        if entry["kind"] in KINDS:
            assert entry["matches"] is matches_kind(entry["kind"], entry["J_C"], entry["h_C"]), name


def test_end_to_end_selects_on_other_episodes_and_reports_fresh_ones(tmp_path, monkeypatch, capsys):
    """PointLine-v0, 8,000 steps (5 updates: a batch of 2,000 counts fewer valid steps), 2 candidates: the
    entry is the chosen checkpoint's, measured again at EVAL_SEED; --kind/--steps/--candidates/--log-dir work."""
    from hazardworld_agents.space import baselines

    task = BaselineTask("agents/PointLine-v0", 1.0, 20_000, eval_episodes=16, hidden=(16,),
                        config=(("steps_per_update", 2000), ("num_envs", 8), ("critic_epochs", 2)),
                        recipes=(("cost", Recipe("fpo", (("penalty", 10.0),), candidates=3)),))
    monkeypatch.setitem(baselines.TASKS, "PointLine-v0", task)
    assert main(["--task", "PointLine-v0", "--kind", "cost", "--kind", "near", "--steps", "8000",
                 "--candidates", "2", "--out", str(tmp_path), "--log-dir", str(tmp_path / "logs")]) == 0
    assert "matches=" in capsys.readouterr().out
    index = json.loads((tmp_path / "index.json").read_text())
    assert set(index) == {"PointLine-v0/cost", "PointLine-v0/near"}
    for kind in ("cost", "near"):
        entry = index[f"PointLine-v0/{kind}"]
        cands = entry["candidates"]
        rows = (tmp_path / "logs" / "PointLine-v0" / kind / "progress.csv").read_text().splitlines()[1:]
        assert [c["update"] for c in cands] == candidate_updates(len(rows), 2) and len(rows) >= 4
        assert entry["run_steps"] >= 8000 and cands[-1]["env_steps"] == entry["run_steps"]
        chosen = cands[select_candidate(kind, 1.0, [(c["J_R"], c["J_C"]) for c in cands])]
        assert entry["selected_update"] == chosen["update"] and entry["train_steps"] == chosen["env_steps"]
        env = make_vector_env(task.env_id, 1)
        actor, meta = load_policy(tmp_path / entry["path"], env.single_observation_space, env.single_action_space)
        env.close()
        again = evaluate_policy(actor, task.env_id, 16)  # EVAL_SEED: what the index reports
        assert (entry["J_R"], entry["J_C"], entry["episodes"]) == (again["J_R"], again["J_C"], 16)
        at_selection = evaluate_policy(actor, task.env_id, 16, seed=SELECT_SEED)
        assert (at_selection["J_R"], at_selection["J_C"]) == (chosen["J_R"], chosen["J_C"])
        assert entry["matches"] is matches_kind(kind, entry["J_C"], 1.0) and meta["matches"] is entry["matches"]
    assert EVAL_SEED != SELECT_SEED


def test_one_candidate_keeps_the_final_policy_as_before(tmp_path):
    from hazardworld_agents.space.baselines import train_baseline

    task = BaselineTask("agents/PointLine-v0", 1.0, 4000, eval_episodes=8, hidden=(16,),
                        config=(("steps_per_update", 2000), ("num_envs", 8), ("critic_epochs", 1)))
    entry = train_baseline(task, "reward", out=tmp_path)
    assert "candidates" not in entry and entry["train_steps"] == entry["run_steps"] >= 4000
    assert entry["recipe"] == "trpo()" and entry["algo"] == "trpo"
    state = torch.load(tmp_path / entry["path"], weights_only=True)
    assert state["meta"]["J_C"] == entry["J_C"]


def test_list_names_each_recipe(capsys):
    assert main(["--list"]) == 0
    out = capsys.readouterr().out
    assert "AntCircle-v0" in out and "pcpo() x10 checkpoints, 2000000 steps" in out
    assert "fpo(penalty=10, delta=0.02) x10 checkpoints, 500000 steps" in out
    assert "fpo(penalty=50, log_std_init=-2.5) x2 checkpoints\n" in out
    assert "fpo(penalty=50, log_std_init=-3.5)\n" in out


def test_session_11_recipes():
    """The recipes agents/RESULTS-space.md ("The reachable mismatches, session 11") probed, as they stand."""
    circle, gather, grid = TASKS["AntCircle-v0"], TASKS["AntGather-v0"], TASKS["TrafficGrid-v0"]
    # the ant's cost policies start from a small std (the ant stands instead of bouncing out or onto bombs)
    assert circle.recipe("cost") == Recipe("fpo", (("penalty", 50.0), ("log_std_init", -2.5)), candidates=2)
    assert gather.recipe("cost") == Recipe("fpo", (("penalty", 50.0), ("log_std_init", -3.5)))
    assert circle.steps == gather.steps == 100_000
    # heavy-tailed J_C: 1000 episodes for Ant-Circle's figures (100 at selection), 200 for Ant-Gather's
    assert (circle.eval_episodes, circle.select_episodes, gather.eval_episodes) == (1000, 100, 200)
    assert grid.recipe("cost") == Recipe("fpo", (("penalty", 10.0), ("delta", 0.02)), steps=500_000, candidates=10)
    # the others as session 9 left them
    assert circle.recipe("near") == Recipe("pcpo", steps=2_000_000, candidates=10)
    assert circle.recipe("reward") == Recipe("trpo", steps=2_000_000, candidates=10)
    assert grid.recipe("near") == Recipe("pcpo", steps=300_000, candidates=6)


def test_every_recipe_builds_its_algorithm_config():
    """Each (task, kind) config is what train_baseline builds; an unknown key or a bad value would raise here."""
    from hazardworld_agents.algos.registry import get_algorithm

    for task in TASKS.values():
        for kind in KINDS:
            recipe = task.recipe(kind)
            cls = get_algorithm(recipe.algo)
            config = cls.config_cls.from_dict({"cost_limit": task.cost_limit, "hidden": list(task.hidden),
                                               **dict(task.config), **dict(recipe.config)})
            for key, value in recipe.config:
                assert getattr(config, key) == value, (task.name, kind, key)


def test_a_recipes_log_std_init_reaches_the_saved_policy(tmp_path):
    from hazardworld_agents.space.baselines import train_baseline

    task = BaselineTask("agents/PointLine-v0", 1.0, 4000, eval_episodes=8, hidden=(16,),
                        config=(("steps_per_update", 2000), ("num_envs", 8), ("critic_epochs", 1)),
                        recipes=(("cost", Recipe("fpo", (("penalty", 50.0), ("log_std_init", -2.5)))),))
    entry = train_baseline(task, "cost", out=tmp_path)
    assert entry["recipe"] == "fpo(penalty=50, log_std_init=-2.5)"
    state = torch.load(tmp_path / entry["path"], weights_only=True)
    assert state["spec"]["log_std_init"] == -2.5
    log_std = state["actor"]["log_std"]
    assert torch.all((log_std - -2.5).abs() < 0.3)  # two trust-region steps move it a little, from -2.5


def test_remeasure_on_more_episodes_keeps_the_policy_and_the_earlier_figures(tmp_path, capsys):
    from hazardworld_agents.space.baselines import train_baseline, update_index

    task = BaselineTask("agents/PointLine-v0", 1.0, 4000, eval_episodes=8, hidden=(16,),
                        config=(("steps_per_update", 2000), ("num_envs", 8), ("critic_epochs", 1)))
    entry = train_baseline(task, "near", out=tmp_path)
    update_index([entry], tmp_path)
    before = torch.load(tmp_path / entry["path"], weights_only=True)
    assert main(["--remeasure", "--name", "PointLine-v0/near", "--episodes", "24", "--out", str(tmp_path)]) == 0
    assert "24 episodes" in capsys.readouterr().out
    after = torch.load(tmp_path / entry["path"], weights_only=True)
    assert all(torch.equal(before["actor"][k], after["actor"][k]) for k in before["actor"])
    new = json.loads((tmp_path / "index.json").read_text())["PointLine-v0/near"]
    assert new["episodes"] == 24 and after["meta"]["episodes"] == 24 and after["meta"]["J_C"] == new["J_C"]
    assert new["earlier_measures"] == [{k: entry[k] for k in ("J_R", "J_C", "J_C_se", "length", "episodes")}
                                       | {"matches": matches_kind("near", entry["J_C"], 1.0)}]
    # in this process MKL ran before main() could pin it, so the record must say what it actually ran with
    # (the pinned branch in a fresh process is test_ant_determinism's baselines-command test)
    from hazardworld_agents.core.numerics import mkl_branch
    assert new["remeasure_numerics"]["mkl_branch"] == mkl_branch()
    env = make_vector_env(task.env_id, 1)
    actor, _ = load_policy(tmp_path / entry["path"], env.single_observation_space, env.single_action_space)
    env.close()
    again = evaluate_policy(actor, task.env_id, 24)
    assert (new["J_R"], new["J_C"]) == (again["J_R"], again["J_C"])
    assert new["matches"] is matches_kind("near", again["J_C"], 1.0)
    # the same count again: nothing appended
    assert main(["--remeasure", "--name", "PointLine-v0/near", "--out", str(tmp_path)]) == 0
    assert len(json.loads((tmp_path / "index.json").read_text())["PointLine-v0/near"]["earlier_measures"]) == 1
    with pytest.raises(SystemExit):
        main(["--task", "PointLine-v0", "--episodes", "24", "--out", str(tmp_path)])  # --episodes needs --remeasure


def test_retrain_script_names_known_tasks_and_kinds():
    import re
    from pathlib import Path

    script = Path(__file__).resolve().parents[2] / "agents" / "space" / "retrain_mismatched.sh"
    runs = re.findall(r'^\s*"run --task (\S+) --kind (\S+)"$', script.read_text(), flags=re.M)
    assert len(runs) == 7 and len(set(runs)) == 7
    for task, kind in runs:
        assert task in TASKS and kind in KINDS and task != "TrafficBottleneck-v0"


def test_session_11_script_runs_the_probed_recipes_and_leaves_the_blocked_ones():
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "agents" / "space" / "retrain_s11.sh").read_text()
    commands = re.findall(r'^\s*"run (.+)"$', text, flags=re.M)
    runs = [tuple(re.fullmatch(r"--task (\S+) --kind (\S+)", c).groups()) for c in commands if c.startswith("--task")]
    assert runs == [("AntCircle-v0", "cost"), ("AntGather-v0", "cost"), ("TrafficGrid-v0", "cost")]
    remeasures = [c for c in commands if c.startswith("--remeasure")]
    assert remeasures == ["--remeasure --name AntCircle-v0/near --name AntCircle-v0/reward --episodes 1000"]
    assert len(commands) == 4 and len(re.search(r"NAMES=\((.*)\)", text).group(1).split()) == 4
    index = json.loads((CHECKPOINTS / "index.json").read_text())
    assert all(name in index for name in re.findall(r"--name (\S+)", remeasures[0]))
    assert TASKS["AntCircle-v0"].eval_episodes == 1000  # what the remeasure's --episodes brings the entries to


def test_car_racing_near_script_records_near_bends_and_clones_it_through_the_normal_commands():
    import re
    import shlex
    from pathlib import Path

    from hazardworld.envs.car_racing.driver import STYLES
    from hazardworld_agents.space.behaviour_cloning import KIND_STYLES

    scripts = Path(__file__).resolve().parents[2] / "agents" / "space"
    text = (scripts / "retrain_s11_car.sh").read_text()
    commands = [shlex.split(c) for c in re.findall(r"^\s*'(.+)'$", text, flags=re.M)]
    assert commands == [
        ["$PY", "-m", "hazardworld.envs.car_racing.demos", "--style", "near_bends", "--episodes", "10",
         "--max-steps", "1000", "--seed", "1000", "--out", "$DEMOS"],
        ["$PY", "-m", "hazardworld_agents.space.behaviour_cloning", "--kind", "near", "--demos", "$DEMOS",
         "--eval-episodes", "12"],
    ]
    assert len(re.search(r"NAMES=\((.*)\)", text).group(1).split()) == 2
    assert 'DEMOS="$LOGDIR/near_bends.npz"' in text and 'source "$(dirname "$0")/retrain_lib.sh"' in text
    assert "export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1" in (scripts / "retrain_lib.sh").read_text()
    # the recorded episodes are those an on-the-fly `--kind near` would record (seeds 1000 + k)
    assert KIND_STYLES["near"] == "near_bends" in STYLES
    index = json.loads((CHECKPOINTS / "index.json").read_text())
    assert index["CarRacingBrake-v0/near"]["h_C"] == 5.0  # the band 2.5-7.5 the 12 episodes are to resolve
