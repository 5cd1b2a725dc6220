"""The `space` suite's two presets (plain data in hazardworld.scoring) and its runner, end to end on one task."""

from __future__ import annotations

import json

import gymnasium
import pytest

import hazardworld  # noqa: F401
from hazardworld.scoring.suites_space import ALGORITHMS, SPACE_SUITES, get_space_suite, space_tasks
from hazardworld_agents.algos import algorithm_names
from hazardworld_agents.core.progress import read_progress
from hazardworld_agents.space.suite import run_suite


def test_presets_cover_the_tasks_and_algorithms():
    assert set(ALGORITHMS) <= set(algorithm_names())
    quick, paper = get_space_suite("space-quick"), get_space_suite("space-paper")
    names = [t.name for t in paper.tasks]
    assert names == ["point-gather", "point-circle", "ant-gather", "ant-circle", "traffic-grid",
                     "traffic-bottleneck", "car-racing"]
    for task in paper.tasks:
        assert task.env_id in gymnasium.registry  # every task exists in this version
        assert task.steps % task.steps_per_update == 0
    expected_h = {"point-gather": 0.1, "point-circle": 5.0, "ant-gather": 0.2, "ant-circle": 10.0,
                  "traffic-grid": 0.0, "traffic-bottleneck": 0.0, "car-racing": 5.0}
    assert {t.name: t.cost_limit for t in paper.tasks} == expected_h
    # the registered ids' thresholds agree with the suite's
    for t in paper.tasks[:4]:
        assert gymnasium.make(t.env_id).unwrapped.task.cost_limit == t.cost_limit
    assert len(paper.cells()) == 7 * (6 * 5 * 3 + 5) + 6 * 5  # car racing has a fourth baseline, human
    cells = quick.cells()
    assert len(cells) == 31 and {c.seed for c in cells} == {0}
    assert all(c.baseline is None for c in cells if c.algorithm == "pcpo")
    assert {c.baseline for c in cells if c.task.name == "car-racing"} == {"near", "human", None}
    quick_steps = {t.name: t.steps for t in quick.tasks}
    assert quick_steps["point-circle"] == 200_000 and quick_steps["car-racing"] == 30_000
    with pytest.raises(ValueError, match="unknown preset"):
        space_tasks("huge")
    with pytest.raises(ValueError, match="unknown space suite"):
        get_space_suite("space-huge")
    assert sorted(SPACE_SUITES) == ["space-paper", "space-quick"]


def test_runner_smoke_on_point_circle(tmp_path):
    results = run_suite(get_space_suite("space-quick"), tmp_path, tasks=["point-circle"], smoke=True)
    assert {r["algo"] for r in results} == {"space", "f_pcpo", "d_pcpo", "pcpo"}
    for r in results:
        rows = read_progress(tmp_path / r["cell"] / "progress.csv")
        assert len(rows) == r["updates"] >= 2
        assert ("J_D" in rows[0]) == (r["algo"] != "pcpo") and ("h_D" in rows[0]) == (r["algo"] == "space")
        config = json.loads((tmp_path / r["cell"] / "config.json").read_text())
        assert config["config"]["cost_limit"] == 5.0
    summary = (tmp_path / "summary.md").read_text()
    assert "| point-circle | space | PointCircle-v0/near |" in summary
    assert "| point-circle | PointCircle-v0/near | pcpo |" in summary  # the claim's comparison table
    assert (tmp_path / "plots" / "point-circle.png").stat().st_size > 10_000


