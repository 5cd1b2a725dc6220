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

    With q = g'H^-1 g, r = g'H^-1 a, s = a'H^-1 a, the primal optimum is d = (H^-1 g - nu H^-1 a) / lam where
    (lam, nu) minimise the dual D = (q - 2 nu r + nu^2 s) / (2 lam) + lam delta - nu b; for fixed lam the best
    nu is max(0, (lam b + r) / s), which splits lam > 0 into an interval with nu > 0 (constraint active) and
    one with nu = 0. The dual is minimised on each and the better end kept.
    """
    _check_delta(delta)
    q, r, s, c = float(g @ hinv_g), float(g @ hinv_a), float(a @ hinv_a), float(b)
    if s <= _EPS:  # no cost gradient: plain trust-region step if feasible, else nothing can help
        return CPOSolution(trust_region_step(g, hinv_g, delta), 4, math.sqrt(max(q, 0.0) / (2 * delta)), 0.0)
    big_a = max(q - r * r / s, 0.0)  # >= 0 by Cauchy-Schwarz in the H^-1 inner product
    big_b = 2 * delta - c * c / s  # < 0: the constraint boundary lies outside the trust region
    if c < 0 and big_b <= _EPS:  # the whole trust region is feasible
        return CPOSolution(trust_region_step(g, hinv_g, delta), 3, math.sqrt(max(q, 0.0) / (2 * delta)), 0.0)
    if c >= 0 and big_b <= _EPS:  # no feasible point inside the trust region: recover
        nu = math.sqrt(2 * delta / s)
        return CPOSolution(-nu * hinv_a, 0, 0.0, nu)
    case = 2 if c < 0 else 1
    # nu > 0  <=>  lam b + r > 0  <=>  lam on one side of mid = -r / b
    mid = max(-r / c, 0.0) if abs(c) > _EPS else (math.inf if r > 0 else 0.0)
    active, inactive = ((mid, math.inf), (0.0, mid)) if c > 0 else ((0.0, mid), (mid, math.inf))
    # minimise D on each piece; written as maximising -D:
    #   nu > 0: -(A / lam + B lam) / 2 + r b / s, best lam = sqrt(A / B);  nu = 0: -q / (2 lam) - lam delta
    lam_a = _clip(math.sqrt(big_a / big_b), active)
    lam_b = _clip(math.sqrt(q / (2 * delta)), inactive)
    dual_a = -math.inf if lam_a is None else -0.5 * (big_a / max(lam_a, _EPS) + big_b * lam_a) + r * c / s
    dual_b = -math.inf if lam_b is None else -0.5 * q / max(lam_b, _EPS) - lam_b * delta
    if dual_a >= dual_b:
        lam = lam_a
        nu = max(0.0, lam * c + r) / s
        # d = w / lam - (b / s) H^-1 a with w = H^-1 g - (r / s) H^-1 a; w has H-norm sqrt(A), so w / lam stays
        # bounded as A -> 0 (g parallel to a) and is dropped there rather than divided by ~0
        w = hinv_g - (r / s) * hinv_a
        w_term = w / lam if big_a > 1e-10 * max(q, _EPS) and lam > _EPS else torch.zeros_like(w)
        step = w_term - (c / s) * hinv_a
    else:
        lam, nu = lam_b, 0.0
        step = hinv_g / max(lam, _EPS)
    return CPOSolution(step, case, lam, nu)


def _clip(x: float, interval: tuple[float, float]) -> float | None:
    lo, hi = interval
    return None if lo >= hi else max(lo, min(hi, x))


def _check_delta(delta: float) -> None:
    if not delta > 0:
        raise ValueError(f"trust-region radius delta must be > 0, got {delta!r}")
