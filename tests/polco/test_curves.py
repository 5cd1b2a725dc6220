from __future__ import annotations

import json

import numpy as np
import pytest

from hazardworld_agents.polco.curves import group_runs, plot_seed_bands, seed_band, trailing_mean


def _run(root, name, label, j_r):
    run = root / name
    run.mkdir()
    (run / "config.json").write_text(json.dumps({"agent": {"name": label}}))
    (run / "summary.json").write_text("{}")
    lines = ["update,J_R,J_C_true,J_C,episode_length"]
    lines += [f"{k + 1},{v},{2 * v},0,{200 - k}" for k, v in enumerate(j_r)]
    (run / "progress.csv").write_text("\n".join(lines) + "\n")
    return run


def test_seed_band_mean_min_max_cut_to_the_shortest(tmp_path):
    _run(tmp_path, "a_s0", "A", [1, 2, 3, 4])
    _run(tmp_path, "a_s1", "A", [3, 4, 5])
    _run(tmp_path, "b_s0", "B", [0, 0])
    (tmp_path / "unfinished").mkdir()
    groups = group_runs(tmp_path)
    assert {k: [p.name for p in v] for k, v in groups.items()} == {"A": ["a_s0", "a_s1"], "B": ["b_s0"]}
    from hazardworld_agents.polco.curves import read_progress

    u, mean, lo, hi = seed_band([read_progress(p) for p in groups["A"]], "J_R", 1)
    assert u.tolist() == [1, 2, 3] and mean.tolist() == [2, 3, 4] and lo.tolist() == [1, 2, 3]
    assert hi.tolist() == [3, 4, 5]
    png = plot_seed_bands(groups, tmp_path / "out.png", window=2)
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_trailing_mean_bad_window():
    assert trailing_mean(np.array([2.0]), 5).tolist() == [2.0]
    with pytest.raises(ValueError, match="window must be >= 1, got 0"):
        trailing_mean(np.array([1.0]), 0)


def test_unnamed_runs_group_by_agent(tmp_path):
    for name in ("polco-robot_s0", "polco-robot_s1"):
        run = _run(tmp_path, name, "", [1, 2])
        (run / "config.json").write_text(json.dumps({"agent": {"agent": "polco-robot", "name": ""}}))
    assert {k: len(v) for k, v in group_runs(tmp_path).items()} == {"polco-robot": 2}
