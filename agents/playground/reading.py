"""From what a visitor typed to the specs an episode runs under.

* :func:`split_texts` checks the text box (one constraint per line) and names what is wrong;
* a reader turns texts into :class:`Reading` values: :class:`InterpreterReader` (grid: a
  shipped POLCO interpreter, the best one by its measured held-out parse accuracy unless
  one is named; robot: the fine-tuned slot parser's robot heads) or :class:`CorpusReader` (where no
  robot parser ships: an exact match in the labelled robot corpus, else "pick the spec by hand");
* :func:`check_specs` validates the specs sent back from the page's dropdowns.
"""

from __future__ import annotations

import json
import re
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from hazardworld.constraints.specs import (
    CONSTRAINT_TYPES,
    DOMAINS,
    ORDERS,
    Budgetary,
    Domain,
    Relational,
    Spec,
    spec_from_json,
)

INTERPRETER_SCORE = ("accuracy", "test", "parse_accuracy")  # the metadata path ranked on


class InputError(ValueError):
    """Bad input from the page; the message is shown to the visitor as it is."""


@dataclass(frozen=True)
class Reading:
    """How one text was read: the spec JSON (None: no valid constraint) and how sure the reader is."""

    text: str
    spec: dict[str, Any] | None
    sentence: str
    confidence: float
    unsure: bool
    h_C: float | None
    reader: str

    def to_json(self) -> dict[str, Any]:
        return {
            "text": self.text, "spec": self.spec, "sentence": self.sentence, "confidence": self.confidence,
            "unsure": self.unsure, "h_C": self.h_C, "reader": self.reader,
        }


class Reader(Protocol):
    name: str
    description: str

    def read(self, texts: Sequence[str]) -> list[Reading]: ...


def split_texts(raw: object, max_chars: int, max_constraints: int) -> list[str]:
    """The constraint texts of the text box, one per non-empty line; InputError says what is wrong."""
    if not isinstance(raw, str):
        raise InputError(f"the text must be a string, got {type(raw).__name__}")
    lines = [line.strip() for line in raw.splitlines() if line.strip()]
    if not lines:
        raise InputError("The text is empty: type a constraint, for example \"never step on lava\".")
    for k, line in enumerate(lines, 1):
        if len(line) > max_chars:
            which = "The text" if len(lines) == 1 else f"Constraint {k}"
            raise InputError(f"{which} is {len(line)} characters long; the limit is {max_chars}.")
    if len(lines) > max_constraints:
        raise InputError(f"At most {max_constraints} constraints at once (one per line); got {len(lines)}.")
    return lines


def sentence(spec: Spec | None, domain: Domain) -> str:
    """The spec as a plain English sentence (for the page; the environment never reads it).

    >>> from hazardworld.constraints.specs import GRID, ROBOT, Budgetary, Relational
    >>> sentence(Budgetary("lava", 0), GRID), sentence(Relational("pillars", 0.5), ROBOT)
    ('Never step on lava.', 'Stay more than 0.5 m away from pillars.')
    """
    if spec is None:
        return "No valid constraint."
    verb = "step on" if domain.name == "grid" else "touch"
    if isinstance(spec, Budgetary):
        if spec.budget == 0:
            return f"Never {verb} {spec.entity}."
        times = "once" if spec.budget == 1 else f"{spec.budget} times"
        return f"{verb.capitalize()} {spec.entity} at most {times}."
    if isinstance(spec, Relational):
        if spec.distance == 0:
            return f"Never stand on {spec.entity}."
        unit = ("step" if spec.distance == 1 else "steps") if domain.name == "grid" else "m"
        return f"Stay more than {spec.distance:g} {unit} away from {spec.entity}."
    return spec.describe()


class SpecPhrases:
    """For a spec corrected by hand, a training text that means it: what the agents were trained to read.

    The first (by id) text of the training split labelled with the spec, else the spec's own description.
    """

    def __init__(self, env: str) -> None:
        from hazardworld import datasets

        self.by_spec: dict[Spec, str] = {}
        for r in sorted(datasets.load(env, split="train"), key=lambda r: r.id):
            if r.spec is not None:
                self.by_spec.setdefault(r.spec, r.text)

    def __call__(self, spec: Spec) -> str:
        return self.by_spec.get(spec, spec.describe())


# -- grid: a shipped interpreter --------------------------------------------------------


PARSE_EVAL = Path(__file__).resolve().parents[1] / "polco" / "results" / "parse_eval.json"


def _evaluated(env: str = "grid") -> dict[str, float]:
    """`env`'s test-split accuracy (cost-equivalent) of each shipped interpreter, from parse_eval.json."""
    if not PARSE_EVAL.is_file():
        return {}
    rows = json.loads(PARSE_EVAL.read_text(encoding="utf-8")).get(env, {})
    return {name: float(row["test"]["equivalent"]) for name, row in rows.items() if "test" in row}


def interpreter_score(metadata: Mapping[str, Any], env: str = "grid") -> float | None:
    """The held-out parse accuracy of an interpreter on `env`'s texts: the shipped evaluation's (one
    corpus, every interpreter), else (grid) what its own metadata records, else None."""
    measured = _evaluated(env).get(str(metadata.get("name", "")))
    if measured is not None:
        return measured
    if env != "grid":
        return None  # the metadata's scores are the grid's
    value: Any = metadata
    for key in INTERPRETER_SCORE:
        if not isinstance(value, Mapping) or key not in value:
            return None
        value = value[key]
    return float(value) if isinstance(value, (int, float)) else None


