"""Gradient-based tailoring of C1 with OpenMDAO: maximise the instability speed of
[0/-45/45]s at a required damping ratio of 0.01 under a minimum steering radius of 0.4 m (the
``--min-radius`` constraint of ``towsteer optimise``), with ScipyOptimizeDriver's SLSQP from
several starts and the analytic partials of ``towsteer.openmdao.PlateAeroelastic``; then the
same problem by the CLI's differential evolution, and the number of plate analyses each used.

    python python/examples/openmdao_c1.py [--json] [--cli PATH]

The instability speed min(flutter, divergence) is not differentiable where the two exchange,
which is where the optimum usually sits; SLSQP gets the problem in its smooth epigraph form:
maximise s subject to flutter_speed >= s and divergence_speed >= s (the settings'
``damping_required`` = 0.01 makes ``flutter_speed`` the flutter speed at that ratio), and the
radius bound as max_steering_curvature <= 1 / R, which is smooth where fibres are straight.

The differential-evolution optimum is ``towsteer optimise --layup 0,-45,45 --damping-required
0.01 --min-radius 0.4 --pop 30 --gens 40 --jde --json``: run by the binary given with ``--cli``
(or the environment variable TOWSTEER_CLI), else by ``Plate.optimise``, the same study in the
library (python/tests/test_studies.py checks that the two give the same JSON).
"""

import argparse
import json
import os
import subprocess
import sys
import time

import warnings

import openmdao.api as om
from openmdao.utils.om_warnings import DerivativesWarning

import towsteer as t
from towsteer.openmdao import PlateAeroelastic

LAYUP = [0.0, -45.0, 45.0]
ZETA = 0.01
MIN_RADIUS = 0.4
# Starts spread over the region of positive tow turns (T1 > T0), where steering raises C1's
# speed; the straight laminate T0 = T1 = 0 is one of them.
STARTS = [(0.0, 0.0), (-10.0, 30.0), (-20.0, 50.0), (5.0, 55.0), (-30.0, 20.0)]
DE = dict(pop=30, gens=40, jde=True)


def slsqp(settings, start, component):
    """One SLSQP run from (T0, T1) = start; returns the final design's T0, T1, instability
    speed and steering radius. Every analysis goes through the component, which counts them."""
    p = om.Problem(reports=False)
    dv = p.model.add_subsystem("dv", om.IndepVarComp())
    dv.add_output("t0", start[0], units="deg")
    dv.add_output("t1", start[1], units="deg")
    dv.add_output("s", 1.0, units="m/s")
    p.model.add_subsystem("plate", component)
    p.model.connect("dv.t0", "plate.t0")
    p.model.connect("dv.t1", "plate.t1")
    p.model.add_subsystem("flutter", om.ExecComp("g = v - s", units="m/s"))
    p.model.add_subsystem("divergence", om.ExecComp("g = v - s", units="m/s"))
    for name, output in (("flutter", "flutter_speed"), ("divergence", "divergence_speed")):
        p.model.connect("plate." + output, name + ".v")
        p.model.connect("dv.s", name + ".s")
    p.model.add_design_var("dv.t0", lower=-90.0, upper=90.0, ref=10.0)
    p.model.add_design_var("dv.t1", lower=-90.0, upper=90.0, ref=10.0)
    p.model.add_design_var("dv.s", lower=1.0, upper=settings.v_max, ref=10.0)
    p.model.add_objective("dv.s", ref=-10.0)
    p.model.add_constraint("flutter.g", lower=0.0, ref=1.0)
    p.model.add_constraint("divergence.g", lower=0.0, ref=1.0)
    p.model.add_constraint("plate.max_steering_curvature", upper=1.0 / MIN_RADIUS, ref=1.0)
    p.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", tol=1e-6, maxiter=30, disp=False)
    p.setup()
    # The start's speeds (the component's first analysis, which the driver's first evaluation
    # reuses) put the bound s just below the instability speed.
    p.run_model()
    p.set_val("dv.s", 0.9 * float(p.get_val("plate.instability_speed")[0]))
    p.run_driver()
    p.run_model()  # the final design (reused when it is the driver's last evaluation)
    value = lambda name: float(p.get_val(name)[0])
    return value("dv.t0"), value("dv.t1"), value("plate.instability_speed"), value("plate.min_steering_radius")


