"""The shipped corpora: schema of every record, coverage minimums, provenance share, label check."""

from __future__ import annotations

import json
from collections import Counter

import pytest

import hazardworld.datasets as hd
from hazardworld.constraints.specs import DOMAINS, all_specs
from hazardworld.datasets.records import RECORD_KEYS, cell_key, record_from_json
from hazardworld.datasets.stats import MIN_INVALID, MIN_PER_CELL, MIN_TEXTS, requirement_failures
from hazardworld.datasets.store import data_root
from hazardworld.datasets.validate import label_problems, validate_file

ENVS = ("grid", "robot")


@pytest.mark.parametrize("env", ENVS)
def test_every_record_matches_the_schema(env):
    path = data_root() / "corpora" / f"{env}.jsonl"
    lines = path.read_text("utf-8").splitlines()
    assert len(lines) >= MIN_TEXTS[env]
    for i, line in enumerate(lines, start=1):
        obj = json.loads(line)
        assert list(obj) == list(RECORD_KEYS)
        rec = record_from_json(obj, f"{path}:{i}")
        assert rec.env == env and rec.id.startswith(f"{env}-")
    report = validate_file(path)
    assert report.records == len(lines) and report.errors == []


@pytest.mark.parametrize("env", ENVS)
def test_coverage_minimums_per_cell(env):
    records = hd.load(env)
    counts = Counter(r.cell for r in records)
    for spec in all_specs(DOMAINS[env]):
        assert counts[cell_key(spec)] >= MIN_PER_CELL, cell_key(spec)
    assert counts["invalid"] >= MIN_INVALID
    assert len({r.text for r in records}) == len(records) >= MIN_TEXTS[env]
    assert requirement_failures(env, records) == []


@pytest.mark.parametrize("env", ENVS)
def test_handwritten_share_is_at_least_half(env):
    records = hd.load(env)
    hw = sum(r.source == "handwritten" for r in records)
    assert hw / len(records) >= 0.5
    assert {r.source for r in records} == {"handwritten", "template", "blind"}
    assert {r.split for r in records if r.source == "blind"} <= {"test-blind", "test-blind-2", "test-blind-3",
                                                                 "test-blind-4", "test-blind-5", "test-blind-6",
                                                                 "test-blind-7"}


@pytest.mark.parametrize("env", ENVS)
def test_training_split_is_large_and_written_in_many_voices(env):
    train = hd.load(env, split="train")
    assert len(train) >= 5000
    assert sum(r.source == "handwritten" for r in train) / len(train) >= 0.9
    assert sum(r.spec is None for r in train) / len(train) >= 0.08  # invalid texts grow in proportion
    lengths = [len(r.text.split()) for r in train]
    assert min(lengths) <= 3 and max(lengths) >= 30


@pytest.mark.parametrize("env", ENVS)
def test_blind_split_is_frozen_large_and_far_from_train(env):
    from hazardworld.datasets.similarity import SIMILARITY_LIMIT, max_similarity
    from hazardworld.datasets.store import sha256_bytes

    blind = hd.load(env, split="test-blind")
    assert len(blind) >= 400 and {r.source for r in blind} == {"blind"}
    src = data_root() / "sources" / "blind" / f"{env}_blind.jsonl"
    frozen = src.with_suffix(".sha256").read_text().split()[0]
    assert sha256_bytes(src.read_bytes()) == frozen
    assert len(blind) == len(src.read_text("utf-8").splitlines())  # every blind line kept
    train = [r.text for r in hd.load(env, split="train")]
    assert max_similarity([r.text for r in blind], train).max() <= SIMILARITY_LIMIT
    assert not {r.text for r in blind} & set(train)


def test_second_grid_blind_split_is_frozen_and_far_from_every_training_text():
    """test-blind-2 (corpus 2.1): frozen, at least 400 texts, no training text near it, and the
    train-only additions sit far from every test-side split."""
    from hazardworld.datasets.similarity import SIMILARITY_LIMIT, max_similarity, normalise
    from hazardworld.datasets.store import sha256_bytes

    blind2 = hd.load("grid", split="test-blind-2")
    assert len(blind2) >= 400 and {r.source for r in blind2} == {"blind"}
    src = data_root() / "sources" / "blind" / "grid_blind2.jsonl"
    assert sha256_bytes(src.read_bytes()) == src.with_suffix(".sha256").read_text().split()[0]
    train = hd.load("grid", split="train")
    assert max_similarity([r.text for r in blind2], [r.text for r in train]).max() <= SIMILARITY_LIMIT
    test_side = [r.text for r in hd.load("grid") if r.split != "train"]
    additions = {normalise(json.loads(line)["text"]) for f in (data_root() / "sources" / "additions").glob("grid_*")
                 for line in f.read_text("utf-8").splitlines()}
    added = [r.text for r in train if normalise(r.text) in additions]
    assert len(added) >= 2000
    assert max_similarity(added, test_side).max() <= SIMILARITY_LIMIT


