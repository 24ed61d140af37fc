#!/usr/bin/env python3
"""Issue 14, item 5: projected parallel efficiency of the MPI engine at 16, 64, 256 and 1,024
ranks, from the measurements of scripts/mpi_scaling.sh (a JSON-lines file, the argument).

The model, per batch (one generation's designs) of n designs on P ranks, W = P - 1 workers (rank
0 only coordinates), chunks of c = clamp(ceil(n / 4W), 1, 64) designs, k = ceil(n / c) chunks:

    T_batch(P) = max(ceil(k / W) * (c * (t_d + o_d) + l),  k * h)

with t_d the analysis time of a design on one core, o_d the per-design cost of the messages, l
the cost of a chunk on a worker's critical path (its round trip, mostly hidden by the two chunks
in flight) and h rank 0's own time per chunk (the coordinator serves chunks one at a time: the
second term is its throughput limit), all measured. The study takes
T(P) = S + sum over batches of T_batch(P), where S is the serial part: rank 0's work outside the
evaluator (optimiser bookkeeping, sampling, objectives, checkpoints; for the reproduction also
its sweeps and margins). One process on one core takes T(1) = S + t_d * (all designs).
Efficiency E(P) = T(1) / (P * T(P)). The model leaves out the tail of a generation (its last
chunks may be up to 3 times dearer than average; that costs at most one chunk more per batch).
"""
import json
import math
import os
import sys

runs = {}
for path in sys.argv[1:]:
    for line in open(path):
        r = json.loads(line)
        if r["label"] not in runs or r["wall_s"] < runs[r["label"]]["wall_s"]:
            runs[r["label"]] = r


def ev(label):
    return runs[label]["engine_stats"]


def t_design(label):
    e = ev(label)
    return e["evaluating_s"] / e["designs"]


t_d = t_design("rayon-1")
c1, c64 = runs["mpi-n2-chunk1"], runs["mpi-n2-chunk64"]
chunks = c1["mpi_stats"]["chunks"] - c64["mpi_stats"]["chunks"]
latency = (c1["engine_stats"]["evaluating_s"] - c64["engine_stats"]["evaluating_s"]) / chunks
coordinator = c1["mpi_stats"]["rank0_busy_s"] / c1["mpi_stats"]["chunks"]
# LATENCY_US overrides l, to see how much of the projection is the measured latency (which on a
# loaded machine is mostly the wait for a time slice).
measured_latency = latency
if os.environ.get("LATENCY_US"):
    latency = float(os.environ["LATENCY_US"]) * 1e-6
one_worker = c64["engine_stats"]
o_d = max(
    0.0,
    (one_worker["evaluating_s"] - ev("rayon-1")["evaluating_s"] - c64["mpi_stats"]["chunks"] * latency)
    / one_worker["designs"],
)

print("## Measured (this machine: 2 vCPUs, so 3 or more ranks oversubscribe)\n")
print("| engine | designs/s |")
print("| --- | --- |")
for label in ["rayon-1", "rayon-2", "rayon-3", "mpi-n1", "mpi-n2", "mpi-n3", "mpi-n4"]:
    if label in runs:
        print(f"| {label} | {ev(label)['designs_per_s']:.0f} |")
print(f"\nt_d = {t_d * 1e3:.3f} ms a design (1 thread); cost of a chunk l = {measured_latency * 1e6:.1f} us"
      f" (projected with {latency * 1e6:.1f} us);"
      f" per-design message cost o_d = {o_d * 1e6:.2f} us; rank 0 per chunk h = {coordinator * 1e6:.2f} us")


def study(label, generations=None, pop_designs=None):
    """Batches (size, count) and serial part S of a measured run, optionally scaled."""
    r = runs[label]
    e = r["engine_stats"]
    sizes = [tuple(x) for x in e["batch_sizes"]]
    td = e["evaluating_s"] / e["designs"]
    if generations is None:
        serial = r["wall_s"] - e["evaluating_s"]
        return sizes, serial, td, serial / max(1, e["batches"])
    per_gen = e["between_per_batch_s"]
    return [(pop_designs, generations + 1)], per_gen * generations, td, per_gen


def project(sizes, serial, td, ranks):
    """Time, efficiency, and the share of the batch time that is the coordinator's bound."""
    t1 = serial + sum(n * k * td for n, k in sizes)
    if ranks == 1:
        return t1, 1.0, 0.0
    w = ranks - 1
    t = serial
    bound = 0.0
    for n, count in sizes:
        c = min(64, max(1, math.ceil(n / (4 * w))))
        k = math.ceil(n / c)
        compute = math.ceil(k / w) * (c * (td + o_d) + latency)
        serve = k * coordinator
        t += count * max(compute, serve)
        if serve > compute:
            bound += count * serve
    return t, t1 / (ranks * t), bound


cases = {
    "(a) reproduce": study("reproduce"),
}
pp = ev("per-ply-robust")
per_batch = max(n for n, _ in pp["batch_sizes"])
cases["(b) per-ply robust, 6 variables, N = 1000, pop 60, 200 generations"] = study(
    "per-ply-robust", generations=200, pop_designs=per_batch
)
for name, (sizes, serial, td, per_gen) in cases.items():
    total = sum(n * k for n, k in sizes)
    print(f"\n### {name}\n")
    print(f"{total:,} analyses in {sum(k for _, k in sizes)} batches; t_d = {td * 1e3:.3f} ms;"
          f" serial part S = {serial:.2f} s ({per_gen * 1e3:.2f} ms a batch)\n")
    print("| ranks | time (s) | speed-up | efficiency | serial part | coordinator-bound |")
    print("| --- | --- | --- | --- | --- | --- |")
    t1, _, _ = project(sizes, serial, td, 1)
    for p in [1, 16, 64, 256, 1024]:
        t, e, bound = project(sizes, serial, td, p)
        print(f"| {p} | {t:.2f} | {t1 / t:.1f} | {e * 100:.1f} % | {serial / t * 100:.0f} % |"
              f" {bound / t * 100:.0f} % |")
