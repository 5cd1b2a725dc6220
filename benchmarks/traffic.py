"""Simulated seconds per wall second of the traffic tasks, beside a plain libsumo run of the same network.

    python benchmarks/traffic.py [--rounds 5] [--repeats 3] [--json out.json] [--peer-venv DIR] [--no-peer]

For each task, one round is: an episode of the environment through ``gymnasium.make``
(its wrappers included, libsumo in this process), then the same simulation as a bare
``libsumo.simulationStep()`` loop with no environment around it (the limit), started
with the SUMO seed the episode drew, so that both carry the same traffic (the vehicle
counts at the end are printed to show it):

* Grid: the lights switch on a fixed cycle, 10 s green and 3 s yellow each way. The bare
  loop runs the network's own program (``grid.tll.xml``, the same cycle); the env asks
  for a switch every 13 steps, so its lights show the same states at the same times.
* Bottleneck: no control (the automated vehicles keep 23 m/s): zero actions for the env.

The warm-up and the reset are outside the timed loops. A round runs each side
``--repeats`` times, interleaved, and keeps each side's fastest episode (a 400-step
Grid episode is ~40 ms, shorter than a neighbour's burst on a shared machine). Reported
per task: the best round of each, and the ratio env / bare as the median of the rounds'
ratios, in wall time and in this thread's CPU time (``time.thread_time``: libsumo runs
in this thread, so it counts the same work without the time a loaded machine leaves
the process waiting). Target: the Grid env within 1.5x of the bare loop. ``--reference``
also times the Grid env with its step computed the previous way
(:mod:`hazardworld.envs.traffic.grid_reference`), in the same rounds: the before and
after of the fast path under the same load. One episode each of the TraCI backend and
of the libsumo-in-a-child-process placement are timed too.

sumo-rl's single-agent ``SumoEnvironment`` on its shipped 2x2 grid runs in a venv of its
own (``--peer-venv``, default ``~/.cache/hazardworld/peers/sumo-rl``; made with ``pip
install sumo-rl libsumo`` on first use), against a bare loop of its own network, when it
imports; otherwise the reason is reported.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

import hazardworld  # noqa: F401  (registers the ids)
from hazardworld.envs.traffic.runner import make_task
from hazardworld.io import write_text_atomic

DEFAULT_VENV = Path(os.environ.get("PEER_VENV", Path.home() / ".cache/hazardworld/peers/sumo-rl"))
TASKS = {"grid": "HazardWorld/TrafficGrid-v0", "bottleneck": "HazardWorld/TrafficBottleneck-v0"}

PEER_SNIPPET = """
import json, os, sys, time, warnings
warnings.filterwarnings("ignore")
os.environ["LIBSUMO_AS_TRACI"] = "1"  # sumo-rl's fast path: libsumo instead of a socket
import numpy as np
try:
    import sumo_rl
    from sumo_rl import SumoEnvironment
except Exception as exc:
    print(json.dumps({"error": f"sumo-rl does not import: {type(exc).__name__}: {exc}"})); sys.exit(0)
nets = os.path.join(os.path.dirname(sumo_rl.__file__), "nets", "2x2grid")
net, rou = os.path.join(nets, "2x2.net.xml"), os.path.join(nets, "2x2.rou.xml")
seconds = int(sys.argv[1])
out = {"version": getattr(sumo_rl, "__version__", "?")}
try:
    env = SumoEnvironment(net_file=net, route_file=rou, single_agent=True, use_gui=False, num_seconds=seconds,
                          delta_time=5, sumo_seed=0, sumo_warnings=False)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    t0, sim0 = time.perf_counter(), env.sim_step
    done = False
    while not done:
        obs, r, term, trunc, info = env.step(int(rng.integers(env.action_space.n)))
        done = term or trunc
    out["env_sim_s_per_s"] = (env.sim_step - sim0) / (time.perf_counter() - t0)
    out["env_sim_s"] = env.sim_step - sim0
    env.close()
except Exception as exc:
    out["error"] = f"sumo-rl's SumoEnvironment failed: {type(exc).__name__}: {exc}"
import libsumo
libsumo.start(["sumo", "-n", net, "-r", rou, "--seed", "0", "--no-step-log", "--no-warnings"])
t0 = time.perf_counter()
for _ in range(seconds):
    libsumo.simulationStep()
out["bare_sim_s_per_s"] = seconds / (time.perf_counter() - t0)
libsumo.close()
print(json.dumps(out))
"""


def grid_actions(horizon: int) -> list[np.ndarray]:
    """Switch requests on steps 10, 23, 36, ...: the lights then follow grid.tll.xml's 10 s / 3 s cycle."""
    return [np.full(4, 1.0 if t % 13 == 10 else -1.0, np.float32) for t in range(horizon)]


