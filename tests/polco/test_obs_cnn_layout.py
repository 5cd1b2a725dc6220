"""The channels-last ObsCNN / observation planes compute exactly the plain NCHW network (issue 13's speed-up)."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from gymnasium import spaces
from torch import nn

from hazardworld_agents.polco.policy import NUM_OBJECTS, ObsCNN, PolcoEncoder, image_onehot, observation_planes


def random_obs(rng: np.random.Generator, b: int) -> dict[str, np.ndarray]:
    image = rng.integers(0, NUM_OBJECTS, size=(b, 7, 7, 3)).astype(np.uint8)
    return {
        "image": image,
        "mask_c": rng.integers(0, 2, size=(b, 7, 7)).astype(np.uint8),
        "mask_b": rng.integers(0, 2, size=(b, 7, 7)).astype(np.uint8),
        "h_c": rng.integers(-1, 5, size=(b, 3)),
    }


def legacy_planes(obs: dict[str, np.ndarray], use_mask: bool = True, use_budget: bool = True) -> torch.Tensor:
    """The encoder's input as first written: a contiguous NCHW one-hot concatenated with the mask planes."""
    obj = torch.as_tensor(obs["image"])[..., 0].long()
    img = nn.functional.one_hot(obj, NUM_OBJECTS).permute(0, 3, 1, 2).float()
    mc = torch.as_tensor(obs["mask_c"], dtype=torch.float32)[:, None] * use_mask
    mb = torch.as_tensor(obs["mask_b"], dtype=torch.float32)[:, None] * use_budget
    return torch.cat([img, mc, mb], dim=1).contiguous()


def assert_close_to_scale(a: torch.Tensor, b: torch.Tensor, tol: float = 1e-5) -> None:
    """Equal up to float32 summation order (which oneDNN picks by layout and thread count): activations and
    gradients summed over a batch reach a few hundred, so compare to the largest entry, not to 1e-5 absolute."""
    torch.testing.assert_close(a, b, rtol=0, atol=tol * float(b.detach().abs().max()))


def randomize(module: nn.Module, seed: int) -> None:
    gen = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for p in module.parameters():
            p.copy_(torch.randn(p.shape, generator=gen) * 0.3)


def test_planes_are_the_onehot_and_masks_in_channels_last_memory():
    obs = random_obs(np.random.default_rng(0), 5)
    x = observation_planes(obs["image"], obs["mask_c"], obs["mask_b"])
    assert x.shape == (5, NUM_OBJECTS + 2, 7, 7) and x.dtype == torch.float32
    assert x.is_contiguous(memory_format=torch.channels_last)
    assert torch.equal(x, legacy_planes(obs))
    assert torch.equal(observation_planes(obs["image"], None, obs["mask_b"]), legacy_planes(obs, use_mask=False))
    assert torch.equal(image_onehot(obs["image"]), legacy_planes(obs)[:, :NUM_OBJECTS])


def test_planes_reject_unknown_objects():
    image = np.zeros((2, 7, 7, 3), dtype=np.int64)
    image[1, 3, 3, 0] = NUM_OBJECTS
    with pytest.raises(ValueError, match="out of range"):
        observation_planes(image)
    image[1, 3, 3, 0] = -1
    with pytest.raises(ValueError, match="out of range"):
        observation_planes(image)


@pytest.mark.parametrize("channels", [NUM_OBJECTS, NUM_OBJECTS + 2])
def test_forward_and_weight_gradients_match_the_plain_network(channels):
    torch.manual_seed(0)
    cnn = ObsCNN(channels)
    randomize(cnn, 1)
    obs = random_obs(np.random.default_rng(1), 64)
    x = legacy_planes(obs)[:, :channels]
    ref, fast = cnn.net(x), cnn(x.contiguous(memory_format=torch.channels_last))
    assert_close_to_scale(fast, ref)
    assert_close_to_scale(cnn(x), ref)  # NCHW input is accepted too
    weights = torch.randn(ref.shape, generator=torch.Generator().manual_seed(2))
    g_ref = torch.autograd.grad((ref * weights).sum(), list(cnn.parameters()))
    g_fast = torch.autograd.grad((fast * weights).sum(), list(cnn.parameters()))
    for a, b in zip(g_fast, g_ref, strict=True):
        assert_close_to_scale(a, b)


def test_hessian_vector_products_match_the_plain_network():
    """The Fisher-vector products of the natural-gradient methods differentiate the network twice.

    In float64, where summation order does not show: the layouts must agree to rounding."""
    cnn = ObsCNN(NUM_OBJECTS + 2).double()
    randomize(cnn, 3)
    x = legacy_planes(random_obs(np.random.default_rng(3), 32)).double()
    params = list(cnn.parameters())
    v = [torch.randn(p.shape, generator=torch.Generator().manual_seed(4), dtype=torch.float64) for p in params]

    def hvp(forward) -> list[torch.Tensor]:
        g = torch.autograd.grad(forward(x).tanh().pow(2).mean(), params, create_graph=True)
        return list(torch.autograd.grad(sum((gi * vi).sum() for gi, vi in zip(g, v, strict=True)), params))

    for a, b in zip(hvp(cnn), hvp(cnn.net), strict=True):
        torch.testing.assert_close(a, b, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize(("use_mask", "use_budget"), [(True, True), (False, True), (False, False)])
def test_encoder_matches_the_plain_network_and_keeps_its_parameter_names(use_mask, use_budget):
    space = spaces.Dict(
        {
            "image": spaces.Box(0, 255, (7, 7, 3), np.uint8),
            "mask_c": spaces.Box(0, 1, (7, 7), np.uint8),
            "mask_b": spaces.Box(0, 1, (7, 7), np.uint8),
            "h_c": spaces.Box(-1, 10, (3,), np.int64),
        }
    )
    enc = PolcoEncoder(space, use_mask=use_mask, use_budget=use_budget)
    randomize(enc, 5)
    assert [k for k in enc.state_dict() if k.startswith("cnn.")] == [
        "cnn.net.0.weight",
        "cnn.net.0.bias",
        "cnn.net.2.weight",
        "cnn.net.2.bias",
        "cnn.net.5.weight",
        "cnn.net.5.bias",
    ]
    obs = random_obs(np.random.default_rng(6), 16)
    feat = enc(obs)[:, : enc.cnn.out_dim]
    assert_close_to_scale(feat, enc.cnn.net(legacy_planes(obs, use_mask, use_budget)))


def test_constraint_fusion_cnn_matches_the_plain_network():
    from hazardworld_agents.baselines.constraint_fusion import ConstraintFusionEncoder

    space = spaces.Dict({"image": spaces.Box(0, 255, (7, 7, 3), np.uint8), "mission": spaces.Text(200)})
    enc = ConstraintFusionEncoder(space, vocab=("avoid", "lava", "water"))
    randomize(enc, 7)
    obs = random_obs(np.random.default_rng(8), 16)
    obs["mission"] = np.array(["avoid lava"] * 8 + ["avoid water"] * 8, dtype=object)
    feat = enc(obs)[:, : enc.cnn.out_dim]
    assert_close_to_scale(feat, enc.cnn.net(legacy_planes(obs)[:, :NUM_OBJECTS].contiguous()))
