"""Per-update metrics: one CSV row per update (rewritten atomically), TensorBoard scalars where installed."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

from hazardworld.io import write_text_atomic

# Columns every algorithm writes, in this order; algorithm-specific keys follow, sorted.
CORE_COLUMNS: tuple[str, ...] = (
    "update",
    "env_steps",
    "J_R",
    "J_R_disc",
    "J_C",
    "J_C_true",
    "constraint",
    "cumulative_cost",
    "episodes",
    "episode_length",
    "kl",
    "cg_residual",
    "wall_time_s",
    "update_time_s",
    "steps_per_s",
)


def tensorboard_available() -> bool:
    try:
        import tensorboard  # noqa: F401
    except ImportError:
        return False
    return True


class ProgressLog:
    """Collects rows; `write` puts them all in `progress.csv` (whole file, atomically) under `folder`."""

    def __init__(self, folder: str | Path | None, tensorboard: bool = True) -> None:
        self.folder = Path(folder) if folder is not None else None
        self.rows: list[dict[str, float]] = []
        self._tb = None
        if self.folder is not None and tensorboard and tensorboard_available():
            from torch.utils.tensorboard import SummaryWriter

            self._tb = SummaryWriter(str(self.folder / "tb"))

    def log(self, row: Mapping[str, float]) -> None:
        missing = [c for c in CORE_COLUMNS if c not in row]
        if missing:
            raise ValueError(f"progress row lacks {', '.join(missing)}")
        self.rows.append(dict(row))
        if self._tb is not None:
            step = int(row["env_steps"])
            for k, v in row.items():
                if isinstance(v, int | float) and math.isfinite(v):
                    self._tb.add_scalar(k, v, step)
        if self.folder is not None:
            write_text_atomic(self.folder / "progress.csv", rows_to_csv(self.rows))

    def close(self) -> None:
        if self._tb is not None:
            self._tb.close()


def rows_to_csv(rows: Sequence[Mapping[str, float]]) -> str:
    extra = sorted({k for r in rows for k in r} - set(CORE_COLUMNS))
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=[*CORE_COLUMNS, *extra], restval="", lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()


def read_progress(path: str | Path) -> list[dict[str, float]]:
    with open(path, newline="") as fh:
        return [{k: float(v) if v != "" else math.nan for k, v in r.items()} for r in csv.DictReader(fh)]
