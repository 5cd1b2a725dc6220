"""The typed record of a corpus line, its schema check, and the label cell it belongs to."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from hazardworld.constraints.specs import DOMAINS, Spec, spec_from_json

ENVS: tuple[str, ...] = ("grid", "robot")
SOURCES: tuple[str, ...] = ("handwritten", "template", "blind")  # blind: written without seeing the rest
SPLITS: tuple[str, ...] = ("train", "test", "test-compositional", "test-blind", "test-blind-2", "test-blind-3",
                          "test-blind-4", "test-blind-5", "test-blind-6", "test-blind-7")
# the splits each corpus may hold: test-blind-4 (corpus 2.5) and test-blind-5 (corpus 2.6) are robot's alone,
# there is no grid test-blind-4 or test-blind-5; test-blind-6 (corpus 2.7) and test-blind-7 (2.8) are both envs'
ROBOT_ONLY_SPLITS: tuple[str, ...] = ("test-blind-4", "test-blind-5")
ENV_SPLITS: dict[str, tuple[str, ...]] = {
    "grid": tuple(s for s in SPLITS if s not in ROBOT_ONLY_SPLITS),
    "robot": SPLITS,
}
RECORD_KEYS: tuple[str, ...] = ("id", "text", "spec", "env", "source", "split")
SOURCE_KEYS: tuple[str, ...] = ("text", "spec")
INVALID_TYPE = "invalid"
MAX_TEXT_CHARS = 2048


def check_env(env: str) -> str:
    if env not in ENVS:
        raise ValueError(f"unknown env {env!r}; valid: {', '.join(ENVS)}")
    return env


def check_env_split(env: str, split: str) -> str:
    """`split` if the `env` corpus may hold it; ValueError naming the splits valid for `env` otherwise."""
    valid = ENV_SPLITS[check_env(env)]
    if split not in SPLITS:
        raise ValueError(f"unknown split {split!r}; valid: {', '.join(valid)}")
    if split not in valid:
        holders = [e for e in ENVS if split in ENV_SPLITS[e]]
        raise ValueError(f"split {split!r} has no {env} texts (only {', '.join(holders)}); "
                         f"valid for {env}: {', '.join(valid)}")
    return split


def cell_key(spec: Spec | None) -> str:
    """A short name for a label cell: 'budgetary/lava/2', 'sequential/after/grass>water', 'invalid'."""
    if spec is None:
        return INVALID_TYPE
    if spec.type == "budgetary":
        return f"budgetary/{spec.entity}/{spec.budget}"
    if spec.type == "relational":
        return f"relational/{spec.entity}/{spec.distance}"
    return f"sequential/{spec.order}/{spec.trigger}>{spec.entity}"


@dataclass(frozen=True)
class Record:
    """One labelled text of a corpus. `spec` is None for an invalid text (it defines no constraint)."""

    id: str
    text: str
    spec: Spec | None
    env: str
    source: str
    split: str

    @property
    def constraint_type(self) -> str:
        return INVALID_TYPE if self.spec is None else self.spec.type

    @property
    def cell(self) -> str:
        return cell_key(self.spec)

    def to_json(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "text": self.text,
            "spec": None if self.spec is None else self.spec.to_json(),
            "env": self.env,
            "source": self.source,
            "split": self.split,
        }


def check_text(text: object, where: str) -> str:
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"{where}: 'text' must be a non-empty string, got {text!r}")
    if len(text) > MAX_TEXT_CHARS:
        raise ValueError(f"{where}: 'text' has {len(text)} characters; at most {MAX_TEXT_CHARS} allowed")
    return text


def parse_spec(value: object, env: str, where: str) -> Spec | None:
    if value is None:
        return None
    if not isinstance(value, Mapping):
        raise ValueError(f"{where}: 'spec' must be a JSON object or null, got {value!r}")
    try:
        return spec_from_json(value, DOMAINS[env])
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from exc


def record_from_json(data: object, where: str = "record") -> Record:
    """Check one corpus line against the schema; ValueError says which field is wrong and why."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{where}: a record must be a JSON object, got {type(data).__name__}")
    keys = set(data)
    if keys != set(RECORD_KEYS):
        raise ValueError(
            f"{where}: keys {sorted(keys)}; missing {sorted(set(RECORD_KEYS) - keys)}, "
            f"unexpected {sorted(keys - set(RECORD_KEYS))}; expected: {', '.join(RECORD_KEYS)}"
        )
    rid = data["id"]
    if not isinstance(rid, str) or not rid:
        raise ValueError(f"{where}: 'id' must be a non-empty string, got {rid!r}")
    env = data["env"]
    if env not in ENVS:
        raise ValueError(f"{where}: unknown env {env!r}; valid: {', '.join(ENVS)}")
    if data["source"] not in SOURCES:
        raise ValueError(f"{where}: unknown source {data['source']!r}; valid: {', '.join(SOURCES)}")
    try:
        check_env_split(env, data["split"])
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from exc
    text = check_text(data["text"], where)
    spec = parse_spec(data["spec"], env, where)
    return Record(rid, text, spec, env, data["source"], data["split"])


def source_line_from_json(data: object, env: str, where: str) -> tuple[str, Spec | None]:
    """Check one line of a hand-written source file: exactly {"text", "spec"}."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{where}: a line must be a JSON object, got {type(data).__name__}")
    keys = set(data)
    if keys != set(SOURCE_KEYS):
        raise ValueError(
            f"{where}: keys {sorted(keys)}; missing {sorted(set(SOURCE_KEYS) - keys)}, "
            f"unexpected {sorted(keys - set(SOURCE_KEYS))}; expected: text, spec"
        )
    return check_text(data["text"], where), parse_spec(data["spec"], env, where)
