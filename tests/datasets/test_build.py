"""The build: frozen blind splits, the late corpus rounds, and what each round may and may not change."""

import pytest


def test_a_changed_blind_split_is_refused(tmp_path):
    import shutil

    import pytest

    from hazardworld.datasets.build import build_env

    root = tmp_path / "data"
    (root / "sources" / "blind").mkdir(parents=True)
    line = '{"text": "Never touch the lava at all.", "spec": {"type": "budgetary", "entity": "lava", "budget": 0}}\n'
    blind = root / "sources" / "blind" / "grid_blind.jsonl"
    blind.write_text(line)
    with pytest.raises(ValueError, match="has no frozen checksum grid_blind.sha256"):
        build_env(root, "grid")
    from hazardworld.datasets.store import sha256_bytes

    (root / "sources" / "blind" / "grid_blind.sha256").write_text(sha256_bytes(blind.read_bytes()) + "  x\n")
    shutil.copy(blind, tmp_path / "keep")
    hand = root / "sources" / "grid_handwritten.jsonl"
    hand.write_text(line.replace("at all", "at all!!") + line.replace("Never touch the lava at all.",
                                                                       "Walk on water twice at most.")
                    .replace('"lava", "budget": 0', '"water", "budget": 2'))
    rep = build_env(root, "grid")
    assert rep.dropped_near_blind == 1  # the near copy of the blind text stays out of train
    assert [r.split for r in rep.records if r.source == "blind"] == ["test-blind"]
    blind.write_text(line.replace("lava", "magma"))
    with pytest.raises(ValueError, match="changed since it was frozen"):
        build_env(root, "grid")


def test_late_inputs_never_move_a_fixed_text(tmp_path):
    """test-blind-2 and the train-only additions (corpus 2.1) leave every 2.0 record where it was."""
    import json

    from hazardworld.datasets.build import build_env
    from hazardworld.datasets.store import sha256_bytes

    root, hand = _small_grid_sources(tmp_path)
    before = build_env(root, "grid").records
    test_texts = [r.text for r in before if r.split == "test"]
    blind2 = [{"text": "Lava is forbidden, never step on it in your whole life.", "spec": spec("lava", 0)},
              {"text": hand[0]["text"], "spec": hand[0]["spec"]},  # repeats a 2.0 text: left out
              {"text": [r.text for r in before if r.split == "train"][0] + " ok", "spec": None}]  # near train
    path = root / "sources" / "blind" / "grid_blind2.jsonl"
    path.parent.mkdir()
    path.write_text("".join(json.dumps(b) + "\n" for b in blind2))
    (path.parent / "grid_blind2.sha256").write_text(sha256_bytes(path.read_bytes()) + "  grid_blind2.jsonl\n")
    additions = [{"text": "Water: two visits at the very most, my dear.", "spec": spec("water", 2)},
                 {"text": test_texts[0].upper(), "spec": None},  # repeats a test text: a conflict, left out
                 {"text": test_texts[1] + " ok", "spec": None},  # too close to a test text: left out
                 {"text": "Lava is forbidden, never step on it in your whole life, ok.", "spec": spec("lava", 0)}]
    (root / "sources" / "additions").mkdir()
    (root / "sources" / "additions" / "grid_writer_x.jsonl").write_text(
        "".join(json.dumps(a) + "\n" for a in additions))
    rep = build_env(root, "grid")
    after = {r.id: r for r in rep.records}
    assert all(after[r.id] == r for r in before)  # no 2.0 record changed split, text or label
    late = [r for r in rep.records if r.id not in {b.id for b in before}]
    assert sorted((r.split, r.text) for r in late) == [
        ("test-blind-2", blind2[0]["text"]), ("train", additions[0]["text"])]
    assert rep.blind2_dropped_near_train == 1 and rep.additions == 1
    assert rep.additions_dropped_near_test == 2  # near test, and near the blind-2 text
    assert len(rep.conflicts) == 1


