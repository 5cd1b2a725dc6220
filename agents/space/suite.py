"""Run the `space` suite (:mod:`hazardworld.scoring.suites_space`): train every cell, then tabulate and plot.

Each cell (task, algorithm, baseline pi_B, seed) is a run folder under OUT (config.json, progress.csv with J_D
and h_D for SPACE, checkpoint.pt, plots/, summary.json). A baseline that is not shipped is made first (the core
trainer of :mod:`hazardworld_agents.space.baselines`; Car Racing: behaviour cloning). Then ``OUT/summary.md``
(final J_R and J_C: means of the last 3 updates; violations: the true cost summed over all training) and
``OUT/plots/TASK.png`` (J_R, J_C, J_D and h_D against updates, one line per cell).

Command: ``python -m hazardworld_agents.space.suite --preset quick --out runs/space-quick --workers 2``;
``--smoke`` runs every cell for two tiny updates (the wiring, not the result). Resumable: a cell whose
``summary.json`` exists is kept, not re-run, so a killed run (or one task at a time) continues where it stopped.

The command runs MKL in its ``COMPATIBLE`` branch (:mod:`hazardworld_agents.core.numerics`), so that a seed
gives the same cell, bit for bit, on every x86 machine with the same package versions. Without it, the ant
cells change with the CPU. Each cell's config.json records this under ``numerics`` (CPU, versions, MKL
branch). It costs about 10% of an ant cell's time and 35% of a point cell's. An explicit ``MKL_CBWR`` wins;
``MKL_CBWR=`` (empty) leaves MKL's own per-CPU kernels.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path
from typing import Any

from hazardworld.io import atomic_path, write_text_atomic
from hazardworld.scoring.suites_space import Cell, SpaceSuite, get_space_suite, space_defaults
from hazardworld_agents.algos.registry import get_algorithm
from hazardworld_agents.core.numerics import numeric_platform, pin_mkl_branch
from hazardworld_agents.core.policy_io import named_encoder_factory
from hazardworld_agents.core.progress import read_progress
from hazardworld_agents.core.rollout import make_vector_env
from hazardworld_agents.core.run import RunFolder

SMOKE = {"steps": 2_000, "steps_per_update": 1_000, "critic_epochs": 1}


def baseline_name(cell: Cell) -> str | None:
    return None if cell.baseline is None else f"{cell.task.env_id.rsplit('/', 1)[-1]}/{cell.baseline}"


def ensure_baseline(cell: Cell, smoke: bool = False) -> str | None:
    """The cell's baseline name, making the checkpoint first when it is not shipped."""
    from hazardworld_agents.algos.space import SHIPPED

    name = baseline_name(cell)
    if name is None or (SHIPPED / f"{name}.pt").is_file():
        return name
    from hazardworld_agents.space.baselines import TASKS, BaselineTask, train_baseline, update_index

    if cell.task.extra == "car-racing":
        from hazardworld_agents.space.behaviour_cloning import BCConfig, make_car_baseline

        entry = make_car_baseline(cell.baseline, episodes=1 if smoke else 4, max_steps=100 if smoke else 500,
                                  eval_episodes=1, config=BCConfig(epochs=1 if smoke else 15))
    else:
        short = cell.task.env_id.rsplit("/", 1)[-1]
        task = TASKS.get(short) or BaselineTask(cell.task.env_id, cell.task.cost_limit, 50_000, eval_episodes=10,
                                                hidden=tuple(cell.task.config.get("hidden", (64, 64))))
        entry = train_baseline(task, cell.baseline, steps=2_000 if smoke else None)
    update_index([entry])
    return name


