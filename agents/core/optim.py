"""Second-order building blocks: flat parameters, Fisher-vector products, conjugate gradient, line search."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import torch
from torch import nn

Tensor = torch.Tensor


def flat_params(params: Sequence[Tensor]) -> Tensor:
    """Concatenate parameters into one detached vector."""
    return torch.cat([p.detach().reshape(-1) for p in params])


def set_flat_params(params: Sequence[Tensor], flat: Tensor) -> None:
    """Write a flat vector back into `params` (in place, no autograd)."""
    offset = 0
    with torch.no_grad():
        for p in params:
            n = p.numel()
            p.copy_(flat[offset : offset + n].view_as(p))
            offset += n
    if offset != flat.numel():
        raise ValueError(f"flat vector has {flat.numel()} entries, parameters need {offset}")


def flat_grad(output: Tensor, params: Sequence[Tensor], **kwargs) -> Tensor:
    """Gradient of a scalar `output` w.r.t. `params` as one vector (zeros for unused parameters)."""
    grads = torch.autograd.grad(output, list(params), allow_unused=True, **kwargs)
    return torch.cat(
        [(torch.zeros_like(p) if g is None else g).reshape(-1) for g, p in zip(grads, params, strict=True)]
    )


def make_fvp(kl: Tensor, params: Sequence[Tensor], damping: float) -> Callable[[Tensor], Tensor]:
    """Fisher-vector product v -> (H + damping I) v, H the Hessian of the mean KL `kl` at the current parameters.

    `kl` must be built from the current parameters against a detached copy of the old distribution, so that
    its gradient vanishes and its Hessian is the Fisher information. The first derivative is taken once with
    `create_graph=True`; each product then costs one backward pass (Pearlmutter's trick).
    """
    if damping < 0:
        raise ValueError(f"damping must be >= 0, got {damping!r}")
    params = list(params)
    grad_kl = flat_grad(kl, params, create_graph=True)

    def fvp(v: Tensor) -> Tensor:
        hv = flat_grad(grad_kl @ v.detach(), params, retain_graph=True)
        return hv + damping * v

    return fvp


def conjugate_gradient(
    matvec: Callable[[Tensor], Tensor], b: Tensor, iters: int = 10, tol: float = 1e-10
) -> tuple[Tensor, float]:
    """Solve A x = b for symmetric positive definite A given only x -> A x.

    Stops after `iters` iterations or when the squared residual ||b - A x||^2 drops below `tol`.
    Returns (x, ||b - A x||), the norm of the final residual as tracked by the recursion.
    """
    if iters < 1:
        raise ValueError(f"iters must be >= 1, got {iters!r}")
    x = torch.zeros_like(b)
    r = b.clone()
    p = b.clone()
    rr = r @ r
    for _ in range(iters):
        if rr < tol:
            break
        ap = matvec(p)
        alpha = rr / (p @ ap)
        x = x + alpha * p
        r = r - alpha * ap
        rr_new = r @ r
        p = r + (rr_new / rr) * p
        rr = rr_new
    return x, float(rr.sqrt())


def backtracking_line_search(
    accept: Callable[[float], bool], max_backtracks: int = 10, ratio: float = 0.8
) -> tuple[float, int]:
    """Try step fractions 1, ratio, ratio^2, ...; return (first accepted fraction, its index).

    Returns (0.0, max_backtracks) when nothing is accepted: the caller keeps the old parameters.
    """
    if not 0.0 < ratio < 1.0:
        raise ValueError(f"ratio must be in (0, 1), got {ratio!r}")
    for k in range(max_backtracks):
        frac = ratio**k
        if accept(frac):
            return frac, k
    return 0.0, max_backtracks


def trainable(module: nn.Module) -> list[Tensor]:
    return [p for p in module.parameters() if p.requires_grad]
