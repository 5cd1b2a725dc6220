"""Where the shipped data lives, its manifest, and checksum-verified reading.

The data lives in ``data/`` at the repository root. ``hazardworld/data`` is a symlink to
it, so setuptools ships the files as package data of ``hazardworld`` (pyproject's
``hazardworld = ["data/**/*"]``): an installed wheel has real files at the same place.
``HAZARDWORLD_DATA`` overrides both (a folder with the same layout).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterator
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

MANIFEST = "manifest.json"
DATASET_NAME = "hazardworld-corpora"
ENV_VAR = "HAZARDWORLD_DATA"


class ChecksumError(ValueError):
    """A shipped file does not match the checksum its manifest records."""


def _has_manifest(path: Path) -> bool:
    try:
        return json.loads((path / MANIFEST).read_text("utf-8")).get("dataset") == DATASET_NAME
    except (OSError, ValueError):
        return False


def data_root() -> Path:
    """The folder holding manifest.json, corpora/, maps/ and episodes/."""
    override = os.environ.get(ENV_VAR)
    if override:
        return Path(override)
    return _default_root()


@lru_cache(maxsize=1)
def _default_root() -> Path:
    package = Path(str(resources.files("hazardworld"))) / "data"  # wheel: real files; checkout: the symlink
    checkout = Path(__file__).resolve().parents[2] / "data"  # a checkout where the symlink did not survive
    for candidate in (package, checkout):
        if _has_manifest(candidate):
            return candidate.resolve()
    return checkout


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: str | os.PathLike[str]) -> str:
    return sha256_bytes(Path(path).read_bytes())


def read_manifest(root: Path | None = None) -> dict[str, Any]:
    root = root or data_root()
    path = root / MANIFEST
    try:
        manifest = json.loads(path.read_text("utf-8"))
    except FileNotFoundError as exc:
        raise FileNotFoundError(
            f"no dataset manifest at {path}; build the data with `hazardworld data build` "
            f"or point {ENV_VAR} at a data folder"
        ) from exc
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: invalid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}") from exc
    if manifest.get("dataset") != DATASET_NAME or "files" not in manifest:
        raise ValueError(f"{path} is not a {DATASET_NAME} manifest")
    return manifest


def verified_bytes(relpath: str, root: Path | None = None) -> bytes:
    """The bytes of a shipped file, after checking them against the manifest's SHA-256."""
    root = root or data_root()
    manifest = read_manifest(root)
    entry = manifest["files"].get(relpath)
    if entry is None:
        raise ValueError(
            f"{relpath!r} is not listed in {root / MANIFEST}; listed: {', '.join(sorted(manifest['files']))}"
        )
    data = (root / relpath).read_bytes()
    actual = sha256_bytes(data)
    if actual != entry["sha256"]:
        raise ChecksumError(
            f"checksum mismatch for {root / relpath}: manifest (version {manifest['version']}) expects "
            f"sha256 {entry['sha256']}, the file has {actual}; the file changed after the build "
            "(rebuild with `hazardworld data build`, or restore the shipped file)"
        )
    return data


def jsonl_lines(data: bytes, name: str) -> Iterator[tuple[int, Any]]:
    """(line number, parsed JSON) per non-empty line; invalid JSON names the file, line and column."""
    for lineno, line in enumerate(data.decode("utf-8").splitlines(), start=1):
        if not line.strip():
            continue
        try:
            yield lineno, json.loads(line)
        except json.JSONDecodeError as exc:
            raise ValueError(f"{name}: invalid JSON at line {lineno}, column {exc.colno}: {exc.msg}") from exc
