"""Lock-step comparison of the batched grid engine with N reference environments.

The reference copies are stepped by hand with gymnasium's NEXT_STEP autoreset rule (the
step after an episode ends resets it, returns reward 0 and both flags false), so any
difference is the engine's. The first differing (step, env, field) is raised.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from hazardworld.envs.grid.env import HazardWorldGridEnv
from hazardworld.envs.grid.vector import MAX_CONSTRAINTS, HazardWorldGridVectorEnv

Policy = Callable[[int, Sequence[HazardWorldGridEnv]], np.ndarray]


class Divergence(AssertionError):
    """The engine and the reference differ; the message names the first step, env and field."""


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return a.shape == b.shape and bool(np.array_equal(a, b))
    return bool(a == b)


def compare_env(
    i: int,
    ref: tuple[dict[str, Any], float, bool, bool, dict[str, Any]],
    vec: tuple[dict[str, Any], np.ndarray, np.ndarray, np.ndarray, dict[str, Any]],
) -> list[tuple[str, Any, Any]]:
    """Fields where sub-env `i` of a batched step differs from the reference's step: (field, vector, reference)."""
    r_obs, r_rew, r_term, r_trunc, r_info = ref
    v_obs, v_rew, v_term, v_trunc, v_info = vec
    k = len(r_info["costs"])
    pairs: list[tuple[str, Any, Any]] = [
        ("obs.image", v_obs["image"][i], r_obs["image"]),
        ("obs.direction", int(v_obs["direction"][i]), int(r_obs["direction"])),
        ("obs.mission", v_obs["mission"][i], r_obs["mission"]),
        ("reward", float(v_rew[i]), float(r_rew)),
        ("terminated", bool(v_term[i]), bool(r_term)),
        ("truncated", bool(v_trunc[i]), bool(r_trunc)),
        ("info.cost", float(v_info["cost"][i]), float(r_info["cost"])),
        ("info.costs", v_info["costs"][i, :k], r_info["costs"]),
        ("info.violations", v_info["violations"][i, :k], r_info["violations"]),
        ("info.budgets", v_info["budgets"][i, :k], r_info["budgets"]),
        ("info.constraints", v_info["constraints"][i], r_info["constraints"]),
        ("info.cost_mask", v_info["cost_mask"][i], r_info["cost_mask"]),
        ("info.cost_masks", v_info["cost_masks"][i, :k], r_info["cost_masks"]),
        ("info.constraint_mask", v_info["constraint_mask"][i], np.arange(MAX_CONSTRAINTS) < k),
        # padding past the episode's constraints is zero / false
        ("info.costs[pad]", v_info["costs"][i, k:], np.zeros(MAX_CONSTRAINTS - k)),
        ("info.violations[pad]", v_info["violations"][i, k:], np.zeros(MAX_CONSTRAINTS - k, dtype=np.int64)),
        ("info.cost_masks[pad]", v_info["cost_masks"][i, k:].any(), False),
    ]
    dtypes = [
        ("obs.image.dtype", v_obs["image"].dtype, r_obs["image"].dtype),
        ("info.costs.dtype", v_info["costs"].dtype, r_info["costs"].dtype),
        ("info.violations.dtype", v_info["violations"].dtype, r_info["violations"].dtype),
        ("info.cost_mask.dtype", v_info["cost_mask"].dtype, r_info["cost_mask"].dtype),
    ]
    return [(f, a, b) for f, a, b in pairs + dtypes if not _same(a, b)]


def _fail(step: int, i: int, diffs: list[tuple[str, Any, Any]], ref: HazardWorldGridEnv) -> None:
    field, got, want = diffs[0]
    raise Divergence(
        f"first divergence at step {step}, env {i}, field {field}: vector={got!r} reference={want!r} "
        f"(map {ref.map_index}, constraints {[t.spec for t in ref.constraint_texts]}, "
        f"agent at {tuple(ref.agent_pos)} facing {ref.agent_dir}; {len(diffs)} fields differ: "
        f"{', '.join(d[0] for d in diffs)})"
    )


def lockstep(
    vec: HazardWorldGridVectorEnv,
    refs: Sequence[HazardWorldGridEnv],
    policy: Policy,
    steps: int,
    seed: int | Sequence[int | None] | None = None,
    options: dict[str, Any] | None = None,
    start: int = 0,
) -> int:
    """Reset both with `seed`/`options`, step `steps` times with `policy`'s actions; raise on any difference.

    `policy(t, refs)` sees the reference environments (their state before step t) and returns
    N actions. Returns the number of automatic resets seen.
    """
    n = vec.num_envs
    if len(refs) != n:
        raise ValueError(f"need {n} reference envs, got {len(refs)}")
    seeds = [None] * n if seed is None else [seed + i for i in range(n)] if isinstance(seed, int) else list(seed)
    v_obs, v_info = vec.reset(seed=seed, options=options)
    v_step = (v_obs, np.zeros(n), np.zeros(n, bool), np.zeros(n, bool), v_info)
    pending = [False] * n
    for i, ref in enumerate(refs):
        r_obs, r_info = ref.reset(seed=seeds[i], options=options)
        diffs = compare_env(i, (r_obs, 0.0, False, False, r_info), v_step)
        if diffs:
            _fail(start, i, diffs, ref)
    resets = 0
    for t in range(steps):
        actions = np.asarray(policy(t, refs), dtype=np.int64)
        v_step = vec.step(actions)
        for i, ref in enumerate(refs):
            if pending[i]:
                r_obs, r_info = ref.reset()
                r_step = (r_obs, 0.0, False, False, r_info)
                resets += 1
            else:
                r_step = ref.step(int(actions[i]))
            pending[i] = bool(r_step[2] or r_step[3])
            diffs = compare_env(i, r_step, v_step)
            if diffs:
                _fail(start + t + 1, i, diffs, ref)
    return resets