BLIND3_SIZES = {"grid": 470, "robot": 504}  # of 520 lines each, after the drops of corpus 2.4


@pytest.mark.parametrize("env", ENVS)
def test_third_blind_split_is_frozen_and_leaves_train_alone(env):
    """test-blind-3 (corpus 2.4, both envs): frozen, at least 400 texts, none repeating any other text
    of the corpus and none more than the limit similar to a training text (the training side wins)."""
    from hazardworld.datasets.similarity import SIMILARITY_LIMIT, max_similarity, normalise
    from hazardworld.datasets.store import sha256_bytes

    blind3 = hd.load(env, split="test-blind-3")
    assert len(blind3) == BLIND3_SIZES[env] >= 400 and {r.source for r in blind3} == {"blind"}
    src = data_root() / "sources" / "blind" / f"{env}_blind3.jsonl"
    assert sha256_bytes(src.read_bytes()) == src.with_suffix(".sha256").read_text().split()[0]
    lines = {normalise(json.loads(line)["text"]) for line in src.read_text("utf-8").splitlines()}
    assert {normalise(r.text) for r in blind3} <= lines
    train = [r.text for r in hd.load(env, split="train")]
    assert max_similarity([r.text for r in blind3], train).max() <= SIMILARITY_LIMIT
    others = {normalise(r.text) for r in hd.load(env) if r.split != "test-blind-3"}
    assert not {normalise(r.text) for r in blind3} & others


# robot-only blind rounds: split -> (source file, count after the drops, SHA-256 frozen with, drops or None)
ROBOT_BLIND_ROUNDS = {
    # corpus 2.5, of 520 lines: 1 repeats a test-blind-3 text, 1 near train; frozen in b53a21d
    "test-blind-4": ("robot_blind4.jsonl", 518,
                     "44b056977592bd2d904059565b1600a035cc60fc7b8ddc2e0457723096c4c74c", None),
    # corpus 2.6, of 520 lines: 1 repeats a test-blind-3 text, 2 near train; frozen in e0cb86d
    "test-blind-5": ("robot_blind5.jsonl", 517,
                     "2e75337a66e4920bbbcd11d7527baa740906cb954b0d64ea50e132b8d66659a3", ("blind5", (0, 1, 2))),
}


@pytest.mark.parametrize("split", sorted(ROBOT_BLIND_ROUNDS))
def test_robot_only_blind_split_is_frozen_and_leaves_train_alone(split):
    """test-blind-4 (corpus 2.5) and test-blind-5 (2.6), robot only: each loads with its count, its source file
    still has the SHA-256 it was frozen with, none of its texts repeats another text or is near a training
    text (the later writers' included), and grid refuses it, naming grid's splits."""
    from hazardworld.datasets.similarity import SIMILARITY_LIMIT, max_similarity, normalise
    from hazardworld.datasets.store import sha256_bytes

    filename, size, sha256, drops = ROBOT_BLIND_ROUNDS[split]
    blind = hd.load("robot", split=split)
    assert len(blind) == size and {r.source for r in blind} == {"blind"}
    src = data_root() / "sources" / "blind" / filename
    assert sha256_bytes(src.read_bytes()) == src.with_suffix(".sha256").read_text().split()[0] == sha256
    lines = {normalise(json.loads(line)["text"]) for line in src.read_text("utf-8").splitlines()}
    assert {normalise(r.text) for r in blind} <= lines
    train = [r.text for r in hd.load("robot", split="train")]
    assert max_similarity([r.text for r in blind], train).max() <= SIMILARITY_LIMIT
    others = {normalise(r.text) for r in hd.load("robot") if r.split != split}
    assert not {normalise(r.text) for r in blind} & others
    if drops is not None:
        name, expected = drops
        counts = json.loads((data_root() / "manifest.json").read_text())["counts"]["robot"]
        assert tuple(counts[f"{name}_dropped_{k}"] for k in ("repeat_train", "repeat_test", "near_train")) == expected
    with pytest.raises(ValueError, match=rf"split '{split}' has no grid texts \(only robot\); valid for grid: "
                                         r"train, test, test-compositional, test-blind, test-blind-2, test-blind-3, "
                                         r"test-blind-6, test-blind-7$"):
        hd.load("grid", split=split)
    assert split not in {r.split for r in hd.load("grid")}
    with pytest.raises(ValueError, match="has no grid texts"):
        hd.default_source().texts("grid", split, "budgetary")