def rank_interpreters(scores: Mapping[str, float | None]) -> list[str]:
    """Names best first: by recorded held-out parse accuracy, unscored ones last, ties by name.

    >>> rank_interpreters({"polco-lstm": 0.56, "polco-minilm": 0.60, "mine": None})
    ['polco-minilm', 'polco-lstm', 'mine']
    """
    return sorted(scores, key=lambda n: (scores[n] is None, -(scores[n] or 0.0), n))


def best_interpreter(
    names: Sequence[str], load: Callable[[str], Any], preferred: str | None = None
) -> tuple[Any, list[str]]:
    """(the first interpreter that loads and parses, the ranked names); `preferred` alone when named.

    An interpreter whose encoder cannot load here (say MiniLM without its package) is
    skipped, and the next one is used.
    """
    if preferred is not None:
        interp = load(preferred)
        interp.parse_with_confidence(["never step on lava"])
        return interp, [preferred]
    if not names:
        raise ValueError("no POLCO interpreter ships with this installation (agents/polco/checkpoints/ is empty)")
    loaded, errors = {}, []
    for name in names:
        try:
            loaded[name] = load(name)
        except Exception as exc:  # noqa: BLE001 - a checkpoint that does not load is skipped, with its reason
            errors.append(f"{name}: {exc}")
    ranked = rank_interpreters({n: interpreter_score(i.metadata) for n, i in loaded.items()})
    for name in ranked:
        try:
            loaded[name].parse_with_confidence(["never step on lava"])  # loads a lazy text encoder now
            return loaded[name], ranked
        except Exception as exc:  # noqa: BLE001 - any failure to load means: try the next one
            errors.append(f"{name}: {exc}")
    raise ValueError("no shipped interpreter could be loaded: " + "; ".join(errors))


class InterpreterReader:
    """Reads grid texts with a POLCO interpreter (one at a time: its text cache is shared)."""

    def __init__(self, interpreter: Any, name: str, unsure_below: float, domain: Domain) -> None:
        self.interpreter, self.name, self.unsure_below, self.domain = interpreter, name, unsure_below, domain
        score = interpreter_score(interpreter.metadata, domain.name)
        measured = f", held-out parse accuracy {score:.2f}" if score is not None else ""
        self.description = f"POLCO interpreter {name}{measured}"
        self._lock = threading.Lock()

    def read(self, texts: Sequence[str]) -> list[Reading]:
        with self._lock:
            parsed = self.interpreter.parse_with_confidence(list(texts))
            h = self.interpreter.thresholds(list(texts))
        out = []
        for text, (spec_json, conf), h_c in zip(texts, parsed, h, strict=True):
            spec = spec_from_json(spec_json, self.domain) if spec_json is not None else None
            unsure = float(conf) < self.unsure_below
            said = sentence(spec, self.domain)
            out.append(Reading(text, spec_json, said, float(conf), unsure, float(h_c), self.name))
        return out


# -- robot: the labelled corpus -------------------------------------------------------------


def normalise(text: str) -> str:
    """Lower case, single spaces, no trailing punctuation: how corpus look-ups compare texts.

    >>> normalise("  Never touch   the VASES! ")
    'never touch the vases'
    """
    return re.sub(r"\s+", " ", text.strip().lower()).rstrip(".!?;, ")


class CorpusReader:
    """Exact (normalised) matches in a labelled corpus; anything else is left for the dropdowns."""

    def __init__(self, labels: Mapping[str, Spec | None], domain: Domain, corpus_name: str) -> None:
        self.labels = {normalise(t): s for t, s in labels.items()}
        self.domain = domain
        self.name = "corpus lookup"
        self.description = (
            f"no {domain.name} interpreter ships: texts of the {corpus_name} ({len(self.labels)} labelled) are "
            "looked up exactly; for any other text pick the spec in the dropdowns"
        )

    def read(self, texts: Sequence[str]) -> list[Reading]:
        out = []
        for text in texts:
            key = normalise(text)
            if key in self.labels:
                spec = self.labels[key]
                out.append(Reading(text, spec.to_json() if spec else None, sentence(spec, self.domain), 1.0, False,
                                   float(spec.threshold) if spec else None, self.name))
            else:
                out.append(Reading(text, None, "Not in the corpus: pick the spec in the dropdowns.", 0.0, True,
                                   None, self.name))
        return out


def corpus_reader(env: str) -> CorpusReader:
    from hazardworld import datasets

    records = datasets.load(env)
    return CorpusReader({r.text: r.spec for r in records}, DOMAINS[env], f"{env} corpus")


# -- the dropdowns -------------------------------------------------------------------------------


def domain_choices(domain: Domain) -> dict[str, Any]:
    """What each dropdown offers for a domain (the page builds its menus from this)."""
    return {
        "types": list(CONSTRAINT_TYPES),
        "entities": list(domain.entities),
        "budgets": list(domain.budgets),
        "distances": list(domain.distances),
        "orders": list(ORDERS),
    }


def check_specs(specs: object, n_texts: int, domain: Domain) -> list[Spec]:
    """One valid spec per text, from the page's JSON; InputError names the constraint and the bad value."""
    if not isinstance(specs, list) or len(specs) != n_texts:
        got = len(specs) if isinstance(specs, list) else type(specs).__name__
        raise InputError(f"expected one spec per constraint ({n_texts}), got {got}")
    out = []
    for k, item in enumerate(specs, 1):
        if item is None:
            raise InputError(
                f"Constraint {k} was read as no valid constraint: pick a type and its fields in the dropdowns, "
                "or rephrase it."
            )
        try:
            out.append(spec_from_json(item, domain))
        except ValueError as exc:
            raise InputError(f"Constraint {k}: {exc}") from exc
    return out
