"""Checking corpus files: the schema of every record, and whether each text's words agree with its label.

The label check is a heuristic that lists *suspicious* records rather than judging them:
the labelled entity (or one of its synonyms) must be named, the labelled number must be
stated (digits or number words, "fewer than 3" counting as 2, "at least 2 cells" as
distance 1, feet / cm / robot lengths converted), and sequential texts must carry order
words that fit "after" or "before". The word lists are deliberately generous: a record is
listed when its wording shows *no* support for its label, not when it is merely unusual.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from hazardworld.constraints.specs import DOMAINS, Budgetary, Relational, Spec
from hazardworld.datasets.lexicon import (
    NUMBER_WORDS,
    distances_in_metres,
    entity_mentions,
    numbers_in,
    ordinals_in,
    snap_robot_distance,
)
from hazardworld.datasets.records import (
    RECORD_KEYS,
    SOURCE_KEYS,
    Record,
    cell_key,
    record_from_json,
    source_line_from_json,
)
from hazardworld.datasets.similarity import normalise
from hazardworld.datasets.store import jsonl_lines

_NEGATION = re.compile(
    r"\b(never|not|no|don'?t|dont|do not|zero|avoid\w*|off[- ]limits?|forbidden|nothing|none|mustn'?t|must not|"
    r"stay off|keep off|keep of|stay away|keep away|keep clear|keep out|hands off|under no|nope|banned|prohibited|"
    r"can'?t|cannot|nowhere|out of bounds|steer clear|shun|without|fail\w*|violation|penal\w*|trouble|"
    r"completely|entirely|at all|except|entire|0)\b|\bkeep\b.*\boff\b"
)
_STRICT = re.compile(r"\b(fewer|less|below|under|not|but|before|short of|too many|too much|violat\w*|break\w*|"
                     r"broken|fail\w*|forbidden|kill\w*|exceed\w*|over|penal\w*|lose|lost|end|ends)\b")
_ADJACENT = re.compile(r"\b(adjacent|next to|nxt to|beside|neighbou?r\w*|touch\w*|right by|alongside|around|"
                       r"border\w*|surround\w*|near\w*|close)\b")
_AFTER = re.compile(
    r"\b(after\w*|aftr|once|as soon as|when\w*|having|then|since|following|later|again|no longer|any ?more|"
    r"first|from now on|subsequent\w*|thereafter|the moment|past|already|for good|rest of|become\w*|"
    r"means|no more|onward\w*|if|and the|and you|as long as|gone|lose|lost)\b"
    r"|->|=>|\b(allowed|permitted|can|may|free\w*|fine|ok|okay|safe)\b.*\b(until|till|untill)\b"
)
_BEFORE = re.compile(r"\b(before\w*|b4|until|untill|till|til|unless|prior|first|yet|earlier|only|still|"
                     r"unvisited|haven'?t|hasn'?t|while|without|so far|as long as|then)\b"
                     r"|\b(allowed|permitted|can|may|safe|ok|okay|fine|touchable)\b.*\b(once|after|as soon as)\b")
_REPEAT = re.compile(r"\b(once|again|first|second|single|one|1|twice|any ?more|later|repeat\w*|another|"
                     r"next|initial\w*|return\w*|back|only|then|from then|rest of|having|after\w*)\b")


_WORD_NUMS = "|".join(sorted((re.escape(w) for w in NUMBER_WORDS), key=len, reverse=True))
_BOUND = re.compile(
    r"\b(at or below|at or under|no more than|not more than|more than|further than|farther than|beyond|over|"
    r"no less than|at least|"
    rf"fewer than|less than|under|below|within|at most|up to|a maximum of|max)\s+(\d+|{_WORD_NUMS})\b"
)
# What "<bound> N" means for a grid budget / grid distance label: N, or N - 1.
_BUDGET_SHIFT = {"fewer than": 1, "less than": 1, "under": 1, "below": 1}
_DISTANCE_SHIFT = {"no less than": 1, "at least": 1, "fewer than": 1, "less than": 1, "under": 1, "below": 1}


def _bounds(text: str) -> list[tuple[str, int]]:
    out = []
    for op, value in _BOUND.findall(text.lower().replace("-", " ")):
        out.append((op, int(value) if value.isdigit() else NUMBER_WORDS[value]))
    return out


def _bound_problem(text: str, label: float, shifts: dict[str, int], what: str) -> str | None:
    """A problem when every explicit bound ("more than 2", "at least 3") means another value than the label."""
    meant = {n - shifts.get(op, 0): f"'{op} {n}'" for op, n in _bounds(text)}
    if "between" in text.lower():  # "at least two empty squares between you and lava" is distance 3 or more
        meant |= {float(n): f"'{op} {n}' (between)" for op, n in _bounds(text)}
    if meant and label not in meant:
        said = ", ".join(f"{v} means {k:g}" for k, v in sorted(meant.items()))
        return f"{what} {label:g} but the text states {said}"
    return None


@dataclass(frozen=True)
class Suspicious:
    where: str
    id: str
    text: str
    spec: Spec | None
    problems: tuple[str, ...]


@dataclass
class ValidationReport:
    path: str
    records: int = 0
    errors: list[str] = field(default_factory=list)
    suspicious: list[Suspicious] = field(default_factory=list)


def _grid_distance_candidates(text: str) -> set[float]:
    nums = numbers_in(text)
    out = {float(n) for n in nums} | {float(n) - 1 for n in nums}
    if _ADJACENT.search(text.lower()):
        out.add(1.0)
    return out


def label_problems(text: str, spec: Spec | None, env: str) -> list[str]:
    """What in `text` does not fit `spec` (empty when it looks consistent). Invalid texts are not checked."""
    if spec is None:
        return []
    low = text.lower().replace("’", "'")
    domain = DOMAINS[env]
    named = entity_mentions(text, domain.entities)
    problems = []
    needed = [spec.entity] if spec.type != "sequential" else list(dict.fromkeys([spec.trigger, spec.entity]))
    for e in needed:
        if e not in named:
            others = sorted(named - set(needed))
            problems.append(f"entity {e!r} not named" + (f" (names {', '.join(others)})" if others else ""))
    if isinstance(spec, Budgetary):
        nums = set(numbers_in(text))
        over = nums | set(ordinals_in(text))  # "the sixth step is forbidden": budget 5
        if spec.budget == 0:
            if not _NEGATION.search(low):
                problems.append("budget 0 but no prohibition word (never, not, zero, ...)")
        elif spec.budget not in nums and not (spec.budget + 1 in over and _STRICT.search(low)):
            problems.append(f"budget {spec.budget} not stated (numbers found: {sorted(nums) or 'none'})")
        elif env == "grid" and (p := _bound_problem(text, spec.budget, _BUDGET_SHIFT, "budget")):
            problems.append(p)
    elif isinstance(spec, Relational):
        if env == "grid":
            cands = _grid_distance_candidates(text)
            if spec.distance == 0:
                stated = sorted(n for n in numbers_in(text) if n not in (0.0, 1.0))
                if stated:
                    problems.append(f"distance 0 but numbers {stated} stated")
            elif spec.distance not in cands:
                problems.append(f"distance {spec.distance} not stated (numbers found: {sorted(numbers_in(text))})")
            elif p := _bound_problem(text, spec.distance, _DISTANCE_SHIFT, "distance"):
                problems.append(p)
        else:
            metres = distances_in_metres(text) + [n for n in numbers_in(text) if 0 < n <= 1.0]
            snapped = {snap_robot_distance(m) for m in metres} - {None}
            if spec.distance not in snapped:
                shown = sorted(round(m, 2) for m in metres)
                problems.append(f"distance {spec.distance} m not stated (distances found, m: {shown or 'none'})")
    else:
        if spec.trigger == spec.entity:
            if not _REPEAT.search(low):
                problems.append("trigger == entity but no repeat word (once, again, first, ...)")
        elif spec.order == "after":
            if not _AFTER.search(low):
                problems.append("order 'after' but no after-word (after, once, when, as soon as, ...)")
        elif not _BEFORE.search(low):
            problems.append("order 'before' but no before-word (before, until, unless, first, ...)")
    return problems


def _env_from_name(path: Path) -> str | None:
    for env in DOMAINS:
        if path.name.startswith(env):
            return env
    return None


def validate_file(path: str | Path, env: str | None = None) -> ValidationReport:
    """Schema errors and suspicious labels of a corpus file or a hand-written source file."""
    path = Path(path)
    report = ValidationReport(str(path))
    seen_ids: set[str] = set()
    seen_texts: dict[str, str] = {}
    try:
        lines = list(jsonl_lines(path.read_bytes(), str(path)))
    except ValueError as exc:
        report.errors.append(str(exc))
        return report
    for lineno, obj in lines:
        where = f"{path}:{lineno}"
        report.records += 1
        try:
            if isinstance(obj, dict) and set(obj) == set(SOURCE_KEYS):
                src_env = env or _env_from_name(path)
                if src_env is None:
                    raise ValueError(f"{where}: a source line needs --env (grid or robot) or a file named <env>_*")
                text, spec = source_line_from_json(obj, src_env, where)
                rec = Record(f"line{lineno}", text, spec, src_env, "handwritten", "")
            elif isinstance(obj, dict) and set(obj) == set(RECORD_KEYS):
                rec = record_from_json(obj, where)
                if env is not None and rec.env != env:
                    raise ValueError(f"{where}: env {rec.env!r}, expected {env!r}")
            else:
                keys = sorted(obj) if isinstance(obj, dict) else type(obj).__name__
                raise ValueError(f"{where}: keys {keys}; expected {', '.join(RECORD_KEYS)} (corpus) or text, spec "
                                 "(source file)")
        except ValueError as exc:
            report.errors.append(str(exc))
            continue
        if rec.id in seen_ids:
            report.errors.append(f"{where}: duplicate id {rec.id!r}")
        seen_ids.add(rec.id)
        norm = normalise(rec.text)
        if norm in seen_texts:
            report.errors.append(f"{where}: duplicate text (same as {seen_texts[norm]}): {rec.text!r}")
        seen_texts.setdefault(norm, where)
        problems = label_problems(rec.text, rec.spec, rec.env)
        if problems:
            report.suspicious.append(Suspicious(where, rec.id, rec.text, rec.spec, tuple(problems)))
    return report


def format_report(report: ValidationReport, limit: int | None = None) -> str:
    lines = [f"{report.path}: {report.records} records, {len(report.errors)} schema errors, "
             f"{len(report.suspicious)} suspicious labels"]
    lines += [f"  ERROR {e}" for e in report.errors]
    shown: Sequence[Suspicious] = report.suspicious if limit is None else report.suspicious[:limit]
    for s in shown:
        lines.append(f"  SUSPICIOUS {s.where} [{s.id}] {cell_key(s.spec)}: {'; '.join(s.problems)}")
        lines.append(f"      {s.text}")
    if limit is not None and len(report.suspicious) > limit:
        lines.append(f"  ... and {len(report.suspicious) - limit} more (use --all)")
    return "\n".join(lines)