def run_cell(cell: Cell, out: Path, smoke: bool = False) -> dict[str, Any]:
    """Train one cell into out/CELL and return its summary."""
    folder = out / cell.name
    steps = SMOKE["steps"] if smoke else cell.task.steps
    overrides = cell.task.algo_config()
    if smoke:
        overrides.update({k: v for k, v in SMOKE.items() if k != "steps"})
    name = ensure_baseline(cell, smoke)
    cls = get_algorithm(cell.algorithm)
    keys = set(cls.config_cls.keys())
    if cell.algorithm.startswith("space"):
        overrides.update(space_defaults())
    if name is not None:
        overrides["baseline"] = name
    encoder = overrides.pop("encoder", "default")
    overrides = {k: v for k, v in overrides.items() if k in keys}
    config = cls.config_cls.from_dict({k: list(v) if isinstance(v, tuple) else v for k, v in overrides.items()})
    env = make_vector_env(cell.task.env_id, config.num_envs, **dict(cell.task.env_kwargs))
    factory = named_encoder_factory(encoder, config.normalize_obs)
    learner = cls(env, config, seed=cell.seed, encoder_factory=factory)
    run = RunFolder(folder, tensorboard=False)
    run.write_config({"algo": cell.algorithm, "env_id": cell.task.env_id, "env_kwargs": dict(cell.task.env_kwargs),
                      "steps": steps, "seed": cell.seed, "baseline": name, "encoder": encoder,
                      "config": config.to_dict(), "numerics": numeric_platform()})
    t0 = time.perf_counter()
    try:
        rows = learner.learn(steps, log=run.log)
    finally:
        run.close()
        learner.close()
    run.save_checkpoint(learner.state_dict())
    summary = cell_summary(cell, rows, time.perf_counter() - t0, name) | {"smoke": smoke}
    run.write_summary(summary)
    return summary


def cell_summary(cell: Cell, rows: Sequence[dict[str, float]], wall_s: float, baseline: str | None) -> dict:
    last = rows[-3:]

    def mean(key: str) -> float | None:
        vals = [r[key] for r in last if key in r and math.isfinite(r[key])]
        return sum(vals) / len(vals) if vals else None

    return {"cell": cell.name, "task": cell.task.name, "algo": cell.algorithm, "baseline": baseline,
            "seed": cell.seed, "updates": len(rows), "env_steps": int(rows[-1]["env_steps"]),
            "wall_time_s": round(wall_s, 1), "steps_per_s": round(rows[-1]["env_steps"] / wall_s, 1),
            "cost_limit": cell.task.cost_limit, "J_R": mean("J_R"), "J_C": mean("J_C_true"), "J_D": mean("J_D"),
            "violations": rows[-1]["cumulative_cost"]}


def _run(args: tuple[Cell, Path, bool]) -> dict[str, Any]:
    return run_cell(*args)


def run_suite(suite: SpaceSuite, out: str | Path, workers: int = 1, tasks: Sequence[str] | None = None,
              smoke: bool = False) -> list[dict[str, Any]]:
    out = Path(out)
    cells = [c for c in suite.cells() if tasks is None or c.task.name in tasks]
    if not cells:
        raise ValueError(f"no cells; valid tasks: {', '.join(t.name for t in suite.tasks)}")
    from tqdm import tqdm

    todo = [c for c in cells if finished(out, c, smoke) is None]  # resumable: a finished cell is never re-run
    # baselines first, in this process (two workers must not make the same one at once)
    for cell in tqdm(todo, desc="baselines", unit="cell"):
        ensure_baseline(cell, smoke)
    jobs = [(c, out, smoke) for c in todo]
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            list(tqdm(pool.map(_run, jobs), total=len(jobs), desc=suite.name, unit="cell"))
    else:
        for j in tqdm(jobs, desc=suite.name, unit="cell"):
            _run(j)
    results = [r for c in cells if (r := finished(out, c, smoke)) is not None]
    # the report covers every finished cell of the suite in OUT, so runs of single tasks add up
    write_report(suite, out, [r for c in suite.cells() if (r := finished(out, c, smoke)) is not None])
    return results


