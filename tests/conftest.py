"""Shared fixtures. Rendering and windows run headless in tests."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("MUJOCO_GL", "egl")
# Ray (2.61) reads its auth mode once, when first imported, and then asks the loopback test cluster for a
# token it never made; that cluster runs without tokens, so the whole test process says so from the start
os.environ.setdefault("RAY_AUTH_MODE", "disabled")
