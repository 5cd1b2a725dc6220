"""Closed-form update directions of TRPO, CPO and PCPO, as pure functions of the linearised problem.

Notation (all in parameter space, relative to the current parameters theta_k):
g = gradient of the reward surrogate, a = gradient of the cost surrogate, b = J_C - h (the constraint value;
b > 0 means the current policy violates the constraint), H = Fisher information (the KL Hessian), delta = the
trust-region radius in KL: 1/2 d' H d <= delta. Callers pass H^-1 g and H^-1 a (from conjugate gradient) rather
than H, so these functions never form a matrix.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

Tensor = torch.Tensor
_EPS = 1e-8


def trust_region_step(g: Tensor, hinv_g: Tensor, delta: float) -> Tensor:
    """argmax_d g'd s.t. 1/2 d'Hd <= delta, i.e. sqrt(2 delta / g'H^-1 g) H^-1 g (zero when g'H^-1 g = 0)."""
    _check_delta(delta)
    q = float(g @ hinv_g)
    if q <= _EPS:
        return torch.zeros_like(hinv_g)
    return math.sqrt(2.0 * delta / q) * hinv_g


def pcpo_step(g: Tensor, a: Tensor, b: float, delta: float, hinv_g: Tensor, linv_a: Tensor) -> Tensor:
    """PCPO's two-stage step (Yang et al. 2020, eq. 7), in closed form.

    Stage 1, the TRPO step d_R = sqrt(2 delta / g'H^-1 g) H^-1 g. Stage 2, project theta_k + d_R onto the
    linearised constraint set {d : a'd + b <= 0} in the metric L:
        d = d_R - max(0, (a'd_R + b) / (a'L^-1 a)) L^-1 a.
    L = H is the KL projection (pass H^-1 a as `linv_a`), L = I the L2 projection (pass `a`).
    """
    return project_onto_halfspace(trust_region_step(g, hinv_g, delta), a, b, linv_a)


def project_onto_halfspace(d: Tensor, a: Tensor, b: float, linv_a: Tensor) -> Tensor:
    """argmin_x 1/2 (x - d)' L (x - d) s.t. a'x + b <= 0, i.e. d - max(0, (a'd + b) / (a'L^-1 a)) L^-1 a."""
    denom = float(a @ linv_a)
    if denom <= _EPS:  # no cost gradient: nothing to project along
        return d
    return d - max(0.0, (float(a @ d) + b) / denom) * linv_a


@dataclass(frozen=True)
class CPOSolution:
    step: Tensor
    case: int  # 0 infeasible (recovery), 1-2 constraint active, 3-4 whole trust region feasible
    lam: float
    nu: float


def cpo_step(g: Tensor, a: Tensor, b: float, delta: float, hinv_g: Tensor, hinv_a: Tensor) -> CPOSolution:
    """CPO's step (Achiam et al. 2017, sec. 6.2): the dual solution of
        max_d g'd  s.t.  a'd + b <= 0,  1/2 d'Hd <= delta,
    with the recovery step -sqrt(2 delta / a'H^-1 a) H^-1 a when no d in the trust region is feasible.
    """
    _check_delta(delta)
    q, r, s, c = float(g @ hinv_g), float(g @ hinv_a), float(a @ hinv_a), float(b)
    if s <= _EPS:  # no cost gradient: plain trust-region step if feasible, else nothing can help
        return CPOSolution(trust_region_step(g, hinv_g, delta), 4, math.sqrt(max(q, 0.0) / (2 * delta)), 0.0)
    big_a = q - r * r / s  # >= 0 by Cauchy-Schwarz in the H^-1 inner product
    big_b = 2 * delta - c * c / s  # < 0: the constraint boundary lies outside the trust region
    if c < 0 and big_b < 0:
        case = 3
    elif c < 0 <= big_b:
        case = 2
    elif c >= 0 and big_b >= 0:
        case = 1
    else:
        nu = math.sqrt(2 * delta / s)
        return CPOSolution(-nu * hinv_a, 0, 0.0, nu)
    if case == 3:
        lam = math.sqrt(q / (2 * delta))
        nu = 0.0
    else:
        # maximise the dual over lam on the two intervals where nu = (lam c - r)/s is positive or zero
        mid = r / c if abs(c) > _EPS else math.inf
        interval_a, interval_b = ((0.0, mid), (mid, math.inf)) if c < 0 else ((mid, math.inf), (0.0, mid))
        interval_a = (max(interval_a[0], 0.0), interval_a[1])
        interval_b = (max(interval_b[0], 0.0), interval_b[1])

        def clip(x: float, lo_hi: tuple[float, float]) -> float:
            return max(lo_hi[0], min(lo_hi[1], x))

        lam_a = clip(math.sqrt(max(big_a, 0.0) / max(big_b, _EPS)), interval_a)
        lam_b = clip(math.sqrt(q / (2 * delta)), interval_b)

        def dual_a(lam: float) -> float:
            return -0.5 * (big_a / (lam + _EPS) + big_b * lam) - r * c / s

        def dual_b(lam: float) -> float:
            return -0.5 * (q / (lam + _EPS) + 2 * delta * lam)

        lam = lam_a if dual_a(lam_a) >= dual_b(lam_b) else lam_b
        nu = max(0.0, lam * c - r) / s
    step = (hinv_g - nu * hinv_a) / (lam + _EPS)
    return CPOSolution(step, case, lam, nu)


def _check_delta(delta: float) -> None:
    if not delta > 0:
        raise ValueError(f"trust-region radius delta must be > 0, got {delta!r}")