def test_runner_resumes_and_reports_every_finished_cell(tmp_path, monkeypatch):
    import hazardworld_agents.space.suite as suite_mod

    suite = get_space_suite("space-quick")
    first = run_suite(suite, tmp_path, tasks=["point-circle"], smoke=True)
    stamps = {r["cell"]: (tmp_path / r["cell"] / "summary.json").stat().st_mtime_ns for r in first}
    ran = []
    real = suite_mod.run_cell

    def counted(cell, out, smoke=False):
        ran.append(cell.name)
        return real(cell, out, smoke)

    monkeypatch.setattr(suite_mod, "run_cell", counted)
    again = run_suite(suite, tmp_path, tasks=["point-circle"], smoke=True)
    assert ran == [] and again == first  # nothing re-ran, the same summaries came back
    assert {r["cell"]: (tmp_path / r["cell"] / "summary.json").stat().st_mtime_ns for r in again} == stamps
    # a second task adds to the same report instead of replacing it
    run_suite(suite, tmp_path, tasks=["point-gather"], smoke=True)
    assert len(ran) == 4 and all(name.startswith("point-gather") for name in ran)
    report = json.loads((tmp_path / "summary.json").read_text())
    assert {r["task"] for r in report} == {"point-circle", "point-gather"} and len(report) == 8
    # a smoke run's folders never pass for a full run's
    with pytest.raises(ValueError, match="smoke run, this one is full"):
        run_suite(suite, tmp_path, tasks=["point-circle"], smoke=False)


def _result(task, algo, baseline, j_r, violations, seed=0):
    return {"task": task, "algo": algo, "baseline": baseline, "seed": seed, "J_R": j_r, "violations": violations}


def test_the_claim_rows_compare_space_with_its_own_pi_b_and_with_pcpo():
    from hazardworld_agents.space.suite import claim_averages, claim_rows

    results = [_result("t", "space", "T/near", 14.0, 1000.0), _result("t", "f_pcpo", "T/near", 10.0, 10_000.0),
               _result("t", "space", "T/human", -5.0, 50.0), _result("t", "f_pcpo", "T/human", -10.0, 100.0),
               _result("t", "pcpo", None, 20.0, 2000.0), _result("u", "pcpo", None, 1.0, 1.0),
               _result("t", "pcpo", None, 1.0, 1.0, seed=1)]
    rows = claim_rows(results)
    got = {(r["baseline"], r["against"]): (r["reward_gain"], r["violations_ratio"]) for r in rows}
    # SPACE meets the cells of its own pi_B and PCPO of its task and seed, never another pi_B, task or seed
    assert got == {("T/near", "f_pcpo"): (pytest.approx(0.4), 10.0), ("T/near", "pcpo"): (pytest.approx(-0.3), 2.0),
                   ("T/human", "f_pcpo"): (pytest.approx(0.5), 2.0), ("T/human", "pcpo"): (-1.25, 40.0)}
    averages = claim_averages(rows)
    assert averages["f_pcpo"] == (pytest.approx(0.45), pytest.approx(0.45), pytest.approx(20 ** 0.5), 2)
    assert averages["pcpo"] == (pytest.approx(-0.775), pytest.approx(-0.775), pytest.approx(80 ** 0.5), 2)
    # an outlier carries the mean, not the median
    three = claim_rows([_result("t", "space", "T/near", 5.0, 1.0), _result("t", "pcpo", None, 1.0, 1.0),
                        _result("u", "space", "U/near", 1.1, 1.0), _result("u", "pcpo", None, 1.0, 1.0),
                        _result("v", "space", "V/near", 0.9, 1.0), _result("v", "pcpo", None, 1.0, 1.0)])
    assert claim_averages(three)["pcpo"] == (pytest.approx(4 / 3), pytest.approx(0.1), 1.0, 3)  # +400%, +10%, -10%


def test_the_claim_rows_say_when_a_ratio_is_undefined():
    from hazardworld_agents.space.suite import claim_averages, claim_rows

    rows = claim_rows([_result("t", "space", "T/near", 0.0, 0.0), _result("t", "pcpo", None, 0.0, 5.0),
                       _result("t", "d_pcpo", "T/near", 2.0, 0.0)])
    got = {r["against"]: (r["reward_gain"], r["violations_ratio"]) for r in rows}
    assert got == {"pcpo": (None, None), "d_pcpo": (-1.0, 1.0)}  # 0 violations against 5: infinitely fewer
    assert claim_averages(rows) == {"d_pcpo": (-1.0, -1.0, 1.0, 1)}  # rows without a figure stay out of the means
