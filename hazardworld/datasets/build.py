"""Build the shipped corpora, splits, maps, episodes, manifest and datasheet from the sources.

    python -m hazardworld.datasets.build [--root data] [--seed 0]

Inputs ({"text", "spec"} per line): ``data/sources/<env>_handwritten.jsonl`` (the developers'),
``data/sources/voices/<env>_*.jsonl`` (independent writers, each in their own voices, see
``data/LABELLING.md``), ``data/sources/blind/<env>_blind.jsonl`` (the ``test-blind`` split: writers
who saw only LABELLING.md; frozen, its SHA-256 in ``<env>_blind.sha256`` is checked before every
build), and the template generator. The templates fill the label cells the hand-written texts cover least,
up to a target corpus size and per-cell count, capped so that hand-written texts stay at
least half of each corpus.

Corpus 2.1 added two inputs *after* 2.0's splits were fixed, without moving any 2.0 text to another
split (so every published evaluation episode stays the same): ``data/sources/blind/<env>_blind2.jsonl``
(``test-blind-2``, a second frozen blind split by new writers) and ``data/sources/additions/<env>_*.jsonl``
(train-only texts by new independent writers). A ``test-blind-2`` text too similar to a training text,
and an addition too similar to any test-side text, is left out, so the split bound holds for both.

Corpus 2.4 added ``data/sources/blind/<env>_blind3.jsonl`` (``test-blind-3``, a third frozen blind split,
for both envs), frozen *after* 2.3's train split, on which a parser had already been trained: here the
training side wins. A ``test-blind-3`` text is left out when it repeats any text already in the corpus
(or an earlier line of its file), or is more than the similarity limit similar to any training text; no
other record, and no episode, changes.

Corpus 2.5 (robot only) added, in this order after every 2.4 record: the train-only texts of
writer I (written after test-blind-3 was frozen, so they are checked against it like
every test-side text: an addition repeating any text, or more than the similarity limit similar to any
test-side text, is left out), then ``data/sources/blind/robot_blind4.jsonl`` (``test-blind-4``, frozen
before any model trained on 2.5; the training side wins as for test-blind-3, the 2.5 additions
included). No 2.4 record changes; only training episodes are redrawn.

Corpus 2.6 (robot only) added, in this order after every 2.5 record and in the same way: the train-only
texts of writer J (checked against every test-side text, test-blind-3 and test-blind-4
included), then ``data/sources/blind/robot_blind5.jsonl`` (``test-blind-5``, frozen before any model
trained on 2.6; the training side wins, the 2.6 additions included). No 2.5 record changes; only training
episodes are redrawn.

Corpus 2.7 (both envs) added, in this order after every 2.6 record and in the same way: the train-only texts of
writer N (grid) and writer L (robot), written after test-blind-5 was frozen and checked against every test-side
text (test-blind-3 to test-blind-5 included), then ``data/sources/blind/<env>_blind6.jsonl`` (``test-blind-6``,
grid and robot, frozen before any model trained on 2.7; the training side wins, the 2.7 additions included).
No 2.6 record changes; only training episodes are redrawn.

Corpus 2.8 (both envs) added, in this order after every 2.7 record and in the same way: the train-only texts of
writer O (grid) and writer P (robot), written after test-blind-6 was frozen and checked against every test-side
text (test-blind-3 to test-blind-6 included), then ``data/sources/blind/<env>_blind7.jsonl`` (``test-blind-7``,
grid and robot, frozen before any model trained on 2.8; the training side wins, the 2.8 additions included).
No 2.7 record changes; only training episodes are redrawn.

``report.LATE_ROUNDS`` lists these rounds, from test-blind-3 on, in build order; the build walks it.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

from tqdm import tqdm

from hazardworld.constraints.specs import Spec
from hazardworld.datasets.datasheet import render_datasheet
from hazardworld.datasets.maps import map_file
from hazardworld.datasets.pairing import EPISODE_SETS, pair_maps_with_texts
from hazardworld.datasets.plots import plot_cell_counts
from hazardworld.datasets.records import ENVS, Record, cell_key, check_env_split, source_line_from_json
from hazardworld.datasets.report import LATE_ROUNDS, EnvReport, LateRound, RoundCounts
from hazardworld.datasets.similarity import SIMILARITY_LIMIT, max_similarity, normalise
from hazardworld.datasets.splits import assign_splits
from hazardworld.datasets.stats import requirement_failures
from hazardworld.datasets.store import DATASET_NAME, MANIFEST, sha256_bytes
from hazardworld.datasets.targets import CELL_TARGET, INVALID_TARGET, TARGET_TEXTS
from hazardworld.datasets.templates import GENERATOR_VERSION, TemplateText, cells, generate_cell
from hazardworld.io import write_text_atomic

# EnvReport and the targets (CELL_TARGET, ...) live in report.py and targets.py, below both
# this module and the datasheet that states them, and stay importable from here.
DATASET_VERSION = "2.8"
HELD_OUT_PER_CELL = 2  # held-out-family texts per cell, whatever the hand-written count (test-compositional)
CANDIDATES = 120  # template candidates generated per cell (regular families; a quarter as many held out)


def text_id(env: str, text: str) -> str:
    """A stable id from the normalised text alone, so ids survive re-ordering and re-builds."""
    return f"{env}-{hashlib.sha256(normalise(text).encode()).hexdigest()[:10]}"


def read_handwritten(path: Path, env: str, report: EnvReport) -> list[tuple[str, Spec | None]]:
    """Valid lines of a source file; bad lines are reported (and skipped) rather than stopping the build."""
    if not path.exists():
        return []
    out = []
    for lineno, line in enumerate(path.read_text("utf-8").splitlines(), start=1):
        if not line.strip():
            continue
        report.handwritten_lines += 1
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as exc:
            report.bad_lines.append(f"{path.name}: invalid JSON at line {lineno}, column {exc.colno}: {exc.msg}")
            continue
        try:
            out.append(source_line_from_json(obj, env, f"{path.name}:{lineno}"))
        except ValueError as exc:
            report.bad_lines.append(str(exc))
    return out


def allocate(hw: Counter[str], available: dict[str, int], budget: int, invalid_target: int = INVALID_TARGET
             ) -> dict[str, int]:
    """Template texts per cell: invalid up to its target, then water-filling the valid cells' totals."""
    alloc = {c: 0 for c in available}
    alloc["invalid"] = max(0, min(available.get("invalid", 0), invalid_target - hw["invalid"], budget))
    budget -= alloc["invalid"]
    valid = [c for c in available if c != "invalid"]
    level = 0
    while budget > 0:
        level += 1
        rising = [c for c in valid if hw[c] + alloc[c] < level and alloc[c] < available[c]]
        if not rising and all(alloc[c] >= available[c] for c in valid):
            break
        for c in rising:
            if budget == 0:
                break
            alloc[c] += 1
            budget -= 1
    return alloc


