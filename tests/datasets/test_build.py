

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

    def spec(e, k):
        return {"type": "budgetary", "entity": e, "budget": k}

    words = ["quietly", "carefully", "please", "today", "friend", "always", "now", "ok"]
    hand = [{"text": f"Step on {e} at most {k} times {w}, {n}.", "spec": spec(e, k)}
            for e in ("lava", "water", "grass") for k in range(6) for n, w in enumerate(words)]
    root = tmp_path / "data"
    (root / "sources").mkdir(parents=True)
    (root / "sources" / "grid_handwritten.jsonl").write_text("".join(json.dumps(h) + "\n" for h in hand))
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
