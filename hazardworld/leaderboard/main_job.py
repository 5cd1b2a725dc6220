"""The README's main job: score submissions on a suite, build the leaderboard, return the page."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from hazardworld.leaderboard.build import build_leaderboard
from hazardworld.scoring.harness import DEFAULT_DB, score


def run_main_job(
    submissions: Sequence[str | Path],
    suite: str = "grid-quick",
    db: str | Path = DEFAULT_DB,
    out: str | Path = "leaderboard",
    *,
    seeds: str | Sequence[int] | None = None,
    workers: int = 2,
    progress: bool = True,
) -> Path:
    """Score every submission folder on `suite` into `db` (resuming), build `out`, return index.html's path.

    A submission whose cells fail is still scored and shown (marked incomplete); a folder
    that is not a valid submission raises before anything runs.
    """
    from hazardworld.scoring.checks import check_supports_suite
    from hazardworld.scoring.manifest import load_manifest

    folders = [Path(s) for s in submissions]
    for folder in folders:  # validate all first: no half-run job because the third folder was mistyped
        check_supports_suite(load_manifest(folder), suite)
    for folder in folders:
        score(folder, suite, seeds=seeds, workers=workers, db=db, progress=progress)
    return Path(build_leaderboard(db, out)["html"])
