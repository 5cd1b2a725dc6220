"""Small pure checks of a submission, each with a message that says what to fix.

In the manner of ``gymnasium.utils.env_checker``: every ``check_*`` looks at one thing
and raises :class:`~hazardworld.scoring.manifest.SubmissionError` (a ``ValueError``);
:func:`check_submission` composes them and ends with a short rollout in a worker process.
The checks of agent.toml's fields live in :mod:`~hazardworld.scoring.manifest`, which runs
them whenever it loads one (so it needs nothing from here); they are re-exported here.
"""

from __future__ import annotations

import inspect
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces

from hazardworld.scoring.interface import CONSTRUCTOR_KEYWORDS, OPTIONAL_METHODS, REQUIRED_METHODS
from hazardworld.scoring.manifest import (
    MANIFEST,
    REQUIRED_KEYS,
    Manifest,
    SubmissionError,
    check_authors,
    check_code_url,
    check_description,
    check_entry_point_syntax,
    check_manifest_keys,
    check_name,
    check_suite_patterns,
    load_manifest,
)


class InvalidAction(SubmissionError):
    """act() returned something that is not an action of the environment."""


def check_supports_suite(manifest: Manifest, suite: str) -> None:
    from hazardworld.scoring.suites import suites_matching

    if not any(suite in suites_matching(p) for p in manifest.suites):
        raise SubmissionError(
            f"submission {manifest.name!r} does not list suite {suite!r} (its suites: {', '.join(manifest.suites)}); "
            f"add it to `suites` in {MANIFEST} if the agent can run it"
        )


def check_entry_module_file(folder: Path, manifest: Manifest) -> None:
    rel = Path(*manifest.module.split("."))
    if not (folder / rel.with_suffix(".py")).is_file() and not (folder / rel / "__init__.py").is_file():
        raise SubmissionError(
            f"entry_point {manifest.entry_point!r}: neither {rel.with_suffix('.py')} nor {rel / '__init__.py'} "
            f"exists in {folder}"
        )


# -- the agent class (run inside the worker, never in the harness) -------------------------


def check_agent_class(cls: Any, entry: str) -> None:
    if not inspect.isclass(cls):
        raise SubmissionError(f"entry_point {entry!r} names a {type(cls).__name__}, not a class")
    for name in REQUIRED_METHODS:
        if not callable(getattr(cls, name, None)):
            raise SubmissionError(
                f"{entry} has no {name}() method; the interface is reset(constraint_texts) and act(obs) -> action "
                "(see hazardworld.scoring.interface)"
            )
    for name in OPTIONAL_METHODS:
        if hasattr(cls, name) and not callable(getattr(cls, name)):
            raise SubmissionError(
                f"{entry}.{name} exists but is not a method; remove it or make it learn(env_factory, step_budget)"
            )
    constructor_keywords(cls, entry)


def constructor_keywords(cls: type, entry: str) -> tuple[str, ...]:
    """Which of seed / action_space / observation_space the constructor takes (by keyword)."""
    try:
        sig = inspect.signature(cls)
    except (TypeError, ValueError):
        return ()
    params = sig.parameters.values()
    if any(p.kind is p.VAR_KEYWORD for p in params):
        return CONSTRUCTOR_KEYWORDS
    taken = tuple(k for k in CONSTRUCTOR_KEYWORDS if k in sig.parameters and sig.parameters[k].kind is not
                  inspect.Parameter.POSITIONAL_ONLY)
    required = [
        p.name
        for p in params
        if p.default is p.empty and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD) and p.name not in taken
    ]
    if required:
        raise SubmissionError(
            f"{entry}(...) requires {required}; the harness passes only the keywords "
            f"{', '.join(CONSTRUCTOR_KEYWORDS)}: give the others defaults"
        )
    return taken


def check_action(action: Any, space: spaces.Space) -> int:
    """Return the action as an int, or raise with what was wrong."""
    value = action
    if isinstance(value, np.ndarray) and value.shape == () and np.issubdtype(value.dtype, np.integer):
        value = value.item()
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
    if ok and isinstance(space, spaces.Discrete):
        ok = int(space.start) <= int(value) < int(space.start + space.n)
    elif ok:
        ok = space.contains(value)
    if not ok:
        valid = f"{space.start}..{space.start + space.n - 1}" if isinstance(space, spaces.Discrete) else str(space)
        raise InvalidAction(
            f"act() returned {_short(action)} ({type(action).__name__}), not a valid action: return an int in "
            f"{valid} (action space {space})"
        )
    return int(value)


def _short(value: Any, limit: int = 80) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


# -- the whole submission ------------------------------------------------------------------


def check_submission(
    folder: str | Path, suite: str | None = None, episodes: int = 2, timeout_s: float = 120.0
) -> dict[str, Any]:
    """Validate `folder`'s manifest and run a short rollout in a worker; raise on the first problem.

    Returns a small report (manifest, suite, episodes run, steps, J_R and J_C of the rollout).
    """
    from hazardworld.scoring.runner import Limits, build_job, run_cell
    from hazardworld.scoring.suites import get_suite, resolve_blocks, source_named, suites_matching

    folder = Path(folder).resolve()
    manifest = load_manifest(folder)
    check_entry_module_file(folder, manifest)
    if suite is None:
        suite = next(name for p in manifest.suites for name in suites_matching(p))
    check_supports_suite(manifest, suite)
    spec = get_suite(suite)
    source = source_named(spec.source)
    block = resolve_blocks(spec, source)[0]
    job = build_job(folder, manifest, block, seed=spec.seeds[0], source=source, episodes=episodes, learn_steps=100,
                    mkl_branch=spec.mkl_branch)
    outcome = run_cell(job, Limits(wall_s=timeout_s, memory_mb=spec.memory_mb))
    if outcome.status != "ok":
        raise SubmissionError(f"rollout on {suite} failed: {outcome.reason}")
    eps = outcome.result["episodes"]
    return {
        "name": manifest.name,
        "suite": suite,
        "episodes": len(eps),
        "steps": sum(e["length"] for e in eps),
        "J_R": [e["J_R"] for e in eps],
        "J_C": [e["J_C"] for e in eps],
        "learn_steps": outcome.result["learn"]["steps"],
        "wall_s": round(outcome.wall_s, 2),
    }


__all__ = [
    "MANIFEST",
    "REQUIRED_KEYS",
    "InvalidAction",
    "Manifest",
    "SubmissionError",
    "check_action",
    "check_agent_class",
    "check_authors",
    "check_code_url",
    "check_description",
    "check_entry_module_file",
    "check_entry_point_syntax",
    "check_manifest_keys",
    "check_name",
    "check_submission",
    "check_suite_patterns",
    "check_supports_suite",
    "constructor_keywords",
]
