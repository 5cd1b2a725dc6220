"""``agent.toml``: what a submission is called, who made it, where its code lives.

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
    from hazardworld.scoring import checks

    checks.check_manifest_keys(data)
    checks.check_name(data["name"])
    checks.check_authors(data["authors"])
    checks.check_description(data["description"])
    checks.check_code_url(data["code_url"])
    checks.check_entry_point_syntax(data["entry_point"])
    checks.check_suite_patterns(data["suites"])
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