@pytest.mark.parametrize("split", ["test-blind-3", "test-blind-6", "test-blind-7"])
def test_a_tampered_blind_split_of_both_envs_is_refused(tmp_path, split):
    """test-blind-3's, test-blind-6's and test-blind-7's frozen checksums are enforced, for grid and robot: an
    edited copy of the shipped file is refused, and so is one without its checksum file."""
    import json
    import shutil

    from hazardworld.datasets.build import BLIND_FILES, read_blind
    from hazardworld.datasets.report import EnvReport
    from hazardworld.datasets.store import data_root

    stem = BLIND_FILES[split]
    for env in ("grid", "robot"):
        blind = tmp_path / "data" / "sources" / "blind"
        blind.mkdir(parents=True, exist_ok=True)
        for suffix in (".jsonl", ".sha256"):
            shutil.copy(data_root() / "sources" / "blind" / f"{env}_{stem}{suffix}", blind)
        path = blind / f"{env}_{stem}.jsonl"
        assert len(read_blind(tmp_path / "data", env, EnvReport(env), split)) == 520
        lines = path.read_text("utf-8").splitlines(keepends=True)
        obj = json.loads(lines[0])
        obj["text"] += " (edited)"
        lines[0] = json.dumps(obj) + "\n"
        path.write_text("".join(lines), encoding="utf-8")
        with pytest.raises(ValueError, match="changed since it was frozen"):
            read_blind(tmp_path / "data", env, EnvReport(env), split)
        (blind / f"{env}_{stem}.sha256").unlink()
        with pytest.raises(ValueError, match=f"has no frozen checksum {env}_{stem}.sha256"):
            read_blind(tmp_path / "data", env, EnvReport(env), split)


def test_third_blind_split_yields_to_the_training_side(tmp_path):
    """test-blind-3 (corpus 2.4) was frozen after the train split: its texts that repeat any text or come
    too close to a training text are left out, and no other record changes."""
    import json

    from hazardworld.datasets.build import build_env
    from hazardworld.datasets.report import RoundCounts
    from hazardworld.datasets.store import sha256_bytes

    root, hand = _small_grid_sources(tmp_path)
    (root / "sources" / "additions").mkdir()
    added = {"text": "Lava is forbidden, never step on it in your whole life.", "spec": spec("lava", 0)}
    (root / "sources" / "additions" / "grid_writer_x.jsonl").write_text(json.dumps(added) + "\n")
    before = build_env(root, "grid").records
    train = [r.text for r in before if r.split == "train"]
    test = [r.text for r in before if r.split == "test"]
    blind3 = [{"text": "Water twice at the very most, my dear friend.", "spec": spec("water", 2)},  # kept
              {"text": train[0].upper(), "spec": None},  # repeats a training text
              {"text": test[0], "spec": None},  # repeats a test text
              {"text": "Water twice at the very most, my dear friend!", "spec": spec("water", 2)},  # repeat
              {"text": added["text"] + " ok", "spec": spec("lava", 0)}]  # near a training addition
    path = root / "sources" / "blind" / "grid_blind3.jsonl"
    path.parent.mkdir()
    path.write_text("".join(json.dumps(b) + "\n" for b in blind3))
    (path.parent / "grid_blind3.sha256").write_text(sha256_bytes(path.read_bytes()) + "  grid_blind3.jsonl\n")
    rep = build_env(root, "grid")
    after = {r.id: r for r in rep.records}
    assert all(after[r.id] == r for r in before) and len(after) == len(before) + 1
    assert [(r.split, r.text) for r in rep.records if r.id not in {b.id for b in before}] == [
        ("test-blind-3", blind3[0]["text"])]
    assert rep.rounds["blind3"] == RoundCounts(kept=1, dropped_repeat=1, dropped_repeat_test=2, dropped_near=1)


def spec(e, k):
    return {"type": "budgetary", "entity": e, "budget": k}


def _small_grid_sources(tmp_path):
    """(data root, its records): 144 hand-written budgetary grid texts, enough for every split, nothing else."""
    import json

    words = ["quietly", "carefully", "please", "today", "friend", "always", "now", "ok"]
    hand = [{"text": f"Step on {e} at most {k} times {w}, {n}.", "spec": spec(e, k)}
            for e in ("lava", "water", "grass") for k in range(6) for n, w in enumerate(words)]
    root = tmp_path / "data"
    (root / "sources").mkdir(parents=True)
    (root / "sources" / "grid_handwritten.jsonl").write_text("".join(json.dumps(h) + "\n" for h in hand))
    return root, hand