def _writer_additions(filename: str, env: str = "robot") -> tuple[list[dict], tuple, list]:
    """A writer's source lines, the corpus of `env`, and the corpus records holding those texts; every one
    of those records carries the label the writer gave it."""
    from hazardworld.datasets.similarity import normalise

    src = data_root() / "sources" / "additions" / filename
    lines = [json.loads(line) for line in src.read_text("utf-8").splitlines()]
    label = {normalise(line["text"]): line["spec"] for line in lines}
    records = hd.load(env)
    mine = [r for r in records if normalise(r.text) in label]
    assert all((None if r.spec is None else r.spec.to_json()) == label[normalise(r.text)] for r in mine)
    return lines, records, mine


def _assert_round_counts_and_far_from_the_test_side(env, version, records, mine, counts):
    """The manifest's counts of the additions round `version` for env are counts (added, left out as a repeat,
    left out as too close to a test-side text), and no training record of the writer's (mine) is more than the
    limit similar to a test-side text of the corpus (records)."""
    from hazardworld.datasets.similarity import SIMILARITY_LIMIT, max_similarity

    key = f"additions_{version.replace('.', '_')}"
    manifest = json.loads((data_root() / "manifest.json").read_text())["counts"][env]
    assert (manifest[key], manifest[f"{key}_dropped_repeat"], manifest[f"{key}_dropped_near_test"]) == counts
    test_side = [r.text for r in records if r.split != "train"]
    assert max_similarity([r.text for r in mine if r.split == "train"], test_side).max() <= SIMILARITY_LIMIT


def test_writer_i_additions_are_robot_train_only_and_far_from_every_test_side_text():
    """Corpus 2.5: writer I's texts are in robot train only (798 of 800: 2 repeat a training text), each
    with the label writer I gave it, none more than the limit similar to any test-side text."""
    from hazardworld.datasets.similarity import SIMILARITY_LIMIT, max_similarity

    lines, records, mine = _writer_additions("robot_writer_i.jsonl")
    assert len(lines) == 800 and sum(line["spec"] is None for line in lines) == 280
    assert len(mine) == 800 and {r.split for r in mine} == {"train"}
    assert hd.corpus("robot").version.startswith("2.8+")
    assert json.loads((data_root() / "manifest.json").read_text())["counts"]["robot"]["additions_2_5"] == 798
    test_side = [r.text for r in records if r.split != "train"]
    assert max_similarity([r.text for r in mine], test_side).max() <= SIMILARITY_LIMIT


def test_writer_j_additions_are_robot_train_only_and_far_from_every_test_side_text():
    """Corpus 2.6: writer J's texts are added to robot train only, each with the label writer J gave it, none
    more than the limit similar to any test-side text (test-blind-3, -4 and -5 included). 696 of 700 are
    added: 1 repeats a training text, 1 a test-blind text (same labels; that record stays in test-blind),
    1 is too close to a test-blind-3 text and 1 to a test-blind-4 text (left out, the blind texts kept)."""
    lines, records, mine = _writer_additions("robot_writer_j.jsonl")
    assert len(lines) == 700 and sum(line["spec"] is None for line in lines) == 300
    assert len(mine) == 698 and Counter(r.split for r in mine) == {"train": 697, "test-blind": 1}
    assert hd.corpus("robot").version.startswith("2.8+")
    _assert_round_counts_and_far_from_the_test_side("robot", "2.6", records, mine, (696, 2, 2))


def test_writer_l_additions_are_robot_train_only_and_far_from_every_test_side_text():
    """Corpus 2.7: writer L's texts are added to robot train only, each with the label writer L gave it, none
    more than the limit similar to any test-side text (test-blind-3 to -6 included). 798 of 800 are added:
    none repeats a text; 1 is too close to a test-blind text and 1 to a test-blind-5 text (left out, the
    blind texts kept: test-blind-5 still holds all 517)."""
    lines, records, mine = _writer_additions("robot_writer_l.jsonl")
    assert len(lines) == 800 and sum(line["spec"] is None for line in lines) == 330
    assert len(mine) == 798 and {r.split for r in mine} == {"train"}
    _assert_round_counts_and_far_from_the_test_side("robot", "2.7", records, mine, (798, 0, 2))
    assert len(hd.load("robot", split="test-blind-5")) == ROBOT_BLIND_ROUNDS["test-blind-5"][1]


