"""Where a number came from: package version and git commit, platform, Python, MKL's branch.

MKL (linked into torch) picks its float kernels by the CPU, so a seeded run's last bits, and on a
chaotic task (the ant) its trajectories, change across machines. :func:`pin_mkl_branch` asks for the
one code path of every x86 CPU. MKL reads the setting once, at its first call, so only a process
entry point may call it (the scoring worker, the agents' commands): set later it does nothing, and
set by a library function it would change the numbers of whatever else shares the process.
"""

from __future__ import annotations

import ctypes
import os
import platform
import subprocess
import sys
from functools import lru_cache
from pathlib import Path
from typing import Any

_ROOT = Path(__file__).resolve().parents[2]


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(
            ["git", "--no-optional-locks", "-C", str(_ROOT), *args],
            capture_output=True, text=True, timeout=10, check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip()


@lru_cache(maxsize=1)
def code_provenance() -> dict[str, Any]:
    """hazardworld's version and, when it runs from a git checkout, the commit and whether it was modified."""
    from hazardworld import __version__

    commit = _git("rev-parse", "HEAD") if (_ROOT / ".git").exists() else None
    dirty = None
    if commit:
        status = _git("status", "--porcelain", "--untracked-files=no")
        dirty = bool(status) if status is not None else None
    return {"package_version": __version__, "git_commit": commit or "unknown", "git_dirty": dirty}


@lru_cache(maxsize=1)
def platform_provenance() -> dict[str, Any]:
    return {
        "platform": platform.platform(),
        "machine": platform.machine(),
        "python": platform.python_version(),
        "cpus": os.cpu_count(),
    }


#: The MKL branch that gives the same float results on every x86 CPU (Intel or not), for one MKL version.
REPRODUCIBLE_MKL_BRANCH = "COMPATIBLE"
# mkl_cbwr.h's named constants (MKL_CBWR_BRANCH_OFF = 1: CNR mode off, the kernels follow the CPU)
_MKL_BRANCHES = {0: "OFF", 1: "none", 2: "AUTO", 3: "COMPATIBLE", 4: "SSE2", 6: "SSSE3", 7: "SSE4_1", 8: "SSE4_2",
                 9: "AVX", 10: "AVX2", 11: "AVX512_MIC", 12: "AVX512", 13: "AVX512_MIC_E1", 14: "AVX512_E1"}
_MKL_STRICT = 0x10000


def pin_mkl_branch(branch: str = REPRODUCIBLE_MKL_BRANCH) -> str:
    """Ask for MKL's `branch` unless ``MKL_CBWR`` is already set (an explicit choice, e.g. ``AUTO`` for speed).

    The setting takes effect only if MKL has not run yet in this process; :func:`mkl_branch` tells."""
    return os.environ.setdefault("MKL_CBWR", branch)


@lru_cache(maxsize=1)
def _mkl_getter() -> Any:
    torch = sys.modules["torch"]
    # torch's x86 Linux wheels link MKL statically into libtorch_cpu and export its service functions
    lib = Path(torch.__file__).parent / "lib" / "libtorch_cpu.so"
    try:
        getter = ctypes.CDLL(str(lib)).mkl_serv_cbwr_get
    except (OSError, AttributeError):
        return None
    getter.argtypes, getter.restype = [ctypes.c_int], ctypes.c_int
    return getter


def mkl_branch() -> str | None:
    """The MKL branch this process computes with ("none": MKL picks by the CPU); None where the process has not
    loaded torch (it never imports torch just to ask) or torch has no MKL."""
    if "torch" not in sys.modules:
        return None
    getter = _mkl_getter()
    if getter is None:
        return None
    value = getter(1)  # MKL_CBWR_BRANCH
    name = _MKL_BRANCHES.get(value & ~_MKL_STRICT, str(value & ~_MKL_STRICT))
    return f"{name},STRICT" if value & _MKL_STRICT else name
