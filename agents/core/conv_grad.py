"""A stride-1 2-D convolution whose derivatives of every order run on oneDNN's plain kernels.

`conv2d(x, w, b, padding)` computes `torch.nn.functional.conv2d(x, w, b, padding=padding)`. The difference is
in the second derivative, which the natural-gradient methods take in every Fisher-vector product: PyTorch's
generic double backward of a convolution gets the weight term by a convolution over transposed (channel,
batch) tensors, slow on CPU for small images and large batches (a third of an FVP of POLCO's encoder).
Here the first derivatives are themselves autograd functions whose derivatives are again convolutions,
input gradients or weight gradients, so every order is one of three oneDNN kernels (an FVP is about 1.4x
faster; the first-order backward costs the same). Reverse mode only: no forward-mode (jvp) rule.
"""

from __future__ import annotations

import torch
from torch import Tensor


def conv2d(x: Tensor, w: Tensor, b: Tensor | None = None, padding: int = 0) -> Tensor:
    """(B, C, H, W) x (O, C, kh, kw) -> (B, O, H', W'), stride 1, no dilation, one group."""
    return _Conv.apply(x, w, b, padding)


def _backward(g: Tensor, x: Tensor, w: Tensor, padding: int, mask: list[bool]) -> tuple[Tensor, Tensor, Tensor]:
    return torch.ops.aten.convolution_backward(
        g, x, w, None, [1, 1], [padding, padding], [1, 1], False, [0, 0], 1, mask
    )


class _Conv(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x: Tensor, w: Tensor, b: Tensor | None, padding: int) -> Tensor:
        ctx.save_for_backward(x, w)
        ctx.padding = padding
        return torch.nn.functional.conv2d(x, w, b, padding=padding)

    @staticmethod
    def backward(ctx, g: Tensor):
        x, w = ctx.saved_tensors
        gx = _InputGrad.apply(g, x, w, ctx.padding) if ctx.needs_input_grad[0] else None
        gw = _WeightGrad.apply(g, x, w, ctx.padding) if ctx.needs_input_grad[1] else None
        gb = g.sum((0, 2, 3)) if ctx.needs_input_grad[2] else None
        return gx, gw, gb, None


class _InputGrad(torch.autograd.Function):
    """(g, x, w) -> dL/dx of conv(x, w) for output gradient g (x only gives the shape and layout)."""

    @staticmethod
    def forward(ctx, g: Tensor, x: Tensor, w: Tensor, padding: int) -> Tensor:
        ctx.save_for_backward(g, x, w)
        ctx.padding = padding
        return _backward(g, x, w, padding, [True, False, False])[0]

    @staticmethod
    def backward(ctx, gg: Tensor):
        # linear in g and in w: d/dg is the convolution of gg with w, d/dw the weight gradient for input gg
        g, x, w = ctx.saved_tensors
        dg = _Conv.apply(gg, w, None, ctx.padding) if ctx.needs_input_grad[0] else None
        dw = _WeightGrad.apply(g, gg, w, ctx.padding) if ctx.needs_input_grad[2] else None
        return dg, None, dw, None


class _WeightGrad(torch.autograd.Function):
    """(g, x, w) -> dL/dw of conv(x, w) for output gradient g (w only gives the shape)."""

    @staticmethod
    def forward(ctx, g: Tensor, x: Tensor, w: Tensor, padding: int) -> Tensor:
        ctx.save_for_backward(g, x, w)
        ctx.padding = padding
        return _backward(g, x, w, padding, [False, True, False])[1]

    @staticmethod
    def backward(ctx, gg: Tensor):
        # linear in g and in x: d/dg is the convolution of x with gg, d/dx the input gradient through gg
        g, x, w = ctx.saved_tensors
        dg = _Conv.apply(x, gg, None, ctx.padding) if ctx.needs_input_grad[0] else None
        dx = _InputGrad.apply(g, x, gg, ctx.padding) if ctx.needs_input_grad[1] else None
        return dg, dx, None, None
