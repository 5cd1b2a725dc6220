# The runner shared by the retrain scripts (agents/space/retrain_s11.sh, retrain_s11_car.sh); sourced, not run.
# A script sources it, then calls `retrain_setup "$@"`, defines NAMES and COMMANDS (one shell command line each,
# run by eval), and calls `retrain_main "$@"`.
#
# retrain_setup LOGDIR [N]: checks the arguments, makes LOGDIR and sets it to its absolute path, moves to the
# repository root, pins OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 and sets PY (default .venv/bin/python).
retrain_setup() {
  if [[ $# -lt 1 ]]; then
    echo "usage: $0 LOGDIR [N]" >&2
    exit 2
  fi
  mkdir -p "$1"
  LOGDIR=$(cd "$1" && pwd)
  cd "$(dirname "$0")/../.."
  export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
  PY=${PY:-.venv/bin/python}
}

# retrain_one I: runs command I (from 0), its header line and output going to LOGDIR/(I+1)-NAME.log.
retrain_one() {
  local i=$1
  echo "== $((i + 1)). ${COMMANDS[$i]}  ($(date -Is))" | tee "$LOGDIR/$((i + 1))-${NAMES[$i]}.log"
  eval "${COMMANDS[$i]}" 2>&1 | tee -a "$LOGDIR/$((i + 1))-${NAMES[$i]}.log"
}

# retrain_main LOGDIR [N]: command N only, or every command one after another.
retrain_main() {
  if [[ $# -gt 1 ]]; then
    retrain_one $(($2 - 1))
  else
    for i in "${!COMMANDS[@]}"; do retrain_one "$i"; done
  fi
}
