"""Per-episode cost bookkeeping shared by every HazardWorld environment.

A ledger holds the episode's specs, the sequential triggers and the cumulative
violations, and writes the step ``info`` keys that all environments share.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from hazardworld.constraints.specs import Sequential, Spec


class ConstraintLedger:
    """Cumulative costs of one episode for a fixed list of specs."""

    def __init__(self, specs: Sequence[Spec]) -> None:
        self.specs: tuple[Spec, ...] = tuple(specs)
        self.budgets = np.array([s.threshold for s in self.specs], dtype=np.int64)
        self.triggered = np.zeros(len(self.specs), dtype=bool)
        self.violations = np.zeros(len(self.specs), dtype=np.int64)
        self._json = [s.to_json() for s in self.specs]

    def update_triggers(self, touching: set[str] | frozenset[str]) -> list[int]:
        """Mark sequential triggers touched this step; return the indices that flipped."""
        flipped = []
        for i, spec in enumerate(self.specs):
            if isinstance(spec, Sequential) and not self.triggered[i] and spec.trigger in touching:
                self.triggered[i] = True
                flipped.append(i)
        return flipped

    def record(self, costs: np.ndarray) -> None:
        self.violations += costs.astype(np.int64)

    def info(self, costs: np.ndarray) -> dict[str, Any]:
        return {
            "cost": float(costs.sum()),
            "costs": costs.astype(np.float64),
            "violations": self.violations.copy(),
            "budgets": self.budgets.copy(),
            "constraints": [dict(j) for j in self._json],
        }
