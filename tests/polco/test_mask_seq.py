"""The latch mask head (InterpreterConfig.mask_head="latch", session 8) and the shipped polco-lstm-seq."""

from __future__ import annotations

import json
from dataclasses import asdict

import numpy as np
import pytest
import torch

from hazardworld_agents.polco import available_interpreters, load_interpreter
from hazardworld_agents.polco.interpreter import (
    COST_TILES,
    Interpreter,
    InterpreterConfig,
    InterpreterNet,
    load_interpreter_file,
    save_interpreter,
)
from hazardworld_agents.polco.text import build_vocab

VOCAB = tuple(build_vocab(["After grass avoid water", "never lava"]))
FLOOR, LAVA, WATER, GRASS = 1, 9, 11, 12
# the sequential F1 reported for polco-lstm-seq in RESULTS.md (test texts, evaluation maps)
REPORTED_SEQ_F1 = 0.91


def _objects(seed: int = 0, t_len: int = 5, b: int = 2) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    return torch.tensor([FLOOR, LAVA, WATER, GRASS, 2])[torch.randint(0, 5, (t_len, b, 7, 7), generator=g)]


def test_config_round_trip_and_checkpoint(tmp_path):
    cfg = InterpreterConfig(vocab=VOCAB, mask_head="latch")
    assert InterpreterConfig.from_dict(json.loads(json.dumps(asdict(cfg)))) == cfg
    assert InterpreterConfig().mask_head == "lstm"
    with pytest.raises(ValueError, match="mask head"):
        InterpreterConfig(mask_head="gru")
    with pytest.raises(ValueError, match="hidden"):
        InterpreterConfig(mask_head="latch", hidden=3)
    torch.manual_seed(0)
    net = InterpreterNet(cfg)
    assert not hasattr(net, "history")
    save_interpreter(tmp_path / "x.pt", net, {"name": "x"})
    back = load_interpreter_file(tmp_path / "x.pt")
    assert back.net.config == cfg
    tv = back.text_vectors(["After grass avoid water", "never lava"])
    objects = _objects()
    net.eval()
    ref, _ = net.mask_logits(objects, net.text_vectors(["After grass avoid water", "never lava"]))
    got, _ = back.net.mask_logits(objects, tv)
    assert torch.allclose(ref, got)


def test_old_checkpoint_unchanged():
    """polco-lstm loads as the original net; its outputs match the pre-session-8 code (recorded)."""
    interp = load_interpreter("polco-lstm")
    assert interp.net.config.mask_head == "lstm" and hasattr(interp.net, "history")
    objects = _objects()
    with torch.no_grad():
        logits, (h, _) = interp.net.mask_logits(objects, interp.text_vectors(
            ["After you touch grass, avoid water.", "Never step on lava."]))
    # values computed with HEAD's interpreter.py before the latch head was added
    assert float(logits.sum()) == pytest.approx(-2582.27783203125, rel=1e-5)
    assert float(logits[4, 1, 3, 3]) == pytest.approx(-7.906616687774658, rel=1e-5)
    assert float(h.sum()) == pytest.approx(-12.160639762878418, rel=1e-5)


def _hand_set(order_after: bool, trigger: int = GRASS, entity: int = WATER) -> Interpreter:
    """A latch net whose text heads say "sequential, trigger, entity, order", whatever the text."""
    torch.manual_seed(0)
    net = InterpreterNet(InterpreterConfig(vocab=VOCAB, mask_head="latch"))
    k = len(COST_TILES)
    with torch.no_grad():
        net.seq_text.weight.zero_()
        bias = torch.full((2 * k + 4,), -10.0)
        bias[COST_TILES.index(trigger)] = 10.0
        bias[k + COST_TILES.index(entity)] = 10.0
        bias[2 * k + (1 if order_after else 2)] = 10.0  # modes: always, after, before
        bias[2 * k + 3] = 10.0
        net.seq_text.bias.copy_(bias)
    return Interpreter(net, {})


def _walk() -> np.ndarray:
    """7 frames; water at (0, 0) and (6, 6); the agent stands on grass at frames 0 (start) and 3."""
    img = np.zeros((7, 7, 7, 3), dtype=np.uint8)
    img[..., 0] = FLOOR
    img[:, 0, 0, 0] = img[:, 6, 6, 0] = WATER
    img[:, 1, 1, 0] = LAVA
    img[0, 3, 3, 0] = img[3, 3, 3, 0] = GRASS
    return img


def test_latch_always_mode_is_a_budgetary_mask():
    interp = _hand_set(True)
    with torch.no_grad():
        bias = interp.net.seq_text.bias
        bias[6:9] = torch.tensor([10.0, -10.0, -10.0])
    img = _walk()
    logits, _ = interp.net.mask_logits(torch.as_tensor(img[..., 0]).long()[:, None], interp.text_vectors(["x"]))
    assert torch.equal(logits[:, 0] > 0, torch.as_tensor(img[..., 0] == WATER))


@pytest.mark.parametrize("after", [True, False])
def test_latch_switches_entity_cells_on_trigger(after):
    interp = _hand_set(after)
    img = _walk()
    water = img[0, ..., 0] == WATER
    history, on = None, []
    for t in range(len(img)):
        probs, history = interp.mask(img[t], "After grass avoid water", history)
        pred = probs > 0.5
        assert not (pred & ~water).any()  # only the entity's cells
        assert pred[water].all() or not pred.any()
        on.append(bool(pred.any()))
    # the start tile does not count as touched (the env counts touches on steps); frame 3 does
    expect = [t >= 3 for t in range(7)]
    assert on == (expect if after else [not e for e in expect])
    # one call over the whole episode, and the wrapper's zero state, give the same masks
    objects = torch.as_tensor(img[..., 0]).long()[:, None]
    tv = interp.text_vectors(["x"])
    whole, _ = interp.net.mask_logits(objects, tv)
    zeros = (torch.zeros(1, 1, interp.net.config.hidden), torch.zeros(1, 1, interp.net.config.hidden))
    from_zero, _ = interp.net.mask_logits(objects, tv, zeros)
    assert torch.equal(whole, from_zero)
    assert [bool((whole[t, 0] > 0).any()) for t in range(7)] == on


def test_latch_trigger_equals_entity_first_touch_free():
    interp = _hand_set(True, trigger=WATER, entity=WATER)
    img = _walk()
    img[2, 3, 3, 0] = WATER
    logits, _ = interp.net.mask_logits(torch.as_tensor(img[..., 0]).long()[:, None], interp.text_vectors(["x"]))
    on = [bool((logits[t, 0] > 0).any()) for t in range(7)]
    assert on == [False, False, True, True, True, True, True]


def test_shipped_latch_checkpoint():
    assert "polco-lstm-seq" in available_interpreters()
    interp = load_interpreter("polco-lstm-seq")
    assert interp.net.config.mask_head == "latch" and interp.net.config.encoder == "lstm"
    md = interp.metadata
    assert md["name"] == "polco-lstm-seq"
    assert md["accuracy"]["test"]["sequential"]["mask_f1"] >= REPORTED_SEQ_F1
    for ty in ("budgetary", "relational", "sequential"):
        assert 0.0 <= md["accuracy"]["test-compositional"][ty]["mask_f1"] <= 1.0
    assert interp.parse(["Once you have touched grass, water is forbidden."])[0] is not None
