"""The tiny suites are registered for every test here; fixture agents are data, not tests."""

from __future__ import annotations

import sys
from pathlib import Path

collect_ignore_glob = ["fixtures/*"]

sys.path.insert(0, str(Path(__file__).resolve().parent))
import scoring_tiny  # noqa: E402,F401  (registers grid-tiny-test and grid-tiny-learn-test)