def finished(out: Path, cell: Cell, smoke: bool = False) -> dict[str, Any] | None:
    """The summary of a cell that ran to the end in OUT (written last, atomically), else None.

    A smoke cell's summary never stands in for a real one, nor the other way round.
    """
    path = out / cell.name / "summary.json"
    if not path.is_file():
        return None
    summary = json.loads(path.read_text("utf-8"))
    if bool(summary.get("smoke", False)) != smoke:
        raise ValueError(f"{path} is a {'smoke' if summary.get('smoke') else 'full'} run, this one is "
                         f"{'smoke' if smoke else 'full'}: use another --out")
    return summary


def write_report(suite: SpaceSuite, out: Path, results: Sequence[dict[str, Any]]) -> Path:
    """summary.json, summary.md and one plot per task (J_R, J_C, J_D, h_D against updates)."""
    write_text_atomic(out / "summary.json", json.dumps(list(results), indent=2) + "\n")
    write_text_atomic(out / "summary.md", summary_markdown(suite.name, results))
    for task in sorted({r["task"] for r in results}):
        plot_task(out, task, [r for r in results if r["task"] == task])
    return out / "summary.md"


def summary_markdown(title: str, results: Sequence[dict[str, Any]]) -> str:
    """The table of cells, then SPACE against each comparison (:func:`claim_rows`, :func:`claim_averages`)."""
    fmt = lambda v: "" if v is None else f"{v:.3f}"  # noqa: E731
    lines = [f"# {title}", "", "| task | algorithm | pi_B | seed | updates | J_R | J_C (h) | J_D | violations |"
             " steps/s |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        lines.append(f"| {r['task']} | {r['algo']} | {r['baseline'] or '-'} | {r['seed']} | {r['updates']} | "
                     f"{fmt(r['J_R'])} | {fmt(r['J_C'])} ({r['cost_limit']:g}) | {fmt(r['J_D'])} | "
                     f"{r['violations']:.1f} | {r['steps_per_s']:.0f} |")
    comparisons = claim_rows(results)
    if comparisons:
        lines += ["", "## SPACE against each comparison (the research's claim: about 40% more reward, 10x fewer "
                  "violations)", "", "reward gain: (J_R of SPACE - J_R of the other) / |J_R of the other|; "
                  "x fewer violations: the other's training violations / SPACE's.", "",
                  "| task | pi_B | against | reward gain | x fewer violations |", "|---|---|---|---|---|"]
        lines += [f"| {c['task']} | {c['baseline']} | {c['against']} | {_signed_percent(c['reward_gain'])} | "
                  f"{_times(c['violations_ratio'])} |" for c in comparisons]
        for against, (gain, median, ratio, n) in claim_averages(comparisons).items():
            lines.append(f"\n{against}, {n} rows: reward gain {_signed_percent(gain)} on average (median "
                         f"{_signed_percent(median)}), geometric mean {_times(ratio)} fewer violations.")
    return "\n".join(lines) + "\n"


