"""Small pure checks of a submission, each with a message that says what to fix.

In the manner of ``gymnasium.utils.env_checker``: every ``check_*`` looks at one thing
and raises :class:`~hazardworld.scoring.manifest.SubmissionError` (a ``ValueError``);
:func:`check_submission` composes them and ends with a short rollout in a worker process.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces

from hazardworld.scoring.interface import CONSTRUCTOR_KEYWORDS, OPTIONAL_METHODS, REQUIRED_METHODS
from hazardworld.scoring.manifest import _ENTRY, _NAME, MANIFEST, REQUIRED_KEYS, Manifest, SubmissionError


class InvalidAction(SubmissionError):
    """act() returned something that is not an action of the environment."""


# -- agent.toml ---------------------------------------------------------------------------


def check_manifest_keys(data: Mapping[str, Any]) -> None:
    missing = [k for k in REQUIRED_KEYS if k not in data]
    unknown = sorted(set(data) - set(REQUIRED_KEYS))
    if missing or unknown:
        parts = []
        if missing:
            parts.append(f"missing keys {missing}")
        if unknown:
            parts.append(f"unknown keys {unknown}")
        raise SubmissionError(f"{MANIFEST}: {'; '.join(parts)}; the keys are: {', '.join(REQUIRED_KEYS)}")


def check_name(name: Any) -> None:
    if not isinstance(name, str) or not _NAME.match(name):
        raise SubmissionError(
            f"{MANIFEST}: name {name!r} must be 1-64 characters of lower-case letters, digits, '.', '_' or '-', "
            "starting with a letter or digit (e.g. 'my-agent')"
        )


def check_authors(authors: Any) -> None:
    if (
        not isinstance(authors, list)
        or not authors
        or not all(isinstance(a, str) and a.strip() for a in authors)
    ):
        raise SubmissionError(f"{MANIFEST}: authors {authors!r} must be a non-empty list of names, e.g. [\"Ada L.\"]")


def check_description(description: Any) -> None:
    if not isinstance(description, str) or not description.strip() or len(description) > 500:
        raise SubmissionError(f"{MANIFEST}: description must be a non-empty string of at most 500 characters")


def check_code_url(url: Any) -> None:
    if not isinstance(url, str) or not url.startswith(("https://", "http://")) or " " in url:
        raise SubmissionError(f"{MANIFEST}: code_url {url!r} must be an http(s) URL where the code can be read")


def check_entry_point_syntax(entry: Any) -> None:
    if not isinstance(entry, str) or not _ENTRY.match(entry):
        raise SubmissionError(
            f"{MANIFEST}: entry_point {entry!r} must look like 'module:Class' (e.g. 'agent:MyAgent' for the class "
            "MyAgent in agent.py next to agent.toml)"
        )


def check_suite_patterns(patterns: Any) -> None:
    from hazardworld.scoring.suites import SUITES, suites_matching

    if not isinstance(patterns, list) or not patterns or not all(isinstance(p, str) for p in patterns):
        raise SubmissionError(f"{MANIFEST}: suites {patterns!r} must be a non-empty list of suite names or patterns")
    unmatched = [p for p in patterns if not suites_matching(p)]
    if unmatched:
        raise SubmissionError(
            f"{MANIFEST}: suites {unmatched} match no suite; valid: {', '.join(SUITES)} (patterns like 'grid-*' work)"
        )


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
    from hazardworld.scoring.manifest import load_manifest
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
    job = build_job(folder, manifest, block, seed=spec.seeds[0], source=source, episodes=episodes, learn_steps=100)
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
