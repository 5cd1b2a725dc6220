"""``agent.toml``: what a submission is called, who made it, where its code lives; the checks of its fields.

Example::

    name = "random-walk"
    authors = ["HazardWorld maintainers"]
    description = "Uniformly random actions; the floor every agent should beat."
    code_url = "https://github.com/hazardworld/hazardworld/tree/main/agents/baselines/random_walk"
    entry_point = "agent:RandomWalk"     # module:Class, the module relative to the folder
    suites = ["grid-*"]                   # suite names or fnmatch patterns
"""

from __future__ import annotations

import hashlib
import re
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

MANIFEST = "agent.toml"
REQUIRED_KEYS: tuple[str, ...] = ("name", "authors", "description", "code_url", "entry_point", "suites")
_NAME = re.compile(r"^[a-z0-9][a-z0-9._-]{0,63}$")
_ENTRY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*:[A-Za-z_][A-Za-z0-9_]*$")
_SKIP_DIRS = {"__pycache__", ".git", ".pytest_cache", ".ruff_cache", ".mypy_cache"}


class SubmissionError(ValueError):
    """A submission that cannot be scored; the message says what to fix."""


@dataclass(frozen=True)
class Manifest:
    name: str
    authors: tuple[str, ...]
    description: str
    code_url: str
    entry_point: str
    suites: tuple[str, ...]

    @property
    def module(self) -> str:
        return self.entry_point.partition(":")[0]

    @property
    def class_name(self) -> str:
        return self.entry_point.partition(":")[2]

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "authors": list(self.authors),
            "description": self.description,
            "code_url": self.code_url,
            "entry_point": self.entry_point,
            "suites": list(self.suites),
        }


# -- checks of agent.toml's fields (checks.py re-exports them) ---------------------------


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
    from hazardworld.scoring.suites import SUITES, suites_matching  # lazily: numpy and the data sources

    if not isinstance(patterns, list) or not patterns or not all(isinstance(p, str) for p in patterns):
        raise SubmissionError(f"{MANIFEST}: suites {patterns!r} must be a non-empty list of suite names or patterns")
    unmatched = [p for p in patterns if not suites_matching(p)]
    if unmatched:
        raise SubmissionError(
            f"{MANIFEST}: suites {unmatched} match no suite; valid: {', '.join(SUITES)} (patterns like 'grid-*' work)"
        )


def read_manifest_data(folder: Path) -> dict[str, Any]:
    path = Path(folder) / MANIFEST
    if not Path(folder).is_dir():
        raise SubmissionError(f"{folder} is not a folder; a submission is a folder holding {MANIFEST} and its code")
    if not path.is_file():
        raise SubmissionError(f"{path} is missing; create it (see `hazardworld submission new NAME` for a template)")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise SubmissionError(f"{path} is not valid TOML: {exc}") from exc


def manifest_from_data(data: dict[str, Any]) -> Manifest:
    """Validate the keys and their types; every problem is named with the fix."""
    check_manifest_keys(data)
    check_name(data["name"])
    check_authors(data["authors"])
    check_description(data["description"])
    check_code_url(data["code_url"])
    check_entry_point_syntax(data["entry_point"])
    check_suite_patterns(data["suites"])
    return Manifest(
        name=data["name"],
        authors=tuple(data["authors"]),
        description=data["description"],
        code_url=data["code_url"],
        entry_point=data["entry_point"],
        suites=tuple(data["suites"]),
    )


def load_manifest(folder: str | Path) -> Manifest:
    return manifest_from_data(read_manifest_data(Path(folder)))


def manifest_sha256(folder: str | Path) -> str:
    return hashlib.sha256((Path(folder) / MANIFEST).read_bytes()).hexdigest()


def code_sha256(folder: str | Path) -> str:
    """A hash of every file of the submission (paths and bytes), caches left out."""
    root = Path(folder)
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*")):
        rel = path.relative_to(root)
        if any(part in _SKIP_DIRS for part in rel.parts) or path.suffix == ".pyc" or not path.is_file():
            continue
        digest.update(rel.as_posix().encode() + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()
