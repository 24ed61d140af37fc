"""Per-design cost of ``Plate.analyse_many`` against ``towsteer analyse --batch`` of the same
designs (BENCHMARKS.md, "Python package and design gradients"):

    python python/examples/benchmark_analyse_many.py PATH/TO/towsteer [N] [N_MARGINS]

Random C1 designs (T0, T1 uniform in [-60, 60] degrees), N without margins and N_MARGINS with
them, fastest of three runs each; both run in parallel on every core. Prints the cost per design
of each, their ratio and whether the instability speeds agree bit for bit.
"""

import json
import subprocess
import sys
import tempfile
import time

import numpy as np

import towsteer as t


def bench(cli, n, margins, rng, reps=3):
    tow = np.round(rng.uniform(-60, 60, size=(n, 2)), 4)
    with tempfile.NamedTemporaryFile("w", suffix=".jsonl", delete=False) as f:
        for a, b in tow:
            f.write(json.dumps({"layup": [0, -45, 45], "t0": float(a), "t1": float(b)}) + "\n")
    plate = t.Plate()
    best_py = best_cli = float("inf")
    for _ in range(reps):
        start = time.perf_counter()
        r = plate.analyse_many([0, -45, 45], tow, margins=margins)
        best_py = min(best_py, time.perf_counter() - start)
        args = [cli, "analyse", "--batch", f.name, "--json"] + ([] if margins else ["--no-margins"])
        start = time.perf_counter()
        out = subprocess.run(args, capture_output=True, text=True, check=False)
        best_cli = min(best_cli, time.perf_counter() - start)
    lines = [json.loads(line) for line in out.stdout.splitlines()]
    same = all(
        line.get("instability_speed") == (None if np.isnan(v) else v)
        for line, v in zip(lines, r["instability_speed"])
    )
    print(
        f"{n} designs, margins={margins}: analyse_many {best_py / n * 1e3:.3f} ms a design, "
        f"analyse --batch {best_cli / n * 1e3:.3f} ms, ratio {best_py / best_cli:.3f}, "
        f"same speeds: {same}"
    )


def main():
    cli = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 4000
    n_margins = int(sys.argv[3]) if len(sys.argv) > 3 else 200
    rng = np.random.default_rng(11)
    bench(cli, n, False, rng)
    bench(cli, n_margins, True, rng)


if __name__ == "__main__":
    main()