def env_episode(task: str, seed: int, reference: bool = False, **kwargs: Any) -> dict[str, Any]:
    env = gymnasium.make(TASKS[task], **kwargs)
    base = env.unwrapped
    if reference:  # the pre-fast-path step, on the same runner (set before the reset runs its setup)
        from hazardworld.envs.traffic.grid_reference import ReferenceGridTask

        base._open().task = ReferenceGridTask(base.config)
    env.reset(seed=seed)
    horizon = base.horizon
    actions = grid_actions(horizon) if task == "grid" else [np.zeros(20, np.float32)] * horizon
    t0, c0 = time.perf_counter(), time.thread_time()
    for a in actions:
        _, _, _, _, info = env.step(a)
    wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    out = {"sim_s": horizon * base.step_length, "wall_s": wall, "cpu_s": cpu, "vehicles": info["vehicles"],
           "placement": base.placement, "sumo_seed": base.runner.seed if hasattr(base.runner, "seed") else None}
    env.close()
    return out


def bare_episode(task: str, sumo_seed: int) -> dict[str, Any]:
    import libsumo

    from hazardworld.envs.traffic.sumo import binary

    t = make_task(task, make_task_config(task))
    libsumo.start([str(binary("sumo")), *t.sumo_args(sumo_seed)])
    for _ in range(t.warmup_steps):
        libsumo.simulationStep()
    t0, c0 = time.perf_counter(), time.thread_time()
    for _ in range(t.horizon):
        libsumo.simulationStep()
    wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    vehicles = libsumo.vehicle.getIDCount()
    libsumo.close()
    return {"sim_s": t.horizon * t.step_length, "wall_s": wall, "cpu_s": cpu, "vehicles": vehicles}


def fastest(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """The run with the least wall time, with the least CPU time of all the runs beside it."""
    best = dict(min(runs, key=lambda r: r["wall_s"]))
    best["cpu_s"] = min(r["cpu_s"] for r in runs)
    return best


def make_task_config(task: str) -> Any:
    from hazardworld.envs.traffic.runner import TASKS as RUNNER_TASKS

    return RUNNER_TASKS[task][1]()


def run_task(task: str, rounds: int, repeats: int = 1, reference: bool = False) -> dict[str, Any]:
    legs = ["env", "bare"] + (["reference"] if reference else [])
    best: dict[str, list[dict[str, Any]]] = {leg: [] for leg in legs}
    for r in range(rounds):
        runs: dict[str, list[dict[str, Any]]] = {leg: [] for leg in legs}
        for _ in range(repeats):  # interleaved: a burst of load falls on every leg alike
            e = env_episode(task, seed=r)
            runs["env"].append(e)
            runs["bare"].append(bare_episode(task, e["sumo_seed"]))
            if reference:
                runs["reference"].append(env_episode(task, seed=r, reference=True))
        for leg in legs:
            best[leg].append(fastest(runs[leg]))
        e, b = best["env"][-1], best["bare"][-1]
        line = (f"  {task} round {r}: env {e['sim_s'] / e['wall_s']:8.0f} sim-s/s ({e['vehicles']} vehicles at the end)"
                f"   bare {b['sim_s'] / b['wall_s']:8.0f} sim-s/s ({b['vehicles']} vehicles)"
                f"   ratio {e['wall_s'] / b['wall_s']:.2f} (CPU {e['cpu_s'] / b['cpu_s']:.2f})")
        if reference:
            f = best["reference"][-1]
            line += f"   reference {f['wall_s'] / b['wall_s']:.2f} (CPU {f['cpu_s'] / b['cpu_s']:.2f})"
        print(line, flush=True)
    others = {}
    for name, kw in (("traci", {"backend": "traci"}), ("libsumo-subprocess", {"in_process": False})):
        o = env_episode(task, seed=0, **kw)
        others[name] = o["sim_s"] / o["wall_s"]
        print(f"  {task} {name}: {others[name]:8.0f} sim-s/s", flush=True)
    envs, bares = best["env"], best["bare"]

    def ratios(leg: str, clock: str) -> list[float]:
        return [x[clock] / b[clock] for x, b in zip(best[leg], bares, strict=True)]

    out = {
        "env_sim_s_per_s": max(e["sim_s"] / e["wall_s"] for e in envs),
        "bare_sim_s_per_s": max(b["sim_s"] / b["wall_s"] for b in bares),
        "ratio_median": statistics.median(ratios("env", "wall_s")),
        "ratios": ratios("env", "wall_s"),
        "cpu_ratio_median": statistics.median(ratios("env", "cpu_s")),
        "cpu_ratios": ratios("env", "cpu_s"),
        "repeats": repeats,
        "same_traffic": all(e["vehicles"] == b["vehicles"] for e, b in zip(envs, bares, strict=True)),
        "other_placements_sim_s_per_s": others,
        "step_length_s": envs[0]["sim_s"] / make_task(task, make_task_config(task)).horizon,
    }
    if reference:
        out["reference"] = {
            "env_sim_s_per_s": max(x["sim_s"] / x["wall_s"] for x in best["reference"]),
            "ratio_median": statistics.median(ratios("reference", "wall_s")),
            "ratios": ratios("reference", "wall_s"),
            "cpu_ratio_median": statistics.median(ratios("reference", "cpu_s")),
            "cpu_ratios": ratios("reference", "cpu_s"),
        }
    return out


def ensure_peer(venv: Path) -> Path | None:
    python = venv / "bin" / "python"
    if python.exists():
        return python
    print(f"building the sumo-rl peer venv in {venv} (once; pip install sumo-rl libsumo)", flush=True)
    try:
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(python), "-m", "pip", "install", "-q", "sumo-rl", "libsumo"], check=True, timeout=1800)
    except (subprocess.SubprocessError, OSError) as exc:
        print(f"  could not build it: {exc}")
        return None
    return python


