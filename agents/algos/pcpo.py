"""PCPO (Yang et al. 2020): the TRPO reward step, then a projection onto the linearised constraint set, with
the KL projection (L = H) or the L2 projection (L = I). Closed form, no line search.

The projection's length grows with the violation b, so a policy far outside the constraint set (Car Racing's
first policies brake 250 times an episode against h = 5) takes steps of KL 60 to 9,000 nats, where the
linearisation means nothing. `max_step_kl` (0: off, the closed form as published) bounds the step: it is
scaled so that its quadratic KL 1/2 d'Hd is at most max_step_kl, then backtracked until the measured KL is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from hazardworld_agents.algos.config import _nonneg
from hazardworld_agents.algos.cpo import CPO, CPOConfig
from hazardworld_agents.algos.natural_pg import StepContext
from hazardworld_agents.algos.registry import register
from hazardworld_agents.core.optim import make_fvp
from hazardworld_agents.core.steps import project_onto_halfspace, trust_region_step

PROJECTIONS = ("kl", "l2")


@dataclass(frozen=True)
class PCPOConfig(CPOConfig):
    projection: str = "kl"  # "kl": L = H (the Fisher), "l2": L = I
    reuse_fisher: bool = True  # KL projection: use the reward step's Fisher (at theta_k), else recompute it
    max_step_kl: float = 0.0  # bound on the whole step's KL (nats); 0: no bound (the published closed form)

    def _validate(self) -> None:
        super()._validate()
        _nonneg(self, "max_step_kl")
        if self.projection not in PROJECTIONS:
            raise ValueError(f"unknown projection {self.projection!r}; valid: {', '.join(PROJECTIONS)}")


@dataclass(frozen=True)
class PCPOL2Config(PCPOConfig):
    projection: str = "l2"


@register("pcpo")
class PCPO(CPO):
    """Projection-based CPO: reward step, then projection onto the constraint set (KL projection)."""

    config_cls: type[PCPOConfig] = PCPOConfig
    config: PCPOConfig

    def _step_direction(self, ctx: StepContext) -> tuple[torch.Tensor, dict[str, float]]:
        a, b = self.linearised_constraint(ctx)
        d_r = trust_region_step(ctx.g, ctx.hinv_g, self.config.delta)
        info: dict[str, float] = {}
        if self.config.projection == "l2":
            linv_a = a
        elif self.config.reuse_fisher:
            linv_a, info["cg_residual_c"] = self._cg(ctx.fvp, a)
        else:  # the Fisher at the intermediate policy theta_k + d_r
            self.set_actor_flat(ctx.theta + d_r)
            dist = self.actor.dist_from_features(ctx.features())
            fvp = make_fvp(self.actor.kl(self.actor.detach_dist(dist), dist).mean(), ctx.params, self.config.damping)
            linv_a, info["cg_residual_c"] = self._cg(fvp, a)
            self.set_actor_flat(ctx.theta)
        step = project_onto_halfspace(d_r, a, b, linv_a)
        info["projected"] = float(not torch.equal(step, d_r))
        return step, info

    def _apply_step(self, ctx: StepContext, step: torch.Tensor) -> dict[str, float]:
        cap = self.config.max_step_kl
        if cap <= 0:
            self.set_actor_flat(ctx.theta + step)
            return {"step_fraction": 1.0}
        scale = kl_bounded_scale(step, ctx.fvp(step), cap)
        info = self._line_search(ctx, scale * step, lambda e: e["kl"] <= cap)
        info["step_fraction"] *= scale
        return info


def kl_bounded_scale(step: torch.Tensor, h_step: torch.Tensor, cap: float) -> float:
    """The largest s <= 1 with 1/2 (s d)'H(s d) <= cap, from d and Hd."""
    quad = 0.5 * float(step @ h_step)
    return 1.0 if quad <= cap else math.sqrt(cap / quad)


@register("pcpo_l2")
class PCPOL2(PCPO):
    """PCPO with the L2 projection by default."""

    config_cls = PCPOL2Config
