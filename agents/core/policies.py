"""Policies (categorical, diagonal Gaussian) and critics on top of a pluggable encoder."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from gymnasium import spaces
from torch import nn
from torch.distributions import Categorical, Distribution, Normal

from hazardworld_agents.core.encoders import Obs

ACTIVATIONS: dict[str, type[nn.Module]] = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU}


def mlp(
    in_dim: int, hidden: Sequence[int], out_dim: int, activation: str = "tanh", out_gain: float = 1.0
) -> nn.Sequential:
    """Linear layers with `activation` between them; orthogonal init (the output layer scaled by `out_gain`)."""
    if activation not in ACTIVATIONS:
        raise ValueError(f"unknown activation {activation!r}; valid: {', '.join(ACTIVATIONS)}")
    layers: list[nn.Module] = []
    dims = [in_dim, *hidden]
    for i, o in zip(dims[:-1], dims[1:], strict=True):
        layers += [_init(nn.Linear(i, o), np.sqrt(2)), ACTIVATIONS[activation]()]
    layers.append(_init(nn.Linear(dims[-1], out_dim), out_gain))
    return nn.Sequential(*layers)


def _init(layer: nn.Linear, gain: float) -> nn.Linear:
    nn.init.orthogonal_(layer.weight, gain)
    nn.init.zeros_(layer.bias)
    return layer


class Actor(nn.Module):
    """encoder -> MLP -> distribution parameters. Subclasses define the distribution."""

    def __init__(self, encoder: nn.Module) -> None:
        super().__init__()
        self.encoder = encoder

    def dist(self, obs: Obs) -> Distribution:
        return self.dist_from_features(self.encoder(obs))

    def dist_from_features(self, features: torch.Tensor) -> Distribution:
        raise NotImplementedError

    def log_prob(self, dist: Distribution, actions: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError

    def kl(self, old: Distribution, new: Distribution) -> torch.Tensor:
        """Per-sample KL(old || new) (summed over action dimensions)."""
        raise NotImplementedError

    def detach_dist(self, d: Distribution) -> Distribution:
        raise NotImplementedError


class CategoricalActor(Actor):
    def __init__(self, encoder: nn.Module, n: int, hidden: Sequence[int], activation: str = "tanh") -> None:
        super().__init__(encoder)
        self.net = mlp(encoder.out_dim, hidden, n, activation, out_gain=0.01)

    def dist_from_features(self, features: torch.Tensor) -> Categorical:
        return Categorical(logits=self.net(features))

    def log_prob(self, dist: Categorical, actions: torch.Tensor) -> torch.Tensor:
        return dist.log_prob(actions.long())

    def kl(self, old: Categorical, new: Categorical) -> torch.Tensor:
        p = old.probs
        return (p * (old.logits - new.logits)).sum(-1)

    def detach_dist(self, d: Categorical) -> Categorical:
        return Categorical(logits=d.logits.detach())


class GaussianActor(Actor):
    """Diagonal Gaussian with a state-independent log standard deviation (as in TRPO/CPO/PCPO)."""

    def __init__(
        self, encoder: nn.Module, act_dim: int, hidden: Sequence[int], activation: str = "tanh", log_std: float = -0.5
    ) -> None:
        super().__init__(encoder)
        self.net = mlp(encoder.out_dim, hidden, act_dim, activation, out_gain=0.01)
        self.log_std = nn.Parameter(torch.full((act_dim,), float(log_std)))

    def dist_from_features(self, features: torch.Tensor) -> Normal:
        mu = self.net(features)
        return Normal(mu, self.log_std.exp().expand_as(mu))

    def log_prob(self, dist: Normal, actions: torch.Tensor) -> torch.Tensor:
        return dist.log_prob(actions.float()).sum(-1)

    def kl(self, old: Normal, new: Normal) -> torch.Tensor:
        return torch.distributions.kl_divergence(old, new).sum(-1)

    def detach_dist(self, d: Normal) -> Normal:
        return Normal(d.loc.detach(), d.scale.detach())


class Critic(nn.Module):
    """encoder -> MLP -> scalar value (one for reward, one for cost)."""

    def __init__(self, encoder: nn.Module, hidden: Sequence[int], activation: str = "tanh") -> None:
        super().__init__()
        self.encoder = encoder
        self.net = mlp(encoder.out_dim, hidden, 1, activation)

    def forward(self, obs: Obs) -> torch.Tensor:
        return self.net(self.encoder(obs)).squeeze(-1)

    def from_features(self, features: torch.Tensor) -> torch.Tensor:
        return self.net(features).squeeze(-1)


def make_actor(
    action_space: spaces.Space, encoder: nn.Module, hidden: Sequence[int], activation: str, log_std: float
) -> Actor:
    if isinstance(action_space, spaces.Discrete):
        return CategoricalActor(encoder, int(action_space.n), hidden, activation)
    if isinstance(action_space, spaces.Box) and len(action_space.shape) == 1:
        return GaussianActor(encoder, action_space.shape[0], hidden, activation, log_std)
    raise ValueError(f"unsupported action space {action_space}; valid: Discrete, 1-D Box")


def has_parameters(module: nn.Module) -> bool:
    """True when `module` has trainable parameters (then its output cannot be cached across gradient steps)."""
    return any(p.requires_grad for p in module.parameters())


def interchangeable(a: nn.Module, b: nn.Module) -> bool:
    """True when two parameter-free encoders give the same output on any batch: same class, equal state."""
    if a is b:
        return True
    if type(a) is not type(b) or has_parameters(a) or has_parameters(b) or getattr(a, "out_dim", None) != getattr(
        b, "out_dim", None
    ):
        return False
    sa, sb = a.state_dict(), b.state_dict()
    return sa.keys() == sb.keys() and all(torch.equal(sa[k], sb[k]) for k in sa) and vars_equal(a, b)


def vars_equal(a: nn.Module, b: nn.Module) -> bool:
    """Plain (non-tensor, non-module) attributes equal: the encoders' configuration."""
    skip = {"_parameters", "_buffers", "_modules", "training"}
    va = {k: v for k, v in vars(a).items() if k not in skip and not k.startswith("_")}
    vb = {k: v for k, v in vars(b).items() if k not in skip and not k.startswith("_")}
    try:
        return va == vb
    except (RuntimeError, ValueError):  # an attribute without a plain equality (arrays, tensors): not provably equal
        return False


