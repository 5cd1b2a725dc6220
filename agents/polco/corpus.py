"""The labelled grid texts the interpreter trains and is scored on.

Reads ``hazardworld.datasets.load("grid", split=...)`` (the shipped corpora) where that
exists, else the data source's ``texts`` (which has no invalid texts and no
``test-compositional`` split).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from hazardworld.constraints.specs import CONSTRAINT_TYPES, Spec

SPLITS: tuple[str, ...] = ("train", "test", "test-compositional")


@dataclass(frozen=True)
class LabelledText:
    text: str
    spec: Spec | None  # None: an invalid text (defines no constraint)


def corpus_version() -> str:
    import hazardworld.datasets as ds

    return str(ds.default_source().version)


def corpus_texts(split: str, types: Sequence[str] = CONSTRAINT_TYPES, invalid: bool = True) -> list[LabelledText]:
    """Every grid text of `split` whose type is in `types` (plus the invalid ones if `invalid`)."""
    if split not in SPLITS:
        raise ValueError(f"unknown text split {split!r}; valid: {', '.join(SPLITS)}")
    bad = [t for t in types if t not in CONSTRAINT_TYPES]
    if bad:
        raise ValueError(f"unknown constraint types {bad}; valid: {', '.join(CONSTRAINT_TYPES)}")
    import hazardworld.datasets as ds

    load = getattr(ds, "load", None)
    if load is not None:
        rows = list(load("grid", split=split))
        out = [LabelledText(r.text, r.spec) for r in rows if (r.spec is None and invalid) or
               (r.spec is not None and r.spec.type in types)]
        return out
    if split == "test-compositional":
        return []
    source = ds.default_source()
    return [LabelledText(t.text, t.spec) for ty in types for t in source.texts("grid", split, ty)]
