#!/usr/bin/env bash
# Runs the peer IK solvers (roboticstoolbox ik_LM, TRAC-IK via pytracik) on swarmik's
# benchmark targets.  Usage, from anywhere:
#   bench/peers/run_peers.sh [peers.py flags, e.g. --robots ur5,panda7 --samples 1000]
# Environment: SAMPLES (default 10000), SEED (default 0), OUT (default results/peers).
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=bench/peers/.venv
SAMPLES=${SAMPLES:-10000}
SEED=${SEED:-0}
OUT=${OUT:-results/peers}

if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install -q -r bench/peers/requirements.txt
# TRAC-IK is optional: without it peers.py reports its rows as n/a.
"$VENV/bin/python" -m pip install -q -r bench/peers/requirements-tracik.txt \
  || echo "pytracik could not be installed; TRAC-IK rows will be n/a" >&2

# swarmik's Python package (crates/swarmik-py), for its rows beside the peers.
"$VENV/bin/python" -m pip install -q ./crates/swarmik-py \
  || echo "the swarmik Python package could not be built; its rows will be n/a" >&2

mkdir -p "$OUT"
cargo run -q -p swarmik --example bench_ik_targets -- "$OUT/targets" "$SAMPLES" "$SEED"
"$VENV/bin/python" bench/peers/peers.py --targets "$OUT/targets" "$@" | tee "$OUT/peers.md"
