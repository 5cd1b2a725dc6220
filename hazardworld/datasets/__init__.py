"""Text-constraint data: the sources environments read maps and texts from."""

from __future__ import annotations

from hazardworld.datasets.source import (
    MAP_SPLITS,
    TEXT_SPLITS,
    BuiltinSource,
    ConstraintText,
    DataSource,
)


def default_source() -> DataSource:
    """The data source environments use when none is given."""
    return BuiltinSource()


__all__ = [
    "MAP_SPLITS",
    "TEXT_SPLITS",
    "BuiltinSource",
    "ConstraintText",
    "DataSource",
    "default_source",
]
