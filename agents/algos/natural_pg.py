"""Natural policy gradient: the Fisher-vector product and conjugate gradient every second-order method shares.

`_update_actor` builds the surrogate, its gradient g and the FVP once, solves H x = g, then hands a
`StepContext` to two hooks: `_step_direction` (what step) and `_apply_step` (how to take it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch.distributions import Distribution

from hazardworld_agents.algos.config import NaturalPGConfig
from hazardworld_agents.algos.policy_gradient import Batch, PolicyGradient
from hazardworld_agents.core.buffer import EpisodeStats
from hazardworld_agents.core.optim import conjugate_gradient, flat_grad, make_fvp, trainable
from hazardworld_agents.core.policies import FeatureCache
from hazardworld_agents.core.steps import trust_region_step


@dataclass
class StepContext:
    batch: Batch
    stats: EpisodeStats
    adv: torch.Tensor  # the advantage the actor ascends
    params: list[torch.Tensor]
    theta: torch.Tensor  # flat parameters before the step
    old_dist: Distribution  # detached, at theta
    g: torch.Tensor
    hinv_g: torch.Tensor
    fvp: Any
    surr_r: float  # reward surrogate at theta (= mean advantage)
    features: FeatureCache  # the actor's encoder output on the batch
    cost_adv: torch.Tensor | None = None  # set by constrained subclasses: centred cost advantage,
    b: float = 0.0  # the per-step constraint value,
    case: int = -1  # and CPO's case


class NaturalPG(PolicyGradient):
    config_cls = NaturalPGConfig
    config: NaturalPGConfig

    def _cg(self, fvp, b: torch.Tensor) -> tuple[torch.Tensor, float]:
        return conjugate_gradient(fvp, b, self.config.cg_iters, self.config.cg_tol)

    def _update_actor(self, batch: Batch, stats: EpisodeStats) -> dict[str, float]:
        adv = self._actor_advantage(batch, stats)
        params = trainable(self.actor)
        k = self.config.fvp_subsample
        subsample = k > 1 and len(batch) >= 2 * k
        features = FeatureCache(self.actor.encoder, batch.obs)
        if subsample:
            # the cost gradient at theta (CPO, PCPO) reuses this pass and its retained graph; not when the FVPs
            # differentiate the same graph, which that gradient's backward frees
            features.remember()
        dist = self.actor.dist_from_features(features())
        old = self.actor.detach_dist(dist)
        ratio = torch.exp(self.actor.log_prob(dist, batch.actions) - batch.logp_old)
        surr = (ratio * adv).mean()
        g = flat_grad(surr, params, retain_graph=True)
        if subsample:
            sub = self.actor.dist_from_features(features(np.arange(0, len(batch), k)))
            kl = self.actor.kl(self.actor.detach_dist(sub), sub).mean()
        else:
            kl = self.actor.kl(old, dist).mean()
        fvp = make_fvp(kl, params, self.config.damping)
        hinv_g, residual = self._cg(fvp, g)
        ctx = StepContext(
            batch, stats, adv, params, self.actor_flat(), old, g, hinv_g, fvp, float(surr.detach()), features
        )
        step, info = self._step_direction(ctx)
        info.update(self._apply_step(ctx, step))
        info["cg_residual"] = residual
        info["kl"] = self.evaluate(ctx)["kl"]
        return info

    def _step_direction(self, ctx: StepContext) -> tuple[torch.Tensor, dict[str, float]]:
        return trust_region_step(ctx.g, ctx.hinv_g, self.config.delta), {}

    def _apply_step(self, ctx: StepContext, step: torch.Tensor) -> dict[str, float]:
        self.set_actor_flat(ctx.theta + step)
        return {"step_fraction": 1.0}

    @torch.no_grad()
    def evaluate(self, ctx: StepContext, cost_adv: torch.Tensor | None = None) -> dict[str, float]:
        """Surrogates and mean KL(old || current) at the actor's current parameters."""
        dist = self.actor.dist_from_features(ctx.features())
        ratio = torch.exp(self.actor.log_prob(dist, ctx.batch.actions) - ctx.batch.logp_old)
        out = {"surr_r": float((ratio * ctx.adv).mean()), "kl": float(self.actor.kl(ctx.old_dist, dist).mean())}
        if cost_adv is not None:
            out["surr_c"] = float((ratio * cost_adv).mean())
        return out
