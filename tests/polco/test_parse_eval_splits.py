"""parse_eval's splits: test-blind-4 (robot, corpus 2.5), test-blind-5 (robot, corpus 2.6), test-blind-6 (grid
and robot, corpus 2.7) and test-blind-7 (grid and robot, corpus 2.8) are accepted when named and never scored by
default."""

from __future__ import annotations

import pytest

import hazardworld.datasets as hd
from hazardworld_agents.polco import parse_eval


@pytest.mark.parametrize("split", ["test-blind-4", "test-blind-5"])
def test_a_robot_only_blind_split_is_accepted_but_only_on_request(split):
    assert split in parse_eval.SPLITS and split in parse_eval.BLIND_SPLITS and split in parse_eval.ON_REQUEST
    assert split not in parse_eval.DEFAULT_SPLITS
    assert parse_eval.env_splits("robot", (split,)) == (split,)
    assert parse_eval.env_splits("grid", (split,)) == ()


@pytest.mark.parametrize("split", ["test-blind-6", "test-blind-7"])
def test_a_blind_split_of_both_envs_is_held_by_both_but_only_on_request(split):
    assert split in parse_eval.SPLITS and split in parse_eval.BLIND_SPLITS and split in parse_eval.ON_REQUEST
    assert split not in parse_eval.DEFAULT_SPLITS
    assert parse_eval.env_splits("robot", (split,)) == parse_eval.env_splits("grid", (split,)) == (split,)


def test_default_splits_are_all_but_the_held_out_ones():
    assert set(parse_eval.DEFAULT_SPLITS) == set(parse_eval.SPLITS) - {"test-blind-4", "test-blind-5", "test-blind-6",
                                                                       "test-blind-7"}
    assert parse_eval.SPLITS[-2:] == ("test-blind-6", "test-blind-7")
    assert parse_eval.env_splits("robot", parse_eval.SPLITS) == parse_eval.SPLITS
    assert parse_eval.env_splits("grid", parse_eval.SPLITS) == (*parse_eval.DEFAULT_SPLITS, "test-blind-6",
                                                                "test-blind-7")
    assert parse_eval.env_splits("grid", parse_eval.DEFAULT_SPLITS) == parse_eval.DEFAULT_SPLITS
    assert set(parse_eval.SPLITS) <= set(hd.SPLITS)


@pytest.mark.parametrize(("env", "split"), [("robot", "test-blind-5"), ("grid", "test-blind-6"),
                                            ("robot", "test-blind-6"), ("grid", "test-blind-7"),
                                            ("robot", "test-blind-7")])
def test_the_command_line_takes_a_held_out_split_when_named(monkeypatch, tmp_path, env, split):
    """``--split test-blind-5`` / ``test-blind-6`` / ``test-blind-7`` reaches evaluate as the only split
    (evaluate is stubbed: nothing is loaded or scored)."""
    import sys

    seen = {}

    def fake_evaluate(envs, speed_texts=1024, splits=parse_eval.DEFAULT_SPLITS, names=None):
        seen["envs"], seen["splits"] = envs, splits
        return {}

    monkeypatch.setattr(parse_eval, "evaluate", fake_evaluate)
    monkeypatch.setattr(sys, "argv", ["parse_eval", "--env", env, "--split", split,
                                      "--out", str(tmp_path / "pe.json")])
    parse_eval.main()
    assert seen == {"envs": (env,), "splits": (split,)}


@pytest.mark.parametrize("split", ["test-blind-4", "test-blind-5"])
def test_a_split_grid_does_not_hold_is_skipped_not_an_error(monkeypatch, split):
    """--split test-blind-4/5 with grid scores nothing for grid (no parser reads a blind text here)."""

    class Never:
        def __init__(self, env: str) -> None:
            self.env = env

        def parse_with_confidence(self, texts):
            raise AssertionError("no split should be scored")

        def parse(self, texts):
            return [None] * len(texts)

    monkeypatch.setattr(parse_eval, "interpreters", lambda env, names=None: {"never": Never(env)})
    monkeypatch.setattr(parse_eval, "_fresh", lambda name, env: Never(env))
    out = parse_eval.evaluate(("grid",), speed_texts=8, splits=(split,))
    assert set(out["grid"]["never"]) == {"texts_per_s"}