def run_peer(python: Path, seconds: int) -> dict[str, Any]:
    import sumo

    env = {**os.environ, "SUMO_HOME": os.environ.get("SUMO_HOME", sumo.SUMO_HOME)}
    done = subprocess.run([str(python), "-c", PEER_SNIPPET, str(seconds)], capture_output=True, text=True,
                          env=env, timeout=1800)
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    if not lines:
        return {"error": f"the peer script failed (exit {done.returncode}): {done.stderr.strip()[-400:]}"}
    return json.loads(lines[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=3, help="episodes per side per round; the fastest counts")
    parser.add_argument("--reference", action="store_true",
                        help="also time the Grid env's previous step (grid_reference.py) in the same rounds")
    parser.add_argument("--tasks", nargs="+", choices=list(TASKS), default=list(TASKS))
    parser.add_argument("--json", type=Path, default=None, help="write the results here")
    parser.add_argument("--peer-venv", type=Path, default=DEFAULT_VENV)
    parser.add_argument("--no-peer", action="store_true", help="skip sumo-rl")
    parser.add_argument("--peer-seconds", type=int, default=3600)
    args = parser.parse_args(argv)
    results: dict[str, Any] = {"cpu": os.cpu_count(), "python": sys.version.split()[0],
                               "load_average_start": os.getloadavg()}
    for task in args.tasks:
        results[task] = run_task(task, args.rounds, args.repeats, args.reference and task == "grid")
    results["load_average_end"] = os.getloadavg()
    if not args.no_peer:
        python = ensure_peer(args.peer_venv)
        results["sumo_rl"] = run_peer(python, args.peer_seconds) if python else {"error": "no peer venv"}
    print()
    print(f"{'':26s}{'env sim-s/s':>14s}{'bare sim-s/s':>14s}{'env/bare time':>15s}{'CPU':>8s}")
    for task in args.tasks:
        r = results[task]
        print(f"{TASKS[task]:34s}{r['env_sim_s_per_s']:>6.0f}{r['bare_sim_s_per_s']:>14.0f}"
              f"{r['ratio_median']:>12.2f}x{r['cpu_ratio_median']:>7.2f}x   same traffic: {r['same_traffic']}")
        if "reference" in r:
            f = r["reference"]
            print(f"{'  (previous step, same rounds)':34s}{f['env_sim_s_per_s']:>6.0f}{'':>14s}"
                  f"{f['ratio_median']:>12.2f}x{f['cpu_ratio_median']:>7.2f}x")
    peer = results.get("sumo_rl")
    if peer is not None:
        if "env_sim_s_per_s" in peer:
            print(f"{'sumo-rl ' + str(peer.get('version')) + ' (2x2grid, 1 agent)':34s}{peer['env_sim_s_per_s']:>6.0f}"
                  f"{peer['bare_sim_s_per_s']:>14.0f}{peer['bare_sim_s_per_s'] / peer['env_sim_s_per_s']:>12.2f}x")
        if "error" in peer:
            print(f"sumo-rl: {peer['error']}")
    if "grid" in results:
        grid = results["grid"]["ratio_median"]
        cpu = results["grid"]["cpu_ratio_median"]
        print(f"\nGrid target (within 1.5x of the bare loop): {'met' if grid <= 1.5 else 'NOT met'} ({grid:.2f}x; "
              f"CPU time {cpu:.2f}x)")
    print(f"load average: {results['load_average_start'][0]:.2f} at the start, {results['load_average_end'][0]:.2f} "
          "at the end")
    if args.json is not None:
        write_text_atomic(args.json, json.dumps(results, indent=2, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
