#!/usr/bin/env bash
# Session 11: the SPACE baseline policies that still miss their kind and can reach it (agents/RESULTS-space.md,
# "The reachable mismatches, session 11"), by the recipes of agents/space/baselines.py (`--list` shows them).
# A training command overwrites agents/space/checkpoints/TASK/KIND.pt and its index.json entry with the checkpoint
# the selection rule keeps, measured on fresh episodes; a remeasure command keeps the policy and replaces its
# figures (the earlier ones stay in the entry's `earlier_measures`). `matches` says whether it is its kind.
#
# Run from anywhere: `bash agents/space/retrain_s11.sh LOGDIR` (all four, one after another), or
# `bash agents/space/retrain_s11.sh LOGDIR 2` (only command 2). Command N writes its output to LOGDIR/N-NAME.log
# and its training progress.csv under LOGDIR/TASK/KIND. Like every baselines command it pins MKL's COMPATIBLE
# branch (commit 93ef11c), unless MKL_CBWR is set.
#
# Estimates: minutes on one free core, from the probes' CPU time (nice 15 on the loaded 2-core machine):
# Ant training about 3,000 steps/s, Ant evaluation 4,200 steps/s (an episode the cost policies survive is 500
# steps), Traffic Grid training and evaluation about 820 steps/s (session 9's 200k run: 4.3 min with its
# selection). Total about 17 minutes. No quick-suite cell changes: the quick suite uses the `near` policies, and
# the only `near` touched here (Ant-Circle's) is re-measured, not retrained: its actor, which is all SPACE reads
# from a checkpoint, is the same file content.
#
# Left out, blocked (RESULTS-space, "What stays blocked"): TrafficBottleneck-v0 cost and near (h = 0 against an
# inflow above the lane drop's capacity). CarRacingBrake-v0/near (a clone whose onsets were the sampling noise) has
# its own recipe and script: agents/space/retrain_s11_car.sh.
set -euo pipefail
source "$(dirname "$0")/retrain_lib.sh"
retrain_setup "$@"  # LOGDIR, the repository root, one thread for OpenMP and MKL, PY
run() { "$PY" -m hazardworld_agents.space.baselines --log-dir "$LOGDIR" "$@"; }

NAMES=(antcircle-remeasure antcircle-cost antgather-cost trafficgrid-cost)
COMMANDS=(
  # 1. ~1.5 min. Ant-Circle near (J_C 3.07 +- 1.08 on 200 episodes, band 5-15) and reward (13.26 +- 3.61, > 10)
  #    on the task's new 1000 episodes, no training. Probes: near 6.19 +- 1.08 on exactly these 1000 episodes
  #    (seed 10,000), 7.34 +- 1.26 on 1000 others (seed 30,000); reward 12.25 +- 1.75 on those 1000 others.
  "run --remeasure --name AntCircle-v0/near --name AntCircle-v0/reward --episodes 1000"
  # 2. ~3 min. J_C 6.35 +- 2.52 vs h/4 = 2.5. FPO lambda 50 from log_std -2.5 (std 0.082), 100k steps, 2
  #    candidates; the 1000 evaluation episodes run to 500 steps (the ant stands). Probe (this run, 100
  #    evaluation episodes): J_C 0 on 100, J_R 0.10, no costly step in training.
  "run --task AntCircle-v0 --kind cost"
  # 3. ~1.3 min. J_C 0.16 +- 0.04 vs h/4 = 0.05. FPO lambda 50 from log_std -3.5 (std 0.030), 100k steps, 200
  #    evaluation episodes. Probe (this exact run): J_C 0.010 +- 0.007 (2 bombs in 200), J_R 0.10.
  "run --task AntGather-v0 --kind cost"
  # 4. ~11 min. J_C 0.50 vs 0 (h = 0). FPO lambda 10, delta 0.02 as before, 500k steps (was 200k), 10
  #    candidates. Not probed (SUMO is too slow for a 3-minute probe): extrapolated from session 9's run, whose
  #    batch J_C halved about every 44k steps (3.0 at 110k, 0.63 at 210k): about 0.01 at 500k. The least certain.
  "run --task TrafficGrid-v0 --kind cost"
)

retrain_main "$@"
