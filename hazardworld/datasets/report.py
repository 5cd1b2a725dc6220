"""What building one corpus produced and ran into: the build fills it, the datasheet and summary read it.

The late rounds (``LATE_ROUNDS``) are the corpus rounds placed after every earlier record without moving
any: a blind split frozen after the train split it joins (the training side wins), or train-only
additions written after a blind split was frozen (checked against every test-side text). The build walks
them in order; the manifest, the datasheet and the summary render each from its `RoundCounts`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from hazardworld.datasets.records import Record


@dataclass(frozen=True)
class LateRound:
    """One late corpus round: ``kind="blind"`` names its `split` (its file is
    ``sources/blind/<env>_<name>.jsonl``); ``kind="additions"`` names its `files` (under
    ``sources/additions/``, each ``<env>_*.jsonl``) and the corpus `version` they joined."""

    kind: Literal["blind", "additions"]
    split: str = ""
    files: tuple[str, ...] = ()
    version: str = ""

    @property
    def name(self) -> str:
        """Its key in `EnvReport.rounds`, the manifest's count prefix and the datasheet's slot:
        ``blind3`` for test-blind-3, ``additions_2_5`` for the additions of corpus 2.5."""
        if self.kind == "blind":
            return self.split.removeprefix("test-").replace("-", "")
        return "additions_" + self.version.replace(".", "_")

    def manifest_counts(self, counts: RoundCounts) -> dict[str, int]:
        """The manifest's counts of this round, under their published names."""
        if self.kind == "blind":
            return {f"{self.name}_dropped_repeat_train": counts.dropped_repeat,
                    f"{self.name}_dropped_repeat_test": counts.dropped_repeat_test,
                    f"{self.name}_dropped_near_train": counts.dropped_near}
        return {self.name: counts.kept, f"{self.name}_dropped_repeat": counts.dropped_repeat,
                f"{self.name}_dropped_near_test": counts.dropped_near}


# In build order, each after every earlier record. The next round is one more entry (and its source file).
LATE_ROUNDS: tuple[LateRound, ...] = (
    LateRound("blind", split="test-blind-3"),  # corpus 2.4, both envs; frozen after 2.3's train split
    # written after test-blind-3 was frozen, so checked against it: no test-blind-3 text drops or moves
    LateRound("additions", files=("robot_writer_i.jsonl",), version="2.5"),
    LateRound("blind", split="test-blind-4"),  # corpus 2.5, robot only; frozen before 2.5's training
    # written after test-blind-4 was frozen, checked against it (and test-blind-3)
    LateRound("additions", files=("robot_writer_j.jsonl",), version="2.6"),
    LateRound("blind", split="test-blind-5"),  # corpus 2.6, robot only; frozen before 2.6's training
    # written after test-blind-5 was frozen, checked against every test-side split (test-blind-3 to -5 included)
    LateRound("additions", files=("grid_writer_n.jsonl", "robot_writer_l.jsonl"), version="2.7"),
    LateRound("blind", split="test-blind-6"),  # corpus 2.7, both envs; frozen before 2.7's training
    # written after test-blind-6 was frozen, checked against every test-side split (test-blind-3 to -6 included)
    LateRound("additions", files=("grid_writer_o.jsonl", "robot_writer_p.jsonl"), version="2.8"),
    LateRound("blind", split="test-blind-7"),  # corpus 2.8, both envs; frozen before 2.8's training
)


@dataclass(frozen=True)
class RoundCounts:
    """What one late round added to a corpus and left out (a repeat is also in duplicates or conflicts
    for an additions round)."""

    kept: int = 0
    dropped_repeat: int = 0  # repeating a text already there (a blind round: a training text)
    dropped_repeat_test: int = 0  # a blind round: repeating a test-side text or an earlier line of its file
    dropped_near: int = 0  # too similar to the other side: a blind round to train, additions to the test side


@dataclass
class EnvReport:
    env: str
    handwritten_lines: int = 0
    bad_lines: list[str] = field(default_factory=list)
    duplicates: int = 0
    conflicts: list[str] = field(default_factory=list)
    records: list[Record] = field(default_factory=list)
    failures: list[str] = field(default_factory=list)
    dropped_near_blind: int = 0  # hand-written texts left out: too similar to a blind text
    additions: int = 0  # train-only texts added after the 2.0 splits were fixed (the late rounds' too)
    additions_dropped_near_test: int = 0  # additions left out: too similar to a test-side text (likewise)
    blind2_dropped_near_train: int = 0  # test-blind-2 texts left out: too similar to a training text
    rounds: dict[str, RoundCounts] = field(default_factory=dict)  # LateRound.name -> its counts, in build order
