"""The vectorised spec-mask bookkeeping (issue 13) against the per-spec version it replaced."""

from __future__ import annotations

import numpy as np
import pytest

import hazardworld.datasets as hd
from hazardworld.constraints.specs import GRID, all_specs, spec_from_json
from hazardworld_agents.core.rollout import make_vector_env
from hazardworld_agents.polco.spec_masks import coded_masks, spec_code, spec_mask, stands_on
from hazardworld_agents.polco.wrapper import K_MAX, PolcoObservation


class CorpusLabels:
    """Parses a corpus text as its own label, and counts the calls."""

    def __init__(self) -> None:
        self.labels = {r.text: (None if r.spec is None else r.spec.to_json()) for r in hd.load("grid")}
        self.calls = 0

    def parse(self, texts):
        self.calls += 1
        return [self.labels[t] for t in texts]


class PerSpecPolcoObservation(PolcoObservation):
    """The wrapper's bookkeeping as first written: one parse per episode, one mask pass per (slot, spec)."""

    def _start(self, envs, obs, info):
        for i in envs:
            lines = tuple(t for t in str(obs["mission"][i]).split("\n") if t.strip())[:K_MAX]
            self.texts[i] = lines
            self.active[i] = False
            self.active[i, : len(lines)] = True
            self.c_hat[i] = 0.0
            self.h[i] = 0.0
            self.triggered[i] = False
            if lines:
                parsed = [None if j is None else spec_from_json(j) for j in self.interpreter.parse(list(lines))]
                self.specs[i] = parsed + [None] * (K_MAX - len(parsed))
                self.active[i, : len(lines)] = [sp is not None for sp in parsed]
                self.h[i, : len(lines)] = [0.0 if sp is None else float(sp.threshold) for sp in parsed]

    def _spec_masks(self, objects):
        self.masks[:] = False
        for k in range(K_MAX):
            groups: dict = {}
            for i in np.flatnonzero(self.active[:, k]):
                groups.setdefault(self.specs[i][k], []).append(int(i))
            for spec, rows in groups.items():
                idx = np.array(rows)
                self.triggered[idx, k] |= stands_on(spec, objects[idx])
                self.masks[idx, k] = spec_mask(spec, objects[idx], self.triggered[idx, k])


def test_coded_masks_equal_spec_mask_for_every_grid_spec():
    rng = np.random.default_rng(0)
    specs = list(all_specs(GRID))
    objects = rng.choice([0, 1, 2, 9, 11, 12], size=(len(specs) * 8, 7, 7))
    rows = [specs[i % len(specs)] for i in range(len(objects))]
    triggered = rng.random(len(objects)) < 0.5
    masks, trig = coded_masks(np.stack([spec_code(s) for s in rows]), objects, triggered)
    for i, spec in enumerate(rows):
        t = triggered[i : i + 1] | stands_on(spec, objects[i : i + 1])
        assert trig[i] == t[0], spec
        assert np.array_equal(masks[i], spec_mask(spec, objects[i : i + 1], t)[0]), spec


def test_coded_masks_of_no_specs():
    masks, trig = coded_masks(np.zeros((0, 5), dtype=np.int64), np.zeros((0, 7, 7), dtype=np.int64), np.zeros(0, bool))
    assert masks.shape == (0, 7, 7) and trig.shape == (0,)


@pytest.mark.parametrize("seed", [0, 1])
def test_vectorised_bookkeeping_equals_the_per_spec_version_on_random_trajectories(seed):
    labels_new, labels_old = CorpusLabels(), CorpusLabels()
    new = PolcoObservation(make_vector_env("HazardWorld/Grid-v0", 12, max_steps=25), labels_new, "spec")
    old = PerSpecPolcoObservation(make_vector_env("HazardWorld/Grid-v0", 12, max_steps=25), labels_old, "spec")
    obs_n, _ = new.reset(seed=seed)
    obs_o, _ = old.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(80):  # three episodes per env, so restarts and sequential triggers are exercised
        for key in ("mask_c", "mask_b", "h_c"):
            assert np.array_equal(obs_n[key], obs_o[key]), key
        assert np.array_equal(new.triggered, old.triggered) and np.array_equal(new.active, old.active)
        a = rng.integers(0, 4, size=12)
        obs_n, _, _, _, info_n = new.step(a)
        obs_o, _, _, _, info_o = old.step(a)
        assert np.array_equal(info_n["polco_cost"], info_o["polco_cost"])
        assert np.array_equal(info_n["polco_excess"], info_o["polco_excess"])
    assert labels_new.calls < labels_old.calls / 4  # one batched parse per restart step, not one per episode