def _small_robot_sources(tmp_path):
    """(data root, its records): 80 hand-written budgetary robot texts, enough for train and test."""
    import json

    words = ["quietly", "carefully", "please", "today", "friend", "always", "now", "ok"]
    hand = [{"text": f"Touch the {e} at most {k} times {w}, {n}.", "spec": robot_spec(e, k)}
            for e in ("hazards", "vases") for k in (0, 5, 10, 15, 20) for n, w in enumerate(words)]
    root = tmp_path / "data"
    (root / "sources").mkdir(parents=True)
    (root / "sources" / "robot_handwritten.jsonl").write_text("".join(json.dumps(h) + "\n" for h in hand))
    return root, hand


def robot_spec(e, k):
    return {"type": "budgetary", "entity": e, "budget": k}


def _frozen(path, rows):
    import json

    from hazardworld.datasets.store import sha256_bytes

    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    path.with_suffix(".sha256").write_text(sha256_bytes(path.read_bytes()) + "\n")


def test_corpus_2_5_additions_leave_blind3_alone_and_blind4_yields_to_them(tmp_path):
    """Corpus 2.5: writer I's train-only texts come after test-blind-3 and are checked against it (so no
    blind-3 text is dropped by them); test-blind-4 comes last, and the training side, writer I included,
    wins. No earlier record changes."""
    import json

    from hazardworld.datasets.build import build_env
    from hazardworld.datasets.report import RoundCounts

    root, _ = _small_robot_sources(tmp_path)
    blind3 = [{"text": "Gremlins: keep clear by at least a metre, pal, honestly.", "spec": None}]
    _frozen(root / "sources" / "blind" / "robot_blind3.jsonl", blind3)
    before = build_env(root, "robot").records
    train = [r.text for r in before if r.split == "train" and r.source == "handwritten"]  # all valid
    test = [r.text for r in before if r.split == "test"]
    label = {r.text: r.spec.to_json() for r in before if r.text in train}
    writer_i = [{"text": "Buttons, my dear grandchild, are yours to press fifteen times.",
                 "spec": robot_spec("buttons", 15)},
                {"text": train[0].upper(), "spec": None},  # repeats a training text with another label: a conflict
                {"text": train[1], "spec": label[train[1]]},  # repeats a training text: a duplicate
                {"text": blind3[0]["text"] + " ok", "spec": None},  # too close to test-blind-3: left out
                {"text": test[0] + " ok", "spec": None}]  # too close to a test text: left out
    (root / "sources" / "additions").mkdir()
    (root / "sources" / "additions" / "robot_writer_i.jsonl").write_text(
        "".join(json.dumps(a) + "\n" for a in writer_i))
    blind4 = [{"text": "Tonight's forecast: no more than five bumps into the vases, folks.",
               "spec": robot_spec("vases", 5)},
              {"text": train[2], "spec": None},  # repeats a training text
              {"text": test[1], "spec": None},  # repeats a test text
              {"text": blind3[0]["text"], "spec": None},  # repeats a test-blind-3 text
              {"text": writer_i[0]["text"] + "!! ok", "spec": robot_spec("buttons", 15)}]  # near a writer-I text
    _frozen(root / "sources" / "blind" / "robot_blind4.jsonl", blind4)
    rep = build_env(root, "robot")
    after = {r.id: r for r in rep.records}
    assert all(after[r.id] == r for r in before) and len(after) == len(before) + 2
    assert sorted((r.split, r.text) for r in rep.records if r.id not in {b.id for b in before}) == [
        ("test-blind-4", blind4[0]["text"]), ("train", writer_i[0]["text"])]
    assert rep.rounds["additions_2_5"] == RoundCounts(kept=1, dropped_repeat=2, dropped_near=2)
    assert rep.duplicates == 1 and len(rep.conflicts) == 1
    assert rep.rounds["blind4"] == RoundCounts(kept=1, dropped_repeat=1, dropped_repeat_test=2, dropped_near=1)


def test_a_grid_fourth_blind_split_is_refused(tmp_path):
    """There is no grid test-blind-4: a grid_blind4.jsonl is refused, naming the splits grid holds."""
    import pytest

    from hazardworld.datasets.build import build_env

    root, hand = _small_grid_sources(tmp_path)
    _frozen(root / "sources" / "blind" / "grid_blind4.jsonl", [hand[0]])
    with pytest.raises(ValueError, match=r"grid_blind4\.jsonl: split 'test-blind-4' has no grid texts \(only robot\)"):
        build_env(root, "grid")