def claim_rows(results: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """SPACE's cell against every other cell of its task and seed that learnt from the same pi_B, and against
    PCPO (no pi_B): the relative reward gain and how many times fewer training violations SPACE had.

    A gain is None where the other's J_R is 0; a ratio is None where SPACE had no violations and the other did
    (infinitely fewer), and 1.0 where neither had any."""
    rows = []
    for space in (r for r in results if r["algo"] == "space"):
        peers = [r for r in results if r["task"] == space["task"] and r["seed"] == space["seed"]
                 and r["algo"] != "space" and r["baseline"] in (space["baseline"], None)]
        for other in peers:
            gain = None if other["J_R"] == 0 else (space["J_R"] - other["J_R"]) / abs(other["J_R"])
            if space["violations"] > 0:
                ratio = other["violations"] / space["violations"]
            else:
                ratio = 1.0 if other["violations"] == 0 else None
            rows.append({"task": space["task"], "baseline": space["baseline"], "seed": space["seed"],
                         "against": other["algo"], "reward_gain": gain, "violations_ratio": ratio})
    return rows


def claim_averages(rows: Sequence[dict[str, Any]]) -> dict[str, tuple[float, float, float, int]]:
    """Per compared algorithm: (mean reward gain, median reward gain, geometric mean of the violation ratios,
    rows), over the rows where both are defined. The research averages per-task figures; the median is beside
    the mean because one task whose other cell barely learnt (a gain of +400%) can carry a mean alone."""
    out = {}
    for against in dict.fromkeys(r["against"] for r in rows):
        usable = [r for r in rows if r["against"] == against and r["reward_gain"] is not None
                  and r["violations_ratio"] is not None and r["violations_ratio"] > 0]
        if usable:
            gains = sorted(r["reward_gain"] for r in usable)
            mid = len(gains) // 2
            median = gains[mid] if len(gains) % 2 else (gains[mid - 1] + gains[mid]) / 2
            ratio = math.exp(sum(math.log(r["violations_ratio"]) for r in usable) / len(usable))
            out[against] = (sum(gains) / len(gains), median, ratio, len(usable))
    return out


def _signed_percent(value: float | None) -> str:
    return "n/a" if value is None else f"{100 * value:+.1f}%"


def _times(value: float | None) -> str:
    return "inf" if value is None else f"{value:.2f}x"


def plot_task(out: Path, task: str, results: Sequence[dict[str, Any]]) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(16, 3.6))
    for r in results:
        rows = read_progress(out / r["cell"] / "progress.csv")
        x = [row["update"] for row in rows]
        label = f"{r['algo']} ({r['baseline'] or 'no pi_B'})"
        for ax, key in zip(axes, ("J_R", "J_C_true", "J_D", "h_D"), strict=True):
            if key in rows[0]:
                ax.plot(x, [row[key] for row in rows], label=label)
    axes[1].axhline(results[0]["cost_limit"], color="k", linestyle="--", linewidth=1, label="h_C")
    for ax, name in zip(axes, ("J_R", "J_C", "J_D (KL to pi_B per step)", "h_D"), strict=True):
        ax.set(xlabel="update", ylabel=name)
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=7)
    fig.suptitle(task)
    fig.tight_layout()
    path = out / "plots" / f"{task}.png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=100)
    plt.close(fig)
    return path


def resized(suite: SpaceSuite, steps: int | None, batch: int | None) -> SpaceSuite:
    """The suite with every task's step budget and/or batch replaced (a labelled small run, not the preset)."""
    tasks = tuple(
        replace(t, steps=steps or t.steps, steps_per_update=batch or t.steps_per_update) for t in suite.tasks
    )
    return replace(suite, name=f"{suite.name} (resized: steps {steps}, batch {batch})", tasks=tasks)


def main(argv: Sequence[str] | None = None) -> int:
    pin_mkl_branch()  # before any tensor work: MKL reads it at its first call
    p = argparse.ArgumentParser(prog="python -m hazardworld_agents.space.suite", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--preset", default="quick", choices=("quick", "paper"))
    p.add_argument("--out", default=None, help="default runs/space-PRESET")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--task", action="append", help="only these tasks (repeatable)")
    p.add_argument("--smoke", action="store_true", help="two tiny updates per cell: checks the wiring")
    p.add_argument("--steps", type=int, help="replace every task's training steps (small runs)")
    p.add_argument("--batch", type=int, help="replace every task's steps_per_update (small runs)")
    p.add_argument("--list", action="store_true", help="print the cells and exit")
    args = p.parse_args(argv)
    suite = get_space_suite(f"space-{args.preset}")
    if args.steps or args.batch:
        suite = resized(suite, args.steps, args.batch)
    if args.list:
        for c in suite.cells():
            print(f"{c.name:<48} {c.task.env_id:<34} steps={c.task.steps}")
        return 0
    run_suite(suite, args.out or f"runs/space-{args.preset}", args.workers, args.task, args.smoke)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