class FeatureCache:
    """Encoder output for a fixed observation batch, computed once when the encoder has no trainable parameters
    (the default encoders), recomputed on every call otherwise (learned encoders, e.g. POLCO's).

    A learned encoder with a ``prepare(obs) -> dict of tensors`` and ``from_prepared(dict)`` pair has its
    parameter-free input stage (POLCO's one-hot planes) built once per batch and gathered per call.
    `remember()` keeps the next full-batch output for one later full-batch call at unchanged parameters (the
    natural-gradient methods' cost gradient at theta): the caller keeps the graph alive until then.
    """

    def __init__(self, encoder: nn.Module, obs: Obs) -> None:
        self.encoder, self.obs = encoder, obs
        self.fixed = None
        self.prepared = None
        self._remember = False
        self._kept: tuple[tuple[int, ...], torch.Tensor] | None = None
        if not has_parameters(encoder):
            with torch.no_grad():
                self.fixed = encoder(obs)
        elif callable(getattr(encoder, "prepare", None)) and callable(getattr(encoder, "from_prepared", None)):
            self.prepared = encoder.prepare(obs)

    def remember(self) -> FeatureCache:
        self._remember = True
        return self

    def _versions(self) -> tuple[int, ...]:
        return tuple(p._version for p in self.encoder.parameters())

    def __call__(self, idx=None) -> torch.Tensor:
        if self.fixed is not None:
            return self.fixed if idx is None else self.fixed[idx]
        if idx is None and self._kept is not None:
            versions, out = self._kept
            self._kept = None  # handed out once: the caller's backward may free its graph
            if versions == self._versions():
                return out
        if self.prepared is not None:
            part = self.prepared if idx is None else {k: v[idx] for k, v in self.prepared.items()}
            out = self.encoder.from_prepared(part)
        else:
            out = self.encoder(self.obs if idx is None else {k: v[idx] for k, v in self.obs.items()})
        if idx is None and self._remember:
            self._remember = False
            self._kept = (self._versions(), out)
        return out