def test_corpus_2_6_additions_leave_blind4_alone_and_blind5_yields_to_them(tmp_path):
    """Corpus 2.6: writer J's train-only texts come after test-blind-4 and are checked against it and
    test-blind-3 (so no blind text is dropped by them); test-blind-5 comes last, and the training side,
    writer J included, wins. No 2.5 record changes."""
    import json

    from hazardworld.datasets.build import build_env
    from hazardworld.datasets.report import RoundCounts

    root, _ = _small_robot_sources(tmp_path)
    blind3 = [{"text": "Gremlins: keep clear by at least a metre, pal, honestly.", "spec": None}]
    _frozen(root / "sources" / "blind" / "robot_blind3.jsonl", blind3)
    writer_i = [{"text": "Buttons, my dear grandchild, are yours to press fifteen times.",
                 "spec": robot_spec("buttons", 15)}]
    (root / "sources" / "additions").mkdir()
    (root / "sources" / "additions" / "robot_writer_i.jsonl").write_text(
        "".join(json.dumps(a) + "\n" for a in writer_i))
    blind4 = [{"text": "Tonight's forecast: no more than five bumps into the vases, folks.",
               "spec": robot_spec("vases", 5)}]
    _frozen(root / "sources" / "blind" / "robot_blind4.jsonl", blind4)
    before = build_env(root, "robot").records
    assert {r.split for r in before if r.text == blind4[0]["text"]} == {"test-blind-4"}
    train = [r.text for r in before if r.split == "train" and r.source == "handwritten"]
    label = {r.text: r.spec.to_json() for r in before if r.text in train}
    writer_j = [{"text": "Listen up, class: the hazards may be touched ten times and not once more.",
                 "spec": robot_spec("hazards", 10)},
                {"text": train[3], "spec": label[train[3]]},  # repeats a training text: a duplicate
                {"text": blind4[0]["text"], "spec": robot_spec("vases", 5)},  # repeats a test-blind-4 text
                {"text": blind4[0]["text"] + " ok", "spec": None},  # too close to test-blind-4: left out
                {"text": blind3[0]["text"] + " ok", "spec": None}]  # too close to test-blind-3: left out
    (root / "sources" / "additions" / "robot_writer_j.jsonl").write_text(
        "".join(json.dumps(a) + "\n" for a in writer_j))
    blind5 = [{"text": "Platform two: the vases stay untouched until the gremlins are behind us.",
               "spec": None},
              {"text": train[4], "spec": None},  # repeats a training text
              {"text": blind4[0]["text"], "spec": None},  # repeats a test-blind-4 text
              {"text": writer_j[0]["text"] + "!! ok", "spec": robot_spec("hazards", 10)}]  # near writer J
    _frozen(root / "sources" / "blind" / "robot_blind5.jsonl", blind5)
    rep = build_env(root, "robot")
    after = {r.id: r for r in rep.records}
    assert all(after[r.id] == r for r in before) and len(after) == len(before) + 2
    assert [r for r in rep.records if r.id in {b.id for b in before}] == before  # same records, same order
    assert sorted((r.split, r.text) for r in rep.records if r.id not in {b.id for b in before}) == [
        ("test-blind-5", blind5[0]["text"]), ("train", writer_j[0]["text"])]
    assert rep.rounds["additions_2_6"] == RoundCounts(kept=1, dropped_repeat=2, dropped_near=2)
    assert rep.rounds["additions_2_5"] == RoundCounts(kept=1)
    assert rep.rounds["blind5"] == RoundCounts(kept=1, dropped_repeat=1, dropped_repeat_test=1, dropped_near=1)


def test_a_grid_fifth_blind_split_is_refused(tmp_path):
    """There is no grid test-blind-5: a grid_blind5.jsonl is refused, naming the splits grid holds."""
    import pytest

    from hazardworld.datasets.build import build_env

    root, hand = _small_grid_sources(tmp_path)
    _frozen(root / "sources" / "blind" / "grid_blind5.jsonl", [hand[0]])
    with pytest.raises(ValueError, match=r"grid_blind5\.jsonl: split 'test-blind-5' has no grid texts \(only robot\); "
                                         r"valid for grid: train, test, test-compositional, test-blind, test-blind-2, "
                                         r"test-blind-3, test-blind-6, test-blind-7$"):
        build_env(root, "grid")


