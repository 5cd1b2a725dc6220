"""POLCO's policy input network: observation + M_C + M_B -> CNN, concatenated with an embedding of int(h_C).

It is an observation encoder in the sense of :mod:`hazardworld_agents.core.encoders` (a module with
``out_dim``), so the shared categorical actor and critics put the MLP and the 4-way
categorical on top, and every safe-RL optimizer of :mod:`hazardworld_agents.algos` can train it.
The ``use_*`` switches zero an input for the ablations (without M_C, M_B or h_C).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from torch import nn

from hazardworld_agents.core.conv_grad import conv2d
from hazardworld_agents.polco.wrapper import H_MAX

NUM_OBJECTS = 13  # minigrid's 0..10 plus water (11) and grass (12)


def object_index(image: Any) -> torch.Tensor:
    """(B, 7, 7, 3) minigrid images -> (B, 7, 7) long object indices, checked against 0..12."""
    obj = torch.as_tensor(np.asarray(image))[..., 0].long()
    if obj.numel():
        lo, hi = torch.aminmax(obj)
        if int(lo) < 0 or int(hi) >= NUM_OBJECTS:
            raise ValueError(f"object index out of range; valid: 0..{NUM_OBJECTS - 1}")
    return obj


def image_onehot(image: Any) -> torch.Tensor:
    """(B, 7, 7, 3) minigrid images -> (B, 13, 7, 7) one-hot of the object channel."""
    return observation_planes(image)


def observation_planes(image: Any, *binary: Any) -> torch.Tensor:
    """(B, 7, 7, 3) images and (B, 7, 7) 0/1 masks -> (B, 13 + len(binary), 7, 7) float: the object one-hot,
    then one plane per mask (a mask given as None stays zero).

    Built as (B, 7, 7, C) and returned as a permuted view, i.e. channels-last in memory: oneDNN's convolutions
    are faster on that layout (about 1.6x in the backward pass at these sizes), and no one-hot is copied.
    """
    obj = object_index(image)
    x = torch.zeros(*obj.shape, NUM_OBJECTS + len(binary))
    x.scatter_(-1, obj[..., None], 1.0)
    for i, m in enumerate(binary):
        if m is not None:
            x[..., NUM_OBJECTS + i] = torch.as_tensor(np.asarray(m))
    return x.permute(0, 3, 1, 2)


class ObsCNN(nn.Module):
    """(B, C, 7, 7) -> (B, out_dim): two 3x3 convolutions and a linear layer.

    `net` is the plain definition (and the checkpoints' parameter names); `forward` computes the same
    function in the channels-last layout, where oneDNN's CPU convolutions are faster, with derivatives
    that stay on oneDNN's plain kernels (issue 13).
    """

    def __init__(self, in_channels: int, channels: int = 16, out_dim: int = 64) -> None:
        super().__init__()
        self.net = nn.Sequential(
            nn.Conv2d(in_channels, channels, 3, padding=1),
            nn.ReLU(),
            nn.Conv2d(channels, channels, 3, padding=1),
            nn.ReLU(),
            nn.Flatten(),
            nn.Linear(channels * 49, out_dim),
            nn.ReLU(),
        )
        self.out_dim = out_dim

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        conv1, _, conv2, _, _, linear, _ = self.net
        x = x.contiguous(memory_format=torch.channels_last)  # a no-op for observation_planes' output
        # conv_grad's convolution: the same values, a faster second derivative (the FVPs)
        h = torch.relu(conv2d(x, conv1.weight, conv1.bias, conv1.padding[0]))
        h = torch.relu(conv2d(h, conv2.weight, conv2.bias, conv2.padding[0]))
        # Flatten in (y, x, channel) order, a view of the channels-last activations, with the linear
        # layer's columns permuted to match (its weight is stored in Flatten's (channel, y, x) order).
        b, c, hh, ww = h.shape
        w = linear.weight.view(-1, c, hh, ww).permute(0, 2, 3, 1).reshape(linear.out_features, -1)
        return torch.relu(nn.functional.linear(h.permute(0, 2, 3, 1).reshape(b, -1), w, linear.bias))


class PolcoEncoder(nn.Module):
    def __init__(
        self,
        space: spaces.Dict,
        channels: int = 16,
        feat_dim: int = 64,
        h_dim: int = 8,
        use_mask: bool = True,
        use_budget: bool = True,
        use_h: bool = True,
    ) -> None:
        super().__init__()
        missing = [k for k in ("image", "mask_c", "mask_b", "h_c") if k not in getattr(space, "spaces", {})]
        if missing:
            raise ValueError(f"PolcoEncoder needs the PolcoObservation keys; missing {missing}")
        self.use_mask, self.use_budget, self.use_h = use_mask, use_budget, use_h
        self.cnn = ObsCNN(NUM_OBJECTS + 2, channels, feat_dim)
        self.h_embed = nn.Embedding(H_MAX + 2, h_dim)  # index 0: empty slot, h + 1 otherwise
        self.out_dim = feat_dim + h_dim

    def forward(self, obs: Mapping[str, Any]) -> torch.Tensor:
        return self.from_prepared(self.prepare(obs))

    def prepare(self, obs: Mapping[str, Any]) -> dict[str, torch.Tensor]:
        """The parameter-free input stage: (B, 7, 7, C) planes (channels-last storage) and (B, K) h_C indices.

        Row-gathering these reuses one batch's planes across minibatches (`core.policies.FeatureCache`)."""
        mask_c = obs["mask_c"] if self.use_mask else None  # None: the plane stays zero (the ablations)
        mask_b = obs["mask_b"] if self.use_budget else None
        planes = observation_planes(obs["image"], mask_c, mask_b).permute(0, 2, 3, 1)  # the (B, 7, 7, C) storage
        return {"planes": planes, "h": torch.as_tensor(np.asarray(obs["h_c"])).long()}

    def from_prepared(self, prepared: Mapping[str, torch.Tensor]) -> torch.Tensor:
        feat = self.cnn(prepared["planes"].permute(0, 3, 1, 2))
        h = prepared["h"]
        emb = (self.h_embed(h + 1) * (h >= 0)[..., None]).sum(1)  # constraints' embeddings added
        if not self.use_h:
            emb = torch.zeros_like(emb)
        return torch.cat([feat, emb], dim=1)
