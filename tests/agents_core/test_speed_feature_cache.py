"""FeatureCache's prepared inputs and its one-shot reuse of a full-batch pass (issue 13) change no value."""

from __future__ import annotations

import numpy as np
import torch
from gymnasium import spaces

from hazardworld_agents.core.optim import flat_params, set_flat_params
from hazardworld_agents.core.policies import FeatureCache
from hazardworld_agents.polco.policy import PolcoEncoder
from hazardworld_agents.polco.wrapper import H_MAX, K_MAX

SPACE = spaces.Dict({
    "image": spaces.Box(0, 12, (7, 7, 3), np.int64),
    "mask_c": spaces.Box(0.0, 3.0, (7, 7), np.float32),
    "mask_b": spaces.Box(-np.inf, np.inf, (7, 7), np.float32),
    "h_c": spaces.Box(-1, H_MAX, (K_MAX,), np.int64),
})


def batch(n: int, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {
        "image": rng.integers(0, 13, size=(n, 7, 7, 3)),
        "mask_c": rng.integers(0, 3, size=(n, 7, 7)).astype(np.float32),
        "mask_b": rng.normal(size=(n, 7, 7)).astype(np.float32),
        "h_c": rng.integers(-1, H_MAX + 1, size=(n, K_MAX)),
    }


def test_prepared_inputs_give_the_encoders_own_output():
    torch.manual_seed(0)
    for flags in ({}, {"use_mask": False}, {"use_budget": False, "use_h": False}):
        enc = PolcoEncoder(SPACE, **flags)
        obs = batch(40)
        cache = FeatureCache(enc, obs)
        assert cache.prepared is not None
        assert torch.equal(cache(), enc(obs))
        idx = np.random.default_rng(1).permutation(40)[:13]
        assert torch.equal(cache(idx), enc({k: v[idx] for k, v in obs.items()}))
        strided = np.arange(0, 40, 5)
        assert torch.equal(cache(strided), enc({k: v[strided] for k, v in obs.items()}))


def test_remembered_pass_is_reused_once_and_only_at_unchanged_parameters():
    torch.manual_seed(0)
    enc = PolcoEncoder(SPACE)
    cache = FeatureCache(enc, batch(16)).remember()
    first = cache()
    assert cache() is first  # the one reuse
    third = cache()
    assert third is not first and torch.equal(third, first)
    cache = FeatureCache(enc, batch(16)).remember()
    first = cache()
    params = [p for p in enc.parameters() if p.requires_grad]
    set_flat_params(params, flat_params(params) * 1.01)
    assert not torch.equal(cache(), first)  # parameters moved: recomputed
    plain = FeatureCache(enc, batch(16))
    assert plain() is not plain()  # no remember(): every call recomputes
