"""Run `score` in a process of its own (the SIGKILL tests kill it): PATH SUITE DB SEEDS."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

if __name__ == "__main__":
    import scoring_tiny  # noqa: F401  (registers the test suites)

    from hazardworld.scoring import score

    score(sys.argv[1], sys.argv[2], db=sys.argv[3], seeds=sys.argv[4], progress=False)
