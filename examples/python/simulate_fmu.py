"""Simulate the towsteer FMU with FMPy: a free response below and above the flutter speed.

    cargo build --release -p towsteer-capi             # libtowsteer.so, packed into the FMU
    cargo run --release -- export-fmu c1.fmu           # the C1 plate [0/-45/45]s
    python3 -m venv venv && venv/bin/pip install fmpy
    venv/bin/python examples/python/simulate_fmu.py c1.fmu [--csv out.csv] [--plot out.png]

The plate starts at rest in the static shape of a tip load with a 1 mm tip deflection, then
is released at a constant airspeed (25 and 35 m/s), and at an airspeed that ramps from 20 to
40 m/s. --csv writes the tip deflection of the three runs; --plot draws them (needs matplotlib).
"""

import argparse

import numpy as np
from fmpy import read_model_description, simulate_fmu


def envelope_rate(t, y, t_from):
    """Slope (1/s) of the log of the peaks of |y| after t_from: the growth (+) or decay (-)."""
    a = np.abs(y)
    i = np.where((a[1:-1] >= a[:-2]) & (a[1:-1] > a[2:]) & (t[1:-1] > t_from))[0] + 1
    return np.polyfit(t[i], np.log(a[i]), 1)[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("fmu", help="the .fmu written by `towsteer export-fmu`")
    parser.add_argument("--csv", help="write time and tip deflections to this CSV file")
    parser.add_argument("--plot", help="plot the tip deflections to this image (matplotlib)")
    args = parser.parse_args()

    md = read_model_description(args.fmu)
    print(md.description)
    outputs = ["tip_deflection", "tip_twist", "flutter_speed", "min_damping_ratio", "airspeed"]
    start = {"initial_tip_deflection": 1e-3}

    runs = {}
    for v in (25.0, 35.0):
        runs[v] = simulate_fmu(args.fmu, stop_time=1.0, step_size=1e-3, output=outputs,
                               start_values=dict(start, airspeed=v))
    print(f"flutter speed {runs[25.0]['flutter_speed'][-1]:.3f} m/s")
    for v, r in runs.items():
        rate = envelope_rate(r["time"], r["tip_deflection"], 0.5)
        verdict = "decays" if rate < 0 else "grows"
        print(f"{v:g} m/s: {verdict}, envelope rate {rate:+.3f} 1/s, damping ratio "
              f"{r['min_damping_ratio'][-1]:+.4f}, tip deflection after 1 s "
              f"{1e3 * r['tip_deflection'][-1]:+.4f} mm")

    ramp = np.array([(0.0, 20.0, 0.0), (20.0, 40.0, 0.0)],
                    dtype=[("time", np.float64), ("airspeed", np.float64),
                           ("gust_velocity", np.float64)])
    r = simulate_fmu(args.fmu, stop_time=20.0, step_size=2e-3, output=outputs, input=ramp,
                     start_values=start)
    zeta, v = r["min_damping_ratio"], r["airspeed"]
    k = int(np.argmax(zeta < 0))
    print(f"ramp 20 -> 40 m/s: damping ratio turns negative at {v[k]:.2f} m/s")

    if args.csv:
        with open(args.csv, "w") as f:
            f.write("time,tip_deflection_25,tip_deflection_35\n")
            for row in zip(runs[25.0]["time"], runs[25.0]["tip_deflection"],
                           runs[35.0]["tip_deflection"]):
                f.write(",".join(f"{x:.9g}" for x in row) + "\n")
        print(f"wrote {args.csv}")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(3, 1, figsize=(8, 8))
        for a, (label, res, x) in zip(ax, [("25 m/s", runs[25.0], "time"),
                                           ("35 m/s", runs[35.0], "time"),
                                           ("ramp 20 -> 40 m/s", r, "airspeed")]):
            a.plot(res[x], 1e3 * res["tip_deflection"], lw=0.6)
            a.set_title(label)
            a.set_xlabel("airspeed (m/s)" if x == "airspeed" else "time (s)")
            a.set_ylabel("tip deflection (mm)")
        fig.tight_layout()
        fig.savefig(args.plot)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
