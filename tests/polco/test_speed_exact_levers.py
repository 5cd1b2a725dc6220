"""Issue 13's exact learner levers change no number: one POLCO training iteration with and without them."""

from __future__ import annotations

from contextlib import contextmanager

import pytest
import torch

from hazardworld_agents.core.policies import FeatureCache
from hazardworld_agents.polco.presets import SPEED_OPTIONS, get_preset, speed_option
from hazardworld_agents.polco.train import AgentConfig, build_agent


@contextmanager
def without_levers():
    """FeatureCache encodes every pass from the observations and recomputes the cost gradient's forward."""
    remember = FeatureCache.remember
    cache_init = FeatureCache.__init__

    def plain_init(self, encoder, obs):
        cache_init(self, encoder, obs)
        self.prepared = None

    FeatureCache.__init__ = plain_init
    FeatureCache.remember = lambda self: self
    try:
        yield
    finally:
        FeatureCache.__init__ = cache_init
        FeatureCache.remember = remember


def one_iteration(fvp_subsample: int) -> tuple[dict, dict]:
    preset = get_preset("smoke").with_overrides(steps_per_update=256, critic_epochs=2, critic_batch_size=64,
                                                fvp_subsample=fvp_subsample)
    algo, env = build_agent(AgentConfig(mask_source="oracle", preset="smoke", seed=3), preset=preset)
    row = algo.train_iteration()
    state = algo.state_dict()
    env.close()
    return state, row


@pytest.mark.parametrize("fvp_subsample", [1, 2])
def test_one_iteration_is_identical_with_and_without_the_levers(fvp_subsample):
    fast, row_fast = one_iteration(fvp_subsample)
    with without_levers():
        plain, row_plain = one_iteration(fvp_subsample)
    for part in ("actor", "critic_r", "critic_c"):
        for k, v in fast[part].items():
            assert torch.equal(v, plain[part][k]), (part, k)
    for k in ("kl", "loss_v_r", "loss_v_c", "cg_residual"):
        assert row_fast[k] == row_plain[k], k


def test_speed_options_override_standard_only_in_their_keys():
    base = get_preset("standard").to_dict()
    for name, changes in SPEED_OPTIONS.items():
        p = speed_option(name).to_dict()
        assert p["name"] == f"standard+{name}"
        assert {k for k in base if base[k] != p[k]} == {"name", *(k for k in changes if changes[k] != base[k])}
    with pytest.raises(ValueError, match="valid"):
        speed_option("warp")
