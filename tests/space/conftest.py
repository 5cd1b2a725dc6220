from __future__ import annotations

import os

import pytest
import torch


@pytest.fixture(autouse=True)
def _one_torch_thread():
    """Tiny tensors run fastest on one intra-op thread; restore the setting for other test folders."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture(autouse=True)
def _restore_mkl_cbwr():
    """The commands' main() pins MKL_CBWR in os.environ; keep it from the subprocesses of later tests."""
    before = os.environ.get("MKL_CBWR")
    yield
    if before is None:
        os.environ.pop("MKL_CBWR", None)
    else:
        os.environ["MKL_CBWR"] = before