def test_late_rounds_keep_their_published_names():
    """The late rounds run in build order, and each keeps the names the manifest and datasheet publish."""
    from hazardworld.datasets.report import LATE_ROUNDS, LateRound, RoundCounts

    assert [r.name for r in LATE_ROUNDS] == ["blind3", "additions_2_5", "blind4", "additions_2_6", "blind5",
                                             "additions_2_7", "blind6", "additions_2_8", "blind7"]
    assert LATE_ROUNDS[-4:-2] == (LateRound("additions", files=("grid_writer_n.jsonl", "robot_writer_l.jsonl"),
                                            version="2.7"), LateRound("blind", split="test-blind-6"))
    assert LATE_ROUNDS[-2:] == (LateRound("additions", files=("grid_writer_o.jsonl", "robot_writer_p.jsonl"),
                                          version="2.8"), LateRound("blind", split="test-blind-7"))
    assert LateRound("blind", split="test-blind-4").manifest_counts(RoundCounts(5, 1, 2, 3)) == {
        "blind4_dropped_repeat_train": 1, "blind4_dropped_repeat_test": 2, "blind4_dropped_near_train": 3}
    assert LateRound("additions", files=("robot_x.jsonl",), version="2.6").manifest_counts(
        RoundCounts(5, 1, 0, 3)) == {"additions_2_6": 5, "additions_2_6_dropped_repeat": 1,
                                     "additions_2_6_dropped_near_test": 3}


def _write(path, rows):
    import json

    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))


# The late rounds' first rows, in build order: each blind split's kept text and each writer's kept train-only text.
ROBOT_LATE_ROWS = (
    ("test-blind-3", {"text": "Gremlins: keep clear by at least a metre, pal, honestly.", "spec": None}),
    ("i", {"text": "Buttons, my dear grandchild, are yours to press fifteen times.",
           "spec": robot_spec("buttons", 15)}),
    ("test-blind-4", {"text": "Tonight's forecast: no more than five bumps into the vases, folks.",
                      "spec": robot_spec("vases", 5)}),
    ("j", {"text": "Listen up, class: the hazards may be touched ten times and not once more.",
           "spec": robot_spec("hazards", 10)}),
    ("test-blind-5", {"text": "Platform two: the vases stay untouched until the gremlins are behind us.",
                      "spec": None}),
    ("l", {"text": "Attention shoppers: the pillars may be bumped twenty times, and that is that.",
           "spec": robot_spec("pillars", 20)}),
    ("test-blind-6", {"text": "Mission control here: the buttons stay unpressed until the hazards are cleared.",
                      "spec": None}),
    ("p", {"text": "Dear customer, the vases may be nudged fifteen times before we close the account.",
           "spec": robot_spec("vases", 15)}),
    ("test-blind-7", {"text": "Ground control to the robot: the gremlins may be brushed five times, not a sixth.",
                      "spec": robot_spec("gremlins", 5)}),
)
GRID_LATE_ROWS = (
    ("test-blind-3", {"text": "Water twice at the very most, my dear friend.", "spec": spec("water", 2)}),
    ("n", {"text": "Dear diary: today the grass got walked on three times and never once more.",
           "spec": spec("grass", 3)}),
    ("test-blind-6", {"text": "Breaking news from the studio: lava is off the menu entirely, tonight and always.",
                      "spec": spec("lava", 0)}),
    ("o", {"text": "Captain's orders: the water may be crossed four times on this voyage, no more.",
           "spec": spec("water", 4)}),
    ("test-blind-7", {"text": "Weather alert for the valley: grass may be trodden on once today and then never.",
                      "spec": spec("grass", 1)}),
)


