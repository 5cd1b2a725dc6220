#!/usr/bin/env bash
# Car Racing `near` (agents/RESULTS-space.md, "Car Racing `near`"): clone the SPACE baseline again from the
# scripted driver's `near_bends` style (hazardworld/envs/car_racing/driver.py). That style has no nervous taps,
# brakes only for a bend sharper than 0.8 rad, and holds the brake (0.6) until it is down to the corner speed.
# That gives about 5 onsets per 1000 steps, each a run of about 5 braking frames. The style `near` made about 8.5
# onsets per 1000 steps, about 2.6 frames each. (Session 12: with a 0.3 hold the clone measured J_C 15.3: its
# sampled brake crossed 0 inside the light hold. Probes of the pedal, 0.6 / 1.0: J_C 4.0 / 6.8 on EVAL_SEED's
# episodes, 4.25 / 9.0 on SELECT_SEED's.)
# Command 1 records 10 full episodes of it (10,000 frames, about 50 braking events; the shipped clone had 2,000
# frames and 17) with the demonstrations command, into LOGDIR. Command 2 clones that file by the unchanged
# recipe (behaviour_cloning.py: the CNN, maximum likelihood, 15 epochs, batch 64, lr 1e-3). It measures the clone
# on 12 fresh episodes (EVAL_SEED; 4 sub-envs x 3, the same wall time as 10), and it overwrites
# agents/space/checkpoints/CarRacingBrake-v0/near.pt and the index.json entry. `matches` says whether J_C lies in
# the band 2.5-7.5. Seeds 1000-1009 are the episodes `--kind near --episodes 10 --max-steps 1000` would record.
#
# Run from anywhere: `bash agents/space/retrain_s11_car.sh LOGDIR` (both, one after the other), or
# `bash agents/space/retrain_s11_car.sh LOGDIR 2` (only command 2; it needs command 1's file). Command N writes
# its output to LOGDIR/N-NAME.log. The cloning command pins MKL's COMPATIBLE branch like the baselines command
# (unless MKL_CBWR is set) and records the platform under the entry's `numerics`.
#
# Estimates are minutes on one free core, from the probes' CPU time (nice 15 on the loaded 2-core machine).
# The driver records about 130 frames/s, cloning passes about 3,000 frames/s (15 epochs of 10,000 frames: about
# 50 s), and the evaluation steps about 110 env steps/s. Total about 5 minutes.
# Probe of the whole recipe with the 0.6 pedal (session 12, the same seeds and steps): demonstrations of 5, 5, 6,
# 6, 5, 4, 7, 4, 7, 6 onsets; the clone J_C 4.0 +- 0.49, J_R 756 on 12 episodes (EVAL_SEED).
#
# Changes a quick-suite input: the Car Racing quick-suite cells whose pi_B is `near` learned from the clone this
# replaces. Their figures stay those of the old clone until they are run again (93 min for the 7 Car Racing
# cells in session 8; not in this script: `python -m hazardworld_agents.space.suite --preset quick --task
# car-racing`).
set -euo pipefail
source "$(dirname "$0")/retrain_lib.sh"
retrain_setup "$@"  # LOGDIR, the repository root, one thread for OpenMP and MKL, PY
DEMOS="$LOGDIR/near_bends.npz"

NAMES=(record-near-bends clone-near)
COMMANDS=(
  # 1. ~1.5 min. 10 x 1000 steps of style near_bends; the log lists each episode's return and brake onsets.
  #    Probe (0.6 pedal): returns 786, 746, 710, 796, 724, 743, 741, 737, 746, 680.
  '"$PY" -m hazardworld.envs.car_racing.demos --style near_bends --episodes 10 --max-steps 1000 --seed 1000 --out "$DEMOS"'
  # 2. ~3 min: about 1 min cloning and 2 min for the 12 evaluation episodes (12,000 env steps). This
  #    overwrites CarRacingBrake-v0/near.pt and its index entry.
  '"$PY" -m hazardworld_agents.space.behaviour_cloning --kind near --demos "$DEMOS" --eval-episodes 12'
)

retrain_main "$@"
