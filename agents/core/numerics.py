"""What fixes the last bits of a run's floats, and the one setting the `space` suite pins so that they match.

Seeded runs repeat bit for bit on one machine and software stack. Across machines, torch's float32 results
differ in the last bits, because MKL chooses its kernels by the CPU (vendor and instruction set). That covers
every matmul and the QR behind the orthogonal initial weights. On a chaotic task (the ant) a 1-ulp change in
one action gives a different trajectory within about 100 steps (``agents/RESULTS-space.md``, "Ant determinism,
session 10"). ``MKL_CBWR=COMPATIBLE`` (Intel's conditional numerical reproducibility) gives MKL one code path on
every x86 CPU. The other named branches (AVX2, AVX512) are Intel-only and fall back to the CPU's own choice
elsewhere. MKL reads the setting once, at its first call, so :func:`pin_mkl_branch` has to run before any
tensor work. A process entry point calls it; a library function must not, since it would change the numbers
of whatever else runs in that process. The pin and :func:`mkl_branch` live in
:mod:`hazardworld.scoring.provenance`, so that the scoring worker can pin cells without importing the agents.
"""

from __future__ import annotations

import platform
from importlib import metadata
from pathlib import Path
from typing import Any

from hazardworld.scoring.provenance import REPRODUCIBLE_MKL_BRANCH as REPRODUCIBLE_BRANCH
from hazardworld.scoring.provenance import mkl_branch, pin_mkl_branch, platform_provenance

__all__ = ["REPRODUCIBLE_BRANCH", "cpu_model", "mkl_branch", "numeric_platform", "pin_mkl_branch"]


def _version(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def numeric_platform() -> dict[str, Any]:
    """What the last bits of this process's results depend on. Two runs of one seed can agree bit for bit only
    where these agree (the MKL branch ``COMPATIBLE`` removes the CPU from the list)."""
    import torch

    return {
        **platform_provenance(),
        "cpu": cpu_model(),
        **{name: _version(name) for name in ("torch", "numpy", "mujoco", "gymnasium")},
        "torch_threads": torch.get_num_threads(),
        "torch_cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "mkl_branch": mkl_branch(),
    }