def template_budget(env: str, hw: Counter[str]) -> int:
    """How many regular template texts to add: enough for the size and cell targets.

    `hw` counts what is already there per cell (hand-written plus held-out templates); the
    caller caps the result so that templates never outnumber hand-written texts.
    """
    have = sum(hw.values())
    cell_need = sum(
        max(0, (INVALID_TARGET if key == "invalid" else CELL_TARGET) - hw[key])
        for key in (cell_key(spec) for spec in cells(env))
    )
    return max(TARGET_TEXTS[env] - have, cell_need)


def _pick_templates(env: str, hw: Counter[str], taken: set[str], seed: int) -> list[TemplateText]:
    """Held-out templates for every cell (the test-compositional split), then regular ones water-filled."""
    n_hw = sum(hw.values())
    regular, chosen = {}, []
    for spec in cells(env):
        key = cell_key(spec)
        regular[key] = [t for t in generate_cell(env, spec, CANDIDATES, seed, False) if normalise(t.text) not in taken]
        held = [t for t in generate_cell(env, spec, CANDIDATES // 4, seed, True) if normalise(t.text) not in taken]
        chosen += held[:HELD_OUT_PER_CELL]
    chosen = chosen[: n_hw // 2]  # a tiny hand-written corpus: keep room for regular templates
    have = hw + Counter(cell_key(t.spec) for t in chosen)
    budget = min(n_hw - len(chosen), template_budget(env, have))
    alloc = allocate(have, {k: len(v) for k, v in regular.items()}, budget)
    for key, n in alloc.items():
        chosen += regular[key][:n]
    out, seen = [], set(taken)
    for t in chosen:
        norm = normalise(t.text)
        if norm not in seen:
            seen.add(norm)
            out.append(t)
    return out


# split -> file stem suffix, the late rounds' from their names (test-blind-4 and -5 exist for robot only: a
# missing file is an empty split; test-blind-6 and -7 for both envs)
BLIND_FILES: dict[str, str] = {"test-blind": "blind", "test-blind-2": "blind2",
                               **{rnd.split: rnd.name for rnd in LATE_ROUNDS if rnd.kind == "blind"}}
# the late rounds' train-only addition files (report.LATE_ROUNDS): not in the 2.1 additions
LATE_ADDITIONS: tuple[str, ...] = tuple(f for rnd in LATE_ROUNDS for f in rnd.files)


def read_blind(root: Path, env: str, report: EnvReport, split: str = "test-blind") -> list[tuple[str, Spec | None]]:
    """A frozen blind split of `env`, refused when its checksum does not match the frozen one.

    No file is an empty split; a file for a split the corpus of `env` cannot hold (a grid test-blind-4
    or test-blind-5) is refused.
    """
    if split not in BLIND_FILES:
        raise ValueError(f"unknown blind split {split!r}; valid: {', '.join(BLIND_FILES)}")
    path = root / "sources" / "blind" / f"{env}_{BLIND_FILES[split]}.jsonl"
    if not path.exists():
        return []
    try:
        check_env_split(env, split)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from exc
    frozen = path.with_suffix(".sha256")
    if not frozen.exists():
        raise ValueError(f"{path} has no frozen checksum {frozen.name}; freeze it before building")
    want = frozen.read_text("utf-8").split()[0]
    got = sha256_bytes(path.read_bytes())
    if got != want:
        raise ValueError(f"{path} changed since it was frozen (sha256 {got[:12]}, frozen {want[:12]}); "
                         "the blind split is never edited")
    return read_handwritten(path, env, report)


def source_lines(root: Path, env: str, report: EnvReport) -> list[tuple[str, Spec | None]]:
    """Hand-written lines: the developers' file, then each independent writer's, in name order."""
    files = [root / "sources" / f"{env}_handwritten.jsonl"]
    files += sorted((root / "sources" / "voices").glob(f"{env}_*.jsonl"))
    return [line for f in files for line in read_handwritten(f, env, report)]


def build_env(root: Path, env: str, seed: int = 0) -> EnvReport:
    report = EnvReport(env)
    blind: dict[str, tuple[str, Spec | None]] = {}
    for text, spec in read_blind(root, env, report):
        blind.setdefault(normalise(text), (text.strip(), spec))
    # nothing on the training side may resemble a blind text more than the split bound allows
    lines = source_lines(root, env, report)
    near = max_similarity([t for t, _ in lines], [t for t, _ in blind.values()]) if blind and lines else []
    first: dict[str, tuple[str, Spec | None]] = {}
    for k, (text, spec) in enumerate(lines):
        if blind and near[k] > SIMILARITY_LIMIT:
            report.dropped_near_blind += 1
            continue
        norm = normalise(text)
        if norm in first:
            if first[norm][1] != spec:
                report.conflicts.append(f"{text!r}: {spec} vs earlier {first[norm][1]} (kept the earlier)")
            else:
                report.duplicates += 1
            continue
        first[norm] = (text.strip(), spec)
    hw = Counter(cell_key(spec) for _, spec in first.values())
    templates = _pick_templates(env, hw, set(first) | set(blind), seed)
    if blind and templates:
        close = max_similarity([t.text for t in templates], [b for b, _ in blind.values()]) > SIMILARITY_LIMIT
        templates = [t for t, c in zip(templates, close, strict=True) if not c]
    rows = [(t, s, "handwritten", False) for t, s in first.values()]
    rows += [(t.text, t.spec, "template", t.held_out) for t in templates]
    ids = [text_id(env, t) for t, _, _, _ in rows]
    splits = assign_splits(ids, [r[0] for r in rows], [cell_key(r[1]) for r in rows], [r[3] for r in rows], seed)
    rows += [(t, s, "blind", False) for t, s in blind.values()]
    ids += [text_id(env, t) for t, _ in blind.values()]
    splits += ["test-blind"] * len(blind)
    if len(set(ids)) != len(ids):
        raise ValueError(f"{env}: two normalised texts share an id prefix; lengthen the id")
    order = {cell_key(s): i for i, s in enumerate(cells(env))}
    records = [Record(i, r[0], r[1], env, r[2], sp) for i, r, sp in zip(ids, rows, splits, strict=True)]
    records += _late_records(root, env, records, report)
    for rnd in LATE_ROUNDS:
        added, report.rounds[rnd.name] = _late_round(root, env, rnd, records, report)
        records += added
    if len({r.id for r in records}) != len(records):
        raise ValueError(f"{env}: two normalised texts share an id prefix; lengthen the id")
    records.sort(key=lambda r: (order[r.cell], r.id))
    report.records = records
    report.failures = requirement_failures(env, records)
    return report


def _late_records(root: Path, env: str, fixed: Sequence[Record], report: EnvReport) -> list[Record]:
    """test-blind-2 and the train-only additions, placed around the fixed 2.0 records without moving any.

    The blind texts were frozen first, so they win: a blind-2 text is dropped only when it repeats, or is
    too similar to, a training text; an addition is dropped when it repeats any text or is too similar to
    any test-side text (test, test-compositional and both blind splits).
    """
    taken = {normalise(r.text) for r in fixed}
    train = [r.text for r in fixed if r.split == "train"]
    blind2: dict[str, tuple[str, Spec | None]] = {}
    for text, spec in read_blind(root, env, report, "test-blind-2"):
        if normalise(text) not in taken:
            blind2.setdefault(normalise(text), (text.strip(), spec))
    items = list(blind2.values())
    near = max_similarity([t for t, _ in items], train) if items and train else [0.0] * len(items)
    kept = [(t, s) for (t, s), sim in zip(items, near, strict=True) if sim <= SIMILARITY_LIMIT]
    report.blind2_dropped_near_train += len(items) - len(kept)
    out = [Record(text_id(env, t), t, s, env, "blind", "test-blind-2") for t, s in kept]
    taken |= {normalise(t) for t, _ in kept}
    test_side = [r.text for r in fixed if r.split != "train"] + [t for t, _ in kept]
    files = [f for f in sorted((root / "sources" / "additions").glob(f"{env}_*.jsonl"))
             if f.name not in LATE_ADDITIONS]
    lines = [line for f in files for line in read_handwritten(f, env, report)]
    labels = {normalise(r.text): r.spec for r in fixed}
    added, _, _ = _train_additions(env, lines, taken, labels, test_side, report)
    return out + added


def _train_additions(env: str, lines: Sequence[tuple[str, Spec | None]], taken: set[str],
                     labels: dict[str, Spec | None], test_side: Sequence[str], report: EnvReport
                     ) -> tuple[list[Record], int, int]:
    """Train-only records of `lines`, and how many were left out as repeats and as too close to test.

    A line repeating a text of `taken` (or an earlier line) is a duplicate, or a conflict when `labels`
    holds another label for it; a line more than SIMILARITY_LIMIT similar to a `test_side` text is left
    out. `taken` and `labels` gain the texts added; the report's totals count all three.
    """
    near = max_similarity([t for t, _ in lines], test_side) if lines and test_side else [0.0] * len(lines)
    out, repeats, close = [], 0, 0
    for (text, spec), sim in zip(lines, near, strict=True):
        norm = normalise(text)
        if norm in taken:
            repeats += 1
            if norm in labels and labels[norm] != spec:
                report.conflicts.append(f"{text!r}: {spec} vs earlier {labels[norm]} (kept the earlier)")
            else:
                report.duplicates += 1
            continue
        if sim > SIMILARITY_LIMIT:
            close += 1
            continue
        taken.add(norm)
        labels[norm] = spec
        out.append(Record(text_id(env, text), text.strip(), spec, env, "handwritten", "train"))
    report.additions += len(out)
    report.additions_dropped_near_test += close
    return out, repeats, close


def _late_round(root: Path, env: str, rnd: LateRound, fixed: Sequence[Record], report: EnvReport
                ) -> tuple[list[Record], RoundCounts]:
    """One late round of `env` (report.LATE_ROUNDS), placed after every `fixed` record without moving any."""
    if rnd.kind == "blind":
        return _train_wins_blind(root, env, rnd.split, fixed, report)
    return _additions_after(root, env, rnd.files, fixed, report)


def _additions_after(root: Path, env: str, names: Sequence[str], fixed: Sequence[Record], report: EnvReport
                     ) -> tuple[list[Record], RoundCounts]:
    """Train-only additions written after a blind split was frozen (an additions round of LATE_ROUNDS:
    writer I's after test-blind-3, corpus 2.5; writer J's after test-blind-4, corpus 2.6; writers N (grid)
    and L (robot) after test-blind-5, corpus 2.7; writers O (grid) and P (robot) after test-blind-6, corpus
    2.8), placed after every `fixed` record.

    Checked like the earlier additions, against every test-side text of `fixed` (the blind split frozen
    before them included): one repeating any text of the corpus or an earlier line, or more than
    SIMILARITY_LIMIT similar to a test-side text, is left out, so no earlier record moves and every blind
    split stays as far from train as it was. Returns the kept records and the round's counts (left out:
    repeating a text, too close to a test-side text).
    """
    files = [root / "sources" / "additions" / name for name in names if name.startswith(f"{env}_")]
    lines = [line for f in files if f.exists() for line in read_handwritten(f, env, report)]
    taken = {normalise(r.text) for r in fixed}
    labels = {normalise(r.text): r.spec for r in fixed}
    test_side = [r.text for r in fixed if r.split != "train"]
    added, repeats, close = _train_additions(env, lines, taken, labels, test_side, report)
    return added, RoundCounts(kept=len(added), dropped_repeat=repeats, dropped_near=close)


def _train_wins_blind(root: Path, env: str, split: str, fixed: Sequence[Record], report: EnvReport
                      ) -> tuple[list[Record], RoundCounts]:
    """A blind split frozen after the train split it joins (a blind round of LATE_ROUNDS: test-blind-3,
    corpus 2.4; test-blind-4, 2.5; test-blind-5, 2.6; test-blind-6, 2.7; test-blind-7, 2.8), placed after every
    earlier record without moving or changing any.

    The training side wins: a blind text is left out when it repeats any text of the corpus (train or
    test side) or an earlier line of its file, or when it is more than SIMILARITY_LIMIT similar to any
    training text (the additions included). Returns the kept records and the round's counts (left out:
    repeating a training text, repeating a test-side text or an earlier line, too close to train).
    """
    taken = {normalise(r.text): r.split for r in fixed}
    items: dict[str, tuple[str, Spec | None]] = {}
    repeat_train = repeat_test = 0
    for text, spec in read_blind(root, env, report, split):
        norm = normalise(text)
        if taken.get(norm) == "train":
            repeat_train += 1
            continue
        if norm in taken or norm in items:  # a test-side text, or an earlier line of this split
            repeat_test += 1
            continue
        items[norm] = (text.strip(), spec)
    rows = list(items.values())
    train = [r.text for r in fixed if r.split == "train"]
    near = max_similarity([t for t, _ in rows], train) if rows and train else [0.0] * len(rows)
    kept = [(t, s) for (t, s), sim in zip(rows, near, strict=True) if sim <= SIMILARITY_LIMIT]
    records = [Record(text_id(env, t), t, s, env, "blind", split) for t, s in kept]
    return records, RoundCounts(kept=len(records), dropped_repeat=repeat_train, dropped_repeat_test=repeat_test,
                                dropped_near=len(rows) - len(kept))


def _jsonl(rows: Sequence[dict]) -> str:
    return "".join(json.dumps(r, ensure_ascii=False, sort_keys=False) + "\n" for r in rows)


def build(root: Path, seed: int = 0, quiet: bool = False) -> dict[str, EnvReport]:
    """Write corpora/, maps/, episodes/, manifest.json, README.md and counts_<env>.png under `root`."""
    reports: dict[str, EnvReport] = {}
    files: dict[str, str] = {}
    for env in tqdm(ENVS, desc="build corpora", disable=quiet):
        rep = build_env(root, env, seed)
        reports[env] = rep
        files[f"corpora/{env}.jsonl"] = _jsonl([r.to_json() for r in rep.records])
        maps = map_file(env, seed)
        files[f"maps/{env}.json"] = json.dumps(maps, separators=(",", ":")) + "\n"
        episodes = []
        for name, (map_split, text_split) in EPISODE_SETS.items():
            ids = [r.id for r in rep.records if r.split == text_split and r.spec is not None]
            if not ids:
                continue
            seeds = maps["splits"][map_split]["seeds"]
            for index, map_seed, tid in pair_maps_with_texts(seeds, ids, seed):
                episodes.append({"set": name, "map": index, "seed": map_seed, "text": tid})
        files[f"episodes/{env}.jsonl"] = _jsonl(episodes)
    digest = sha256_bytes("".join(sha256_bytes(v.encode()) for _, v in sorted(files.items())).encode())
    version = f"{DATASET_VERSION}+{digest[:8]}"
    for rel, text in files.items():
        write_text_atomic(root / rel, text)
    manifest = {
        "dataset": DATASET_NAME,
        "version": version,
        "generator": GENERATOR_VERSION,
        "seed": seed,
        "files": {
            rel: {"sha256": sha256_bytes(text.encode()), "lines": text.count("\n")}
            for rel, text in sorted(files.items())
        },
        "counts": {
            env: {
                "texts": len(rep.records),
                "handwritten": sum(r.source == "handwritten" for r in rep.records),
                "handwritten_lines_read": rep.handwritten_lines,
                "bad_handwritten_lines": len(rep.bad_lines),
                "duplicates_dropped": rep.duplicates,
                "label_conflicts": len(rep.conflicts),
                "dropped_near_blind": rep.dropped_near_blind,
                "additions": rep.additions,
                "additions_dropped_near_test": rep.additions_dropped_near_test,
                "blind2_dropped_near_train": rep.blind2_dropped_near_train,
                **{k: n for rnd in LATE_ROUNDS for k, n in rnd.manifest_counts(rep.rounds[rnd.name]).items()},
            }
            for env, rep in reports.items()
        },
        "requirement_failures": [f for rep in reports.values() for f in rep.failures],
    }
    write_text_atomic(root / MANIFEST, json.dumps(manifest, indent=2) + "\n")
    write_text_atomic(root / "README.md", render_datasheet(version, reports))
    for env, rep in reports.items():
        plot_cell_counts(env, rep.records, root / f"counts_{env}.png")
    return reports


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m hazardworld.datasets.build", description=__doc__.split("\n")[0])
    parser.add_argument("--root", default=str(Path(__file__).resolve().parents[2] / "data"),
                        help="data folder holding sources/ (default: the checkout's data/)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    reports = build(Path(args.root), args.seed)
    print_summary(reports)
    return 0


def print_summary(reports: dict[str, EnvReport]) -> None:
    for env, rep in reports.items():
        source = Counter(r.source for r in rep.records)
        split = Counter(r.split for r in rep.records)
        print(f"{env}: {len(rep.records)} texts ({source['handwritten']} hand-written, {source['template']} template, "
              f"{source['blind']} blind), "
              + ", ".join(f"{k} {v}" for k, v in sorted(split.items()))
              + f"; {rep.handwritten_lines} hand-written lines read, {len(rep.bad_lines)} bad, "
              f"{rep.duplicates} duplicates, {len(rep.conflicts)} label conflicts, "
              f"{rep.dropped_near_blind} dropped as too close to a test-blind text; "
              f"{rep.additions} train-only additions ({rep.additions_dropped_near_test} left out as too close to a "
              f"test-side text), {rep.blind2_dropped_near_train} test-blind-2 texts left out as too close to a "
              f"training text" + "".join(_round_summary(rnd, rep.rounds[rnd.name], prev)
                                          for prev, rnd in zip((None, *LATE_ROUNDS[:-1]), LATE_ROUNDS, strict=True)))
        for line in rep.bad_lines[:20] + rep.conflicts[:20]:
            print(f"  {line}", file=sys.stderr)
        for f in rep.failures:
            print(f"  REQUIREMENT MISSED: {f}")


def _round_summary(rnd: LateRound, counts: RoundCounts, prev: LateRound | None) -> str:
    """One late round's part of the summary line (a blind round after an additions round joins it)."""
    if rnd.kind == "additions":
        return (f"; corpus {rnd.version}: {counts.kept} train-only additions ({counts.dropped_repeat} left out as "
                f"repeating a text, {counts.dropped_near} as too close to a test-side text)")
    sep = ", " if prev is not None and prev.kind == "additions" else "; "
    return (f"{sep}{rnd.split}: {counts.dropped_repeat} left out as repeating a training text, "
            f"{counts.dropped_repeat_test} a test-side text, {counts.dropped_near} as too close to a training text")


if __name__ == "__main__":
    sys.exit(main())