def de_optimum(settings, cli):
    """The CLI's differential-evolution optimum of the same problem, and how it was obtained."""
    args = ["optimise", "--layup", "0,-45,45", "--damping-required", str(ZETA), "--min-radius", str(MIN_RADIUS),
            "--pop", str(DE["pop"]), "--gens", str(DE["gens"]), "--jde", "--json"]
    if cli:
        out = subprocess.run([cli, *args], capture_output=True, text=True, check=True)
        return json.loads(out.stdout), "towsteer " + " ".join(args)
    r = t.Plate(settings).optimise(LAYUP, min_radius=MIN_RADIUS, **DE)
    return r.to_dict(), "Plate.optimise (the library's study of towsteer " + " ".join(args) + ")"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", action="store_true", help="print the result as one JSON line")
    parser.add_argument("--cli", default=os.environ.get("TOWSTEER_CLI"), help="the towsteer binary")
    args = parser.parse_args()
    # At the straight start the steering curvature has no derivative (a kink at T0 = T1);
    # OpenMDAO warns that nothing moves it there, which SLSQP copes with.
    warnings.filterwarnings("ignore", category=DerivativesWarning)
    settings = t.Settings(damping_required=ZETA)
    component = PlateAeroelastic(layup=LAYUP, settings=settings, damping_ratio=ZETA)

    start_time = time.perf_counter()
    runs = []
    for start in STARTS:
        before = component.analyses
        t0, t1, speed, radius = slsqp(settings, start, component)
        feasible = radius >= MIN_RADIUS * (1 - 1e-6)
        runs.append(dict(start=start, t0=t0, t1=t1, speed=speed, min_steering_radius=radius,
                         feasible=feasible, analyses=component.analyses - before))
    slsqp_seconds = time.perf_counter() - start_time
    best = max((r for r in runs if r["feasible"]), key=lambda r: r["speed"])

    start_time = time.perf_counter()
    de, how = de_optimum(settings, args.cli)
    de_seconds = time.perf_counter() - start_time

    result = dict(
        problem=dict(layup=LAYUP, damping_ratio=ZETA),
        min_radius=MIN_RADIUS,
        slsqp=dict(speed=best["speed"], t0=best["t0"], t1=best["t1"], min_steering_radius=best["min_steering_radius"],
                   analyses=sum(r["analyses"] for r in runs), starts=len(STARTS), seconds=slsqp_seconds, runs=runs),
        de=dict(speed=de["instability_speed"], t0=de["t0"], t1=de["t1"], min_steering_radius=de["min_steering_radius"],
                analyses=de["analyses"], seconds=de_seconds, how=how),
    )
    if args.json:
        print(json.dumps(result))
        return
    print(f"C1 [0/-45/45]s, instability speed at damping ratio {ZETA}, min steering radius {MIN_RADIUS} m")
    for r in runs:
        print(f"  SLSQP from T0/T1 = {r['start'][0]:6.1f}/{r['start'][1]:6.1f}: {r['t0']:8.3f}/{r['t1']:8.3f} deg, "
              f"{r['speed']:.3f} m/s, radius {r['min_steering_radius']:.3f} m, {r['analyses']} analyses"
              + ("" if r["feasible"] else " (infeasible)"))
    s, d = result["slsqp"], result["de"]
    print(f"SLSQP best   {s['t0']:8.3f}/{s['t1']:8.3f} deg: {s['speed']:.3f} m/s, {s['analyses']} analyses "
          f"({len(STARTS)} starts, {s['seconds']:.1f} s)")
    print(f"DE optimum   {d['t0']:8.3f}/{d['t1']:8.3f} deg: {d['speed']:.3f} m/s, {d['analyses']} analyses "
          f"({d['seconds']:.1f} s; {how})")
    print(f"SLSQP / DE   speed {s['speed'] / d['speed']:.4f}, analyses {s['analyses'] / d['analyses']:.3f}")


if __name__ == "__main__":
    sys.exit(main())