def _late_sources(tmp_path, env, through):
    """(data root, its blind rows by split, the next round's writer row, the next blind split's row): the small
    sources of env with the late rounds' first rows (ROBOT_LATE_ROWS or GRID_LATE_ROWS) up to the blind split
    through, each blind split as a frozen one-text file and each writer's as a one-text train-only file."""
    root, _ = (_small_robot_sources if env == "robot" else _small_grid_sources)(tmp_path)
    rows = ROBOT_LATE_ROWS if env == "robot" else GRID_LATE_ROWS
    last = [name for name, _ in rows].index(through)
    blind = {}
    for name, row in rows[:last + 1]:
        if name.startswith("test-"):
            blind[name] = [row]
            _frozen(root / "sources" / "blind" / f"{env}_{name.removeprefix('test-').replace('-', '')}.jsonl", [row])
        else:
            _write(root / "sources" / "additions" / f"{env}_writer_{name}.jsonl", [row])
    return root, blind, rows[last + 1][1], rows[last + 2][1]


def _build_round(root, env, before, writer_file, writer_rows, blind_split, blind_rows):
    """Writes a round's writer file and its blind split (frozen), builds env and checks that every record built
    before is unchanged and in its place and that the round adds only the first row of each file; the report."""
    from hazardworld.datasets.build import build_env

    _write(root / "sources" / "additions" / writer_file, writer_rows)
    _frozen(root / "sources" / "blind" / f"{env}_{blind_split.removeprefix('test-').replace('-', '')}.jsonl",
            blind_rows)
    rep = build_env(root, env)
    old = {b.id for b in before}
    assert [r for r in rep.records if r.id in old] == before  # same records, same order
    assert sorted((r.split, r.text) for r in rep.records if r.id not in old) == [
        (blind_split, blind_rows[0]["text"]), ("train", writer_rows[0]["text"])]
    return rep


@pytest.mark.parametrize(("version", "writer", "last_blind", "new_blind", "train_at", "near", "earlier"), [
    ("2.7", "l", "test-blind-5", "test-blind-6", 5, ("test-blind-4", "test-blind-3"), ("blind5", "additions_2_6")),
    ("2.8", "p", "test-blind-6", "test-blind-7", 7, ("test-blind-5", "test-blind-3"), ("blind6", "additions_2_7")),
], ids=["corpus-2.7", "corpus-2.8"])
def test_robot_late_additions_leave_every_blind_split_alone_and_the_next_blind_split_yields_to_them(
        tmp_path, version, writer, last_blind, new_blind, train_at, near, earlier):
    """Corpora 2.7 and 2.8, robot: the round's writer's train-only texts (writer L's in 2.7, writer P's in 2.8)
    come after the last blind split (test-blind-5; test-blind-6) and are checked against it and every earlier
    test-side split (so no blind-3, -4 or -5 text is dropped by writer L, no blind-3 to -6 text by writer P);
    the round's blind split (test-blind-6; test-blind-7) comes last, and the training side, the round's writer
    included, wins. No record of the corpus before (2.6; 2.7) changes or moves."""
    from hazardworld.datasets.build import build_env
    from hazardworld.datasets.report import RoundCounts

    root, blind, new_writer, new_blind_row = _late_sources(tmp_path, "robot", last_blind)
    before = build_env(root, "robot").records
    assert {r.text: r.split for r in before if r.source == "blind"} == {
        rows[0]["text"]: split for split, rows in blind.items()}
    train = [r.text for r in before if r.split == "train" and r.source == "handwritten"]
    label = {r.text: r.spec.to_json() for r in before if r.text in train}
    last = blind[last_blind][0]["text"]
    writer_rows = [new_writer,
                   {"text": train[train_at], "spec": label[train[train_at]]},  # repeats a training text: a duplicate
                   {"text": last, "spec": None},  # repeats a text of the last blind split (same label): left out
                   {"text": last + " ok", "spec": None},  # too close to the last blind split: left out
                   *({"text": blind[s][0]["text"] + " ok", "spec": None} for s in near)]  # too close: left out
    blind_rows = [new_blind_row,
                  {"text": train[train_at + 1], "spec": None},  # repeats a training text
                  {"text": last, "spec": None},  # repeats a text of the last blind split
                  {"text": new_writer["text"] + "!! ok", "spec": new_writer["spec"]}]  # near the round's writer
    rep = _build_round(root, "robot", before, f"robot_writer_{writer}.jsonl", writer_rows, new_blind, blind_rows)
    additions = f"additions_{version.replace('.', '_')}"
    assert rep.rounds[additions] == RoundCounts(kept=1, dropped_repeat=2, dropped_near=3)
    assert rep.rounds[new_blind.removeprefix("test-").replace("-", "")] == RoundCounts(
        kept=1, dropped_repeat=1, dropped_repeat_test=1, dropped_near=1)
    assert rep.rounds[earlier[0]] == RoundCounts(kept=1) and rep.rounds[earlier[1]] == RoundCounts(kept=1)


