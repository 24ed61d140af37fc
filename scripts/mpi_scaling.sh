#!/usr/bin/env bash
# Issue 14, item 5: the MPI engine's throughput on this machine against the rayon engine at the
# same thread count, its per-chunk and per-design overhead, and the optimiser's serial work per
# generation, written as JSON lines to $OUT (default target/mpi-scaling.jsonl); then the
# projection of scripts/mpi_projection.py from them. Needs a build with the feature:
#     cargo build --release --features mpi
# and OpenMPI (apt-get install openmpi-bin libopenmpi-dev). Run it on an otherwise idle machine.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-${CARGO_TARGET_DIR:-target}/release/towsteer}
OUT=${OUT:-${CARGO_TARGET_DIR:-target}/mpi-scaling.jsonl}
QUICK=${QUICK:-0}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 TOWSTEER_ENGINE_STATS=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
: > "$OUT"

# Repeats of each throughput run; the fastest is kept (the machine is shared: the others only
# add other people's load).
REPEATS=${REPEATS:-3}

# One run, $REPEATS times: a label, the environment and the command; appends the fastest as
# {label, wall_s, engine_stats, mpi_stats} to $OUT.
measure() {
  local label=$1 repeats=$2; shift 2
  local t0 t1 k
  : > "$tmp/runs"
  for k in $(seq "$repeats"); do
    t0=$(date +%s.%N)
    env "$@" > /dev/null 2> "$tmp/err"
    t1=$(date +%s.%N)
    python3 - "$label" "$t0" "$t1" "$tmp/err" >> "$tmp/runs" <<'PY'
import json, sys
label, t0, t1, err = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
rec = {"label": label, "wall_s": t1 - t0}
for line in open(err):
    line = line.strip()
    if line.startswith("{"):
        try:
            rec.update(json.loads(line))
        except ValueError:
            pass
print(json.dumps(rec))
PY
  done
  python3 -c 'import json, sys; runs = [json.loads(l) for l in open(sys.argv[1])]; print(json.dumps(min(runs, key=lambda r: r["wall_s"])))' "$tmp/runs" >> "$OUT"
  tail -n 1 "$OUT" | cut -c 1-160
}

# The throughput workload: a robust optimum, 20 designs x 100 analyses a generation, 5 batches.
work=(optimise --objective mean-effective --samples 99 --pop 20 --gens 4 --seed 1 --json)
for t in 1 2 3; do
  measure "rayon-$t" "$REPEATS" RAYON_NUM_THREADS=$t "$BIN" "${work[@]}"
done
measure "mpi-n1" "$REPEATS" RAYON_NUM_THREADS=1 mpirun -n 1 "$BIN" --engine mpi "${work[@]}"
for n in 2 3 4; do
  measure "mpi-n$n" "$REPEATS" RAYON_NUM_THREADS=1 mpirun -n $n --oversubscribe "$BIN" --engine mpi "${work[@]}"
done
# The per-chunk latency: one worker, chunks of 1 design against chunks of 64.
for c in 1 64; do
  measure "mpi-n2-chunk$c" "$REPEATS" RAYON_NUM_THREADS=1 TOWSTEER_MPI_CHUNK=$c mpirun -n 2 "$BIN" --engine mpi "${work[@]}"
done
[ "$QUICK" = 1 ] && exit 0
# The serial part and the batches of the two projected studies, on the rayon engine, 1 thread
# (the per-ply study cut to its initial population and 1 generation).
measure "reproduce" 1 RAYON_NUM_THREADS=1 "$BIN" reproduce --out "$tmp/reproduce" --json
measure "per-ply-robust" 1 RAYON_NUM_THREADS=1 "$BIN" optimise --per-ply --objective mean-effective \
  --samples 1000 --pop 60 --gens 1 --seed 1 --json
python3 scripts/mpi_projection.py "$OUT"