def test_writer_n_additions_are_grid_train_only_and_far_from_every_test_side_text():
    """Corpus 2.7: writer N's texts are added to grid train only, each with the label writer N gave it, none
    more than the limit similar to any test-side text. 578 of 600 are added; left out: 14 repeating a text
    of the corpus, all with the same label (3 training texts; 11 test-blind, -2 and -3 texts, which stay in
    their blind splits), and 8 too close to a test-side text (so no blind text drops: test-blind-3 keeps
    its 470). One text left out as too close is also writer M's, and that copy is in test-blind-6."""
    lines, records, mine = _writer_additions("grid_writer_n.jsonl", "grid")
    assert len(lines) == 600 and sum(line["spec"] is None for line in lines) == 200
    assert Counter(r.split for r in mine) == {"train": 578 + 3, "test-blind": 2, "test-blind-2": 7,
                                             "test-blind-3": 2, "test-blind-6": 1}
    _assert_round_counts_and_far_from_the_test_side("grid", "2.7", records, mine, (578, 14, 8))
    assert len(hd.load("grid", split="test-blind-3")) == BLIND3_SIZES["grid"]


# test-blind-6 (corpus 2.7, both envs, 520 lines each by writer M, frozen in c077933):
# env -> (count after the drops, SHA-256 frozen with, drops: repeating train, a test-side text, near train)
BLIND6 = {
    "grid": (476, "e320cc21dab8fea6161d1c7755c48318936e89dc891312407c2fed66e0086ecb", (10, 23, 11)),
    "robot": (496, "6a2fc784d85e1507dde2729875fc405eeab13c791e973b3208dd2bb2925af95d", (2, 14, 8)),
}


# test-blind-7 (corpus 2.8, both envs, 520 lines each by writer Q, frozen in 1ce841c):
# env -> (count after the drops, SHA-256 frozen with, drops: repeating train, a test-side text, near train)
BLIND7 = {
    "grid": (478, "55512ea6a83f2be36d868670727ae29df7aae60ca5048990d715ab1b4de9ee0b", (12, 14, 16)),
    "robot": (500, "81b219490fe9568a1ad4ba3fc372c487188d0a2b019ff655252ff63b296a1634", (4, 11, 5)),
}


@pytest.mark.parametrize("env", ENVS)
@pytest.mark.parametrize("split", ["test-blind-6", "test-blind-7"])
def test_sixth_and_seventh_blind_splits_are_frozen_and_yield_to_the_training_side(split, env):
    """test-blind-6 (corpus 2.7) and test-blind-7 (corpus 2.8), grid and robot: each loads for both envs with
    its count, its source file still has the SHA-256 it was frozen with, and none of its texts repeats another
    text of the corpus or is more than the limit similar to a training text (writers N and L included for
    test-blind-6, writers O and P for test-blind-7): the training side wins."""
    from hazardworld.datasets.similarity import SIMILARITY_LIMIT, max_similarity, normalise
    from hazardworld.datasets.store import sha256_bytes

    size, sha256, drops = {"test-blind-6": BLIND6, "test-blind-7": BLIND7}[split][env]
    name = split.removeprefix("test-").replace("-", "")  # test-blind-6 -> blind6
    blind = hd.load(env, split=split)
    assert len(blind) == size and {r.source for r in blind} == {"blind"}
    assert len(hd.default_source().texts(env, split, "budgetary")) > 0
    src = data_root() / "sources" / "blind" / f"{env}_{name}.jsonl"
    assert sha256_bytes(src.read_bytes()) == src.with_suffix(".sha256").read_text().split()[0] == sha256
    lines = {normalise(json.loads(line)["text"]) for line in src.read_text("utf-8").splitlines()}
    assert len(lines) == 520 and {normalise(r.text) for r in blind} <= lines
    train = [r.text for r in hd.load(env, split="train")]
    assert max_similarity([r.text for r in blind], train).max() <= SIMILARITY_LIMIT
    others = {normalise(r.text) for r in hd.load(env) if r.split != split}
    assert not {normalise(r.text) for r in blind} & others
    counts = json.loads((data_root() / "manifest.json").read_text())["counts"][env]
    assert tuple(counts[f"{name}_dropped_{k}"] for k in ("repeat_train", "repeat_test", "near_train")) == drops
    assert size + sum(drops) == 520


