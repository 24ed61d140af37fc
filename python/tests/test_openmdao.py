"""``towsteer.openmdao.PlateAeroelastic``: OpenMDAO's check_partials against its own central
differences (every relative error at most 1e-5), the outputs against ``Plate``, and the
example ``python/examples/openmdao_c1.py`` (SLSQP from several starts against differential
evolution)."""

import os
import subprocess
import sys

import numpy as np
import pytest

om = pytest.importorskip("openmdao.api")

import towsteer as t
from towsteer.openmdao import PlateAeroelastic

HERE = os.path.dirname(os.path.abspath(__file__))


def problem(per_ply, t0, t1, **options):
    p = om.Problem(reports=False)
    p.model.add_subsystem(
        "plate",
        PlateAeroelastic(layup=[0, -45, 45], per_ply=per_ply, **options),
        promotes=["*"],
    )
    p.setup(force_alloc_complex=False)
    p.set_val("t0", t0)
    p.set_val("t1", t1)
    return p


# Designs where every checked output is differentiable (asserted below): C1 near the paper's
# optimum (a dip, a divergence, a tight tow path), shared and per ply, at two requirements.
CASES = [
    (False, [-13.84], [62.83], dict(damping_ratio=0.01)),
    (True, [-12.0, -13.0, -11.0], [60.0, 61.5, 59.0], dict(damping_ratio=0.005)),
    (False, [-5.0], [45.0], dict(settings=t.Settings(damping_required=0.01), damping_ratio=0.03)),
]


@pytest.mark.parametrize("per_ply, t0, t1, options", CASES)
def test_check_partials_agrees_with_central_differences(per_ply, t0, t1, options):
    p = problem(per_ply, t0, t1, **options)
    p.run_model()
    comp = p.model.plate
    flagged = [k for k in comp._keys() if p.get_val(k + "_differentiable")[0] != 1.0]
    # Only an output without a value (here: no dip, no hump margin) may lack a gradient.
    assert all(k == "hump_margin" and p.get_val("hump_margin_found")[0] == 0.0 for k in flagged), flagged
    data = p.check_partials(method="fd", form="central", step=1e-3, out_stream=None, compact_print=True)
    worst = 0.0
    checked = 0
    for (of, wrt), d in data["plate"].items():
        if of not in comp._keys() or of in flagged:
            continue
        checked += 1
        fd = np.asarray(d["J_fd"])
        an = np.asarray(d["J_fwd"])
        scale = np.max(np.abs(fd))
        err = np.max(np.abs(an - fd)) / scale if scale > 0 else np.max(np.abs(an))
        worst = max(worst, err)
        assert err <= 1e-5, (of, wrt, an, fd)
    assert worst > 0 and checked >= 12


def test_outputs_are_those_of_the_plate():
    p = problem(False, [-13.84], [62.83])
    p.run_model()
    r = t.Plate().analyse(t.Design.c1(-13.84, 62.83))
    assert p.get_val("flutter_speed")[0] == r.flutter_speed
    assert p.get_val("divergence_speed")[0] == r.divergence_speed
    assert p.get_val("hump_margin")[0] == r.hump_margin["damping_ratio"]
    assert p.get_val("speed_at_damping")[0] == r.speeds_at_damping[1]["speed"]  # 0.01
    assert p.get_val("min_steering_radius")[0] == r.min_steering_radius
    assert p.get_val("max_steering_curvature")[0] == 1.0 / r.min_steering_radius
    # A missing speed is v_max with its flag: straight C2 does not diverge below 150 m/s.
    c2 = om.Problem(reports=False)
    c2.model.add_subsystem("plate", PlateAeroelastic(layup=[-45, 45, 45]), promotes=["*"])
    c2.setup()
    c2.run_model()
    assert c2.get_val("divergence_speed")[0] == 150.0 and c2.get_val("divergence_speed_found")[0] == 0.0
    assert c2.get_val("min_steering_radius_found")[0] == 0.0 and c2.get_val("max_steering_curvature")[0] == 0.0


def test_the_example_reaches_the_de_optimum_with_a_tenth_of_its_analyses():
    out = subprocess.run(
        [sys.executable, os.path.join(HERE, "..", "examples", "openmdao_c1.py"), "--json"],
        capture_output=True, text=True, timeout=900,
    )
    assert out.returncode == 0, out.stderr + out.stdout
    import json

    r = json.loads(out.stdout.strip().splitlines()[-1])
    assert r["slsqp"]["speed"] >= (1 - 0.005) * r["de"]["speed"], r
    assert r["slsqp"]["analyses"] * 10 <= r["de"]["analyses"], r
    assert r["slsqp"]["min_steering_radius"] >= r["min_radius"] * (1 - 1e-6), r
