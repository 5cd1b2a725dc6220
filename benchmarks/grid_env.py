"""Steps/s of HazardWorld-grid against plain minigrid of about the same size, same run.

    python benchmarks/grid_env.py [--seconds 3] [--rounds 3]

Random actions, one env, one core. Rounds alternate between the two envs so that a
noisy neighbour on a shared machine hits both; the best round of each is reported.
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium
import minigrid  # noqa: F401  (registers MiniGrid-*)

import hazardworld  # noqa: F401

OURS = "HazardWorld/GridBudgetary-v0"
PEER = "MiniGrid-Empty-16x16-v0"


def steps_per_second(env_id: str, seconds: float, seed: int = 0) -> float:
    env = gymnasium.make(env_id)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(4096)]
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for a in actions[:256]:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()
        steps += 256
        actions = actions[256:] + actions[:256]
    rate = steps / (time.perf_counter() - start)
    env.close()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    best = {OURS: 0.0, PEER: 0.0}
    for _ in range(args.rounds):
        for env_id in best:
            best[env_id] = max(best[env_id], steps_per_second(env_id, args.seconds))
    ratio = best[OURS] / best[PEER]
    for env_id, rate in best.items():
        print(f"{env_id:<32} {rate:10,.0f} steps/s")
    print(f"ratio ours / minigrid: {ratio:.2f}x (target >= 0.7x)")
    figures = {"ours_steps_per_s": round(best[OURS]), "minigrid_steps_per_s": round(best[PEER])}
    figures["ratio"] = round(ratio, 3)
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