def test_writer_p_additions_are_robot_train_only_and_far_from_every_test_side_text():
    """Corpus 2.8: writer P's texts are added to robot train only, each with the label writer P gave it, none
    more than the limit similar to any test-side text (test-blind-3 to -7 included). 489 of 500 are added;
    left out: 8 repeating a test-side text, all with the same label (test-blind-3 4, test-blind 2, test-blind-6
    2, which stay there), and 3 too close to a test-side text (test 2, test-blind-4 1, test-blind-6 1, one line
    near two), so no blind text drops: test-blind-6 keeps its 496 and test-blind-4 its 518."""
    lines, records, mine = _writer_additions("robot_writer_p.jsonl")
    assert len(lines) == 500 and sum(line["spec"] is None for line in lines) == 250
    assert Counter(r.split for r in mine) == {"train": 489, "test-blind-3": 4, "test-blind": 2, "test-blind-6": 2}
    _assert_round_counts_and_far_from_the_test_side("robot", "2.8", records, mine, (489, 8, 3))
    assert len(hd.load("robot", split="test-blind-6")) == BLIND6["robot"][0]
    assert len(hd.load("robot", split="test-blind-4")) == ROBOT_BLIND_ROUNDS["test-blind-4"][1]


def test_writer_o_additions_are_grid_train_only_and_far_from_every_test_side_text():
    """Corpus 2.8: writer O's texts are added to grid train only, each with the label writer O gave it, none
    more than the limit similar to any test-side text. 785 of 800 are added; left out: 7 repeating a test-side
    text, all with the same label (test-blind 3, test 2, test-blind-2 1, test-blind-3 1, which stay there), and
    8 too close to a test-side text (test-blind-2 5, test-blind 2, test-blind-3 1, test-blind-6 1, one line
    near two), so no blind text drops: test-blind-6 keeps its 476. One text left out as too close is also
    writer Q's, and that copy is in test-blind-7."""
    lines, records, mine = _writer_additions("grid_writer_o.jsonl", "grid")
    assert len(lines) == 800 and sum(line["spec"] is None for line in lines) == 450
    assert Counter(r.split for r in mine) == {"train": 785, "test-blind": 3, "test": 2, "test-blind-2": 1,
                                             "test-blind-3": 1, "test-blind-7": 1}
    _assert_round_counts_and_far_from_the_test_side("grid", "2.8", records, mine, (785, 7, 8))
    assert len(hd.load("grid", split="test-blind-6")) == BLIND6["grid"][0]


@pytest.mark.parametrize("env", ENVS)
def test_template_texts_pass_the_label_check(env):
    # the generator's labels must agree with its wording; hand-written oddities are listed, not failed
    bad = [(r.text, r.cell) for r in hd.load(env, source="template") if label_problems(r.text, r.spec, env)]
    assert bad == []


def test_loader_filters_and_types():
    recs = hd.load("grid", split="train", types=("budgetary",))
    assert recs and all(r.split == "train" and r.spec.type == "budgetary" for r in recs)
    assert isinstance(recs[0], hd.Record)
    with pytest.raises(AttributeError):
        recs[0].text = "x"  # frozen
    invalid = hd.load("grid", types="invalid")
    assert invalid and all(r.spec is None for r in invalid)
    both = hd.load("grid", split=("train", "test"))
    assert {r.split for r in both} == {"train", "test"}


def test_to_pandas_has_one_row_per_record():
    pd = pytest.importorskip("pandas")
    recs = hd.load("robot", split="test")
    frame = hd.to_pandas(recs)
    assert isinstance(frame, pd.DataFrame) and len(frame) == len(recs)
    assert list(frame.columns) == ["id", "text", "env", "source", "split", "type", "cell", "spec"]
    assert set(frame["split"]) == {"test"}


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"env": "mujoco"}, "unknown env 'mujoco'; valid: grid, robot"),
        ({"env": "grid", "split": "dev"}, "unknown split 'dev'; valid: train, test, test-compositional"),
        ({"env": "grid", "types": ("budget",)}, "unknown constraint type 'budget'"),
        ({"env": "grid", "source": "crowd"}, "unknown source 'crowd'; valid: handwritten, template"),
    ],
)
def test_load_rejects_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        hd.load(**kwargs)


def test_version_and_manifest_list_every_file():
    manifest = json.loads((data_root() / "manifest.json").read_text())
    assert hd.dataset_version() == manifest["version"] == hd.default_source().version
    assert manifest["version"].startswith("2.8+")
    assert set(manifest["files"]) == {f"{k}/{env}.{ext}" for env in ENVS
                                      for k, ext in (("corpora", "jsonl"), ("maps", "json"), ("episodes", "jsonl"))}
