"""conv_grad.conv2d: the same function as torch's conv2d, with correct first, second and third derivatives."""

from __future__ import annotations

import pytest
import torch
from torch.autograd import gradcheck, gradgradcheck

from hazardworld_agents.core.conv_grad import conv2d


def inputs(seed: int, batch: int = 3, c: int = 4, o: int = 5, size: int = 6, k: int = 3):
    gen = torch.Generator().manual_seed(seed)
    x = torch.randn(batch, c, size, size, generator=gen, dtype=torch.float64, requires_grad=True)
    w = torch.randn(o, c, k, k, generator=gen, dtype=torch.float64, requires_grad=True)
    b = torch.randn(o, generator=gen, dtype=torch.float64, requires_grad=True)
    return x, w, b


@pytest.mark.parametrize("padding", [0, 1, 2])
def test_equals_torch_conv2d(padding):
    x, w, b = inputs(0)
    torch.testing.assert_close(conv2d(x, w, b, padding), torch.nn.functional.conv2d(x, w, b, padding=padding))
    torch.testing.assert_close(conv2d(x, w, None, padding), torch.nn.functional.conv2d(x, w, padding=padding))


@pytest.mark.parametrize("padding", [0, 1])
def test_first_and_second_derivatives_are_right(padding):
    x, w, b = inputs(1)
    assert gradcheck(lambda x, w, b: conv2d(x, w, b, padding), (x, w, b))
    assert gradgradcheck(lambda x, w, b: conv2d(x, w, b, padding), (x, w, b))


def test_third_derivatives_are_right():
    """Every derivative is built from the same three functions, so any order works (checked through the 3rd)."""
    x, w, _ = inputs(2, batch=2, c=2, o=2, size=4)

    def grad_sum(x, w):
        y = conv2d(x, w, None, 1).tanh().sum()
        gx, gw = torch.autograd.grad(y, (x, w), create_graph=True)
        return gx.pow(2).sum() + gw.pow(2).sum()

    assert gradgradcheck(grad_sum, (x, w))


def test_hessian_vector_products_match_torch_conv2d_in_float32():
    torch.manual_seed(3)
    x = torch.randn(64, 16, 7, 7, requires_grad=True).contiguous(memory_format=torch.channels_last)
    w = torch.randn(16, 16, 3, 3, requires_grad=True)
    b = torch.randn(16, requires_grad=True)
    v = [torch.randn_like(t) for t in (x, w, b)]

    def hvp(f):
        y = f(x, w, b).relu().pow(2).mean()
        g = torch.autograd.grad(y, (x, w, b), create_graph=True)
        return torch.autograd.grad(sum((gi * vi).sum() for gi, vi in zip(g, v, strict=True)), (x, w, b))

    ref = hvp(lambda x, w, b: torch.nn.functional.conv2d(x, w, b, padding=1))
    for a, r in zip(hvp(lambda x, w, b: conv2d(x, w, b, 1)), ref, strict=True):
        torch.testing.assert_close(a, r, rtol=0, atol=1e-5 * float(r.abs().max()))