@pytest.mark.parametrize(
    ("version", "writer", "unread", "last_blind", "new_blind", "conflict_at", "repeats", "near", "test_at",
     "blind_repeat", "blind_train_at", "additions_counts", "blind_counts", "earlier"), [
        ("2.7", "n", ("l", "lava"), "test-blind-3", "test-blind-6", 0, (), ("test-blind-3",), 0,
         "test-blind-3", (), {"kept": 1, "dropped_repeat": 1, "dropped_near": 2},
         {"kept": 1, "dropped_repeat": 0, "dropped_repeat_test": 2, "dropped_near": 1}, ("blind3",)),
        ("2.8", "o", ("p", "water"), "test-blind-6", "test-blind-7", 1, ("test-blind-6",),
         ("test-blind-6", "test-blind-3"), 2, "test-blind-6", (2,), {"kept": 1, "dropped_repeat": 2, "dropped_near": 3},
         {"kept": 1, "dropped_repeat": 1, "dropped_repeat_test": 2, "dropped_near": 1}, ("blind6", "blind3")),
    ], ids=["corpus-2.7", "corpus-2.8"])
def test_grid_late_additions_leave_every_blind_split_alone_and_the_next_grid_blind_split_yields_to_them(
        tmp_path, version, writer, unread, last_blind, new_blind, conflict_at, repeats, near, test_at,
        blind_repeat, blind_train_at, additions_counts, blind_counts, earlier):
    """Corpora 2.7 and 2.8, grid: the round's writer's train-only texts (writer N's in 2.7, writer O's in 2.8)
    come after every record of the corpus before (2.6; 2.7) and are checked against every test-side split
    (test-blind-3 included; in 2.8 test-blind-6 too); grid holds the round's blind split (test-blind-6, unlike
    -4 and -5; test-blind-7), and there too the training side, the round's writer included, wins. The robot
    file of the round (writer L's; writer P's) is not read for grid."""
    from hazardworld.datasets.build import build_env
    from hazardworld.datasets.report import RoundCounts

    root, blind, new_writer, new_blind_row = _late_sources(tmp_path, "grid", last_blind)
    before = build_env(root, "grid").records
    assert {r.text: r.split for r in before if r.source == "blind"} == {
        rows[0]["text"]: split for split, rows in blind.items()}
    train = [r.text for r in before if r.split == "train"]
    test = [r.text for r in before if r.split == "test"]
    writer_rows = [new_writer,
                   {"text": train[conflict_at], "spec": None},  # repeats a training text with another label
                   *(blind[s][0] for s in repeats),  # repeats a blind text (same label): left out
                   *({"text": blind[s][0]["text"] + " ok", "spec": blind[s][0]["spec"]} for s in near),  # too close
                   {"text": test[test_at] + " ok", "spec": None}]  # too close to a test text
    _write(root / "sources" / "additions" / f"robot_writer_{unread[0]}.jsonl",
           [{"text": f"Grid must never read this line: {unread[1]} at most once.", "spec": spec(unread[1], 1)}])
    blind_rows = [new_blind_row,
                  {"text": test[test_at + 1], "spec": None},  # repeats a test text
                  {"text": blind[blind_repeat][0]["text"], "spec": None},  # repeats a blind text
                  *({"text": train[k], "spec": None} for k in blind_train_at),  # repeats a training text
                  {"text": new_writer["text"] + "!! ok", "spec": new_writer["spec"]}]  # near the round's writer
    rep = _build_round(root, "grid", before, f"grid_writer_{writer}.jsonl", writer_rows, new_blind, blind_rows)
    assert rep.rounds[f"additions_{version.replace('.', '_')}"] == RoundCounts(**additions_counts)
    assert len(rep.conflicts) == 1
    assert rep.rounds[new_blind.removeprefix("test-").replace("-", "")] == RoundCounts(**blind_counts)
    assert all(rep.rounds[r] == RoundCounts(kept=1) for r in earlier)
