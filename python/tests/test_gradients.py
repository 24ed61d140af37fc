"""``Plate.gradients`` against central differences of the analysis through the package.

The core's own check (core/tests/it/sensitivity.rs) covers 240 designs; this one checks what
the package adds: the arrays' shapes and order (row k = ply k, columns d/dT0_k, d/dT1_k), the
shared-pair sums, NaN with a reason where not differentiable, on designs near the paper's
optima (where branches dip) and uniform ones, shared and per ply.
"""

import numpy as np
import pytest

import towsteer as t

ZETA = 0.01
STEPS = (1e-3, 1e-2)


def outputs(plate, at_zeta, d, hump=True):
    r = plate.analyse(d, margins=hump)
    z = at_zeta.analyse(d, margins=False)
    h = r.hump_margin if hump else None
    return {
        "flutter_speed": r.flutter_speed,
        "divergence_speed": r.divergence_speed,
        "instability_speed": r.instability_speed,
        "speed_at_damping": z.instability_speed,
        "hump_margin": None if h is None else h["damping_ratio"],
        "min_steering_radius": r.min_steering_radius,
    }


def moved(d, k, j, h):
    tow = np.array(d.tow)
    tow[k, j] += h
    return t.Design(d.layup, ply_tow=tow)


def central(plate, at_zeta, d, h, hump):
    plies = d.plies
    fd = {key: np.full((plies, 2), np.nan) for key in t.OUTPUTS}
    for k in range(plies):
        for j in range(2):
            p = outputs(plate, at_zeta, moved(d, k, j, h), hump)
            m = outputs(plate, at_zeta, moved(d, k, j, -h), hump)
            for key in t.OUTPUTS:
                if p[key] is not None and m[key] is not None:
                    fd[key][k, j] = (p[key] - m[key]) / (2 * h)
    return fd


def designs():
    rng = np.random.default_rng(7)
    out = [t.Design.c1(-13.84, 62.83), t.Design.c1(-11.5, 60.0), t.Design.c2(-12.0, 13.69)]
    for _ in range(5):
        t0, t1 = rng.uniform(-14, -9), rng.uniform(55, 64)
        out.append(t.Design([0, -45, 45], ply_tow=np.column_stack([t0 + rng.uniform(-2, 2, 3), t1 + rng.uniform(-2, 2, 3)])))
    for _ in range(4):
        out.append(t.Design([float(a) for a in rng.integers(-6, 7, 3) * 15], t0=rng.uniform(-80, 80), t1=rng.uniform(-80, 80)))
    return out


@pytest.mark.parametrize("design", designs(), ids=repr)
def test_gradients_agree_with_central_differences(plate, design):
    at_zeta = t.Plate(t.Settings(damping_required=ZETA))
    g = plate.gradients(design, damping_ratio=ZETA)
    assert set(g) == set(t.OUTPUTS) and g.damping_ratio == ZETA
    values = outputs(plate, at_zeta, design)
    estimates = {}
    checked = 0
    for key in t.OUTPUTS:
        assert g[key].shape == (design.plies, 2)
        assert g.values[key] == values[key], key
        if not g.differentiable[key]:
            assert np.isnan(g[key]).all() and g.differentiable[key].reason, key
            continue
        assert g.differentiable[key].reason is None
        np.testing.assert_allclose(g.shared[key], g[key].sum(axis=0), rtol=1e-12, atol=0)
        np.testing.assert_array_equal(g.local[key], g[key])
        best = np.inf
        for h in STEPS:
            if h not in estimates:
                estimates[h] = central(plate, at_zeta, design, h, values["hump_margin"] is not None)
            fd = estimates[h][key]
            best = min(best, np.max(np.abs(g[key] - fd)) / np.max(np.abs(fd)))
            if best <= 1e-5:
                break
        assert best <= 1e-5, (key, g[key], estimates)
        checked += 1
    assert checked >= 3


def test_flags_and_reasons(plate):
    g = plate.gradients(t.Design.c1())
    assert not g.differentiable["min_steering_radius"]
    assert "straight" in g.differentiable["min_steering_radius"].reason
    assert g.values["min_steering_radius"] is None
    assert not g.differentiable["hump_margin"] and "no branch dips" in g.differentiable["hump_margin"].reason
    assert g.differentiable["flutter_speed"]
    # The C1 knife edge (docs/model.md section 6): the zero-damping flutter speed jumps there.
    k = plate.gradients(t.Design.c1(-11.0329, 61.5508))
    assert not k.differentiable["flutter_speed"]
    assert np.isnan(k["flutter_speed"]).all()
    assert "34.6" in k.differentiable["flutter_speed"].reason


def test_unsteady_gradients_are_refused():
    with pytest.raises(ValueError, match="quasi-steady"):
        t.Plate(t.Settings(aero="unsteady", terms=6)).gradients(t.Design.c1())


def test_gradients_with_chordwise_bending():
    """With six chordwise terms (docs/model.md section 15) the gradients are those of the
    chordwise-bending plate: C1 near its optimum against central differences of the same plate."""
    plate = t.Plate(t.Settings(chord_terms=6))
    at_zeta = t.Plate(t.Settings(chord_terms=6, damping_required=ZETA))
    d = t.Design.c1(-13.84, 62.83)
    g = plate.gradients(d, damping_ratio=ZETA)
    assert abs(g.values["instability_speed"] / 37.99 - 1) < 3e-3
    fd = central(plate, at_zeta, d, 1e-3, False)
    for key in ["flutter_speed", "divergence_speed", "instability_speed", "speed_at_damping"]:
        assert g.differentiable[key], key
        err = np.max(np.abs(g[key] - fd[key])) / np.max(np.abs(fd[key]))
        assert err <= 1e-5, (key, g[key], fd[key])
