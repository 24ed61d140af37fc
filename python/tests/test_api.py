"""The API: settings, designs, analyses, matrices, modes, sweeps, many designs at once.

References: docs/model.md section 8 (C1 flutter 31.149 m/s, divergence 75.63 m/s, first natural
frequencies 9.997, 52.454, 63.309, 163.52 Hz; C1 steered -13.84/62.83: 40.543 m/s); the
eigenvalues of the state matrix (NumPy's, an independent solver) must put the flutter speed on
the stability boundary.
"""

import pickle

import numpy as np
import pytest

import towsteer as t


def test_the_readme_one_liner_prints_c1s_flutter_speed():
    v = t.Plate(t.Settings()).analyse(t.Design.c1()).flutter_speed
    assert abs(v - 31.149) < 0.001


def test_settings_take_the_cli_json_keys_with_the_defaults():
    s = t.Settings()
    assert s.span == 0.3048 and s.terms == 12 and s.v_max == 150.0 and s.aero == "quasi-steady"
    d = s.to_dict()
    assert set(d) == set(t.Settings.keys())
    for key in ["span", "chord", "ply_thickness", "e1", "e2", "g12", "nu12", "density",
                "air_density", "lift_slope", "tip_loss_exponent", "eccentricity",
                "pitch_damping", "terms", "gauss_points", "v_max", "damping_required", "aero"]:
        assert key in d
    s2 = s.replace(terms=8, v_max=100)
    assert s2.terms == 8 and s2.v_max == 100.0 and s.terms == 12
    assert t.Settings(**s2.to_dict()) == s2
    assert pickle.loads(pickle.dumps(s2)) == s2
    assert repr(s2) == "Settings(terms=8, v_max=100.0)"
    assert s.chord_terms == 2 and "chord_terms" in d


def test_chordwise_bending():
    """chord_terms=2 is the paper's chordwise-rigid plate to the last digit; eight chordwise
    terms give C1's chordwise-bending flutter speed 29.85 m/s (docs/model.md section 15)."""
    rigid = t.Plate(t.Settings()).analyse(t.Design.c1())
    two = t.Plate(t.Settings(chord_terms=2)).analyse(t.Design.c1())
    assert two.flutter_speed == rigid.flutter_speed
    r = t.Plate(t.Settings(chord_terms=8)).analyse(t.Design.c1())
    assert abs(r.flutter_speed / 29.85 - 1) < 2e-3 and abs(r.divergence_speed / 49.4 - 1) < 2e-3
    with pytest.raises(ValueError, match=r"chord_terms.*\[2, 12\]"):
        t.Settings(chord_terms=13)


def test_designs():
    d = t.Design([0, -45, 45], t0=-13.84, t1=62.83)
    assert d.layup == [0.0, -45.0, 45.0] and d.t0 == -13.84 and d.ply_tow is None and d.shared
    np.testing.assert_array_equal(d.tow, [[-13.84, 62.83]] * 3)
    p = t.Design([0, 45], ply_tow=np.array([[1.0, 2.0], [3.0, 4.0]]))
    assert p.ply_tow.shape == (2, 2) and not p.shared and p.plies == 2
    assert t.Design.c1() == t.Design([0, -45, 45])
    assert t.Design.c2().layup == [-45.0, 45.0, 45.0]
    assert pickle.loads(pickle.dumps(p)) == p


def test_reference_values_of_docs_model_section_8(plate):
    r = plate.analyse(t.Design.c1())
    assert abs(r.flutter_speed - 31.149) < 1e-3
    assert abs(r.divergence_speed - 75.63) < 0.01
    np.testing.assert_allclose(r.natural_frequencies_hz[:4], [9.997, 52.454, 63.309, 163.52], atol=6e-3)
    s = plate.analyse(t.Design.c1(-13.84, 62.83), margins=False)
    assert abs(s.instability_speed - 40.543) < 1e-3
    assert "hump_margin" not in s and "hump_margin" in r


def test_state_space_puts_the_flutter_speed_on_the_boundary(plate):
    d = t.Design.c1()
    vf = plate.analyse(d, margins=False).flutter_speed
    s = plate.state_space(d, vf)
    assert s.shape == (48, 48)
    lam = np.linalg.eigvals(s)
    assert np.max(lam.real) == pytest.approx(0.0, abs=1e-6 * np.max(np.abs(lam)))
    assert np.max(np.linalg.eigvals(plate.state_space(d, vf - 0.1)).real) < 0
    assert np.max(np.linalg.eigvals(plate.state_space(d, vf + 0.1)).real) > 0
    m = plate.matrices(d)
    n = 24
    a, b, c, e, rho = m["A"], m["B"], m["C"], m["E"], m["rho"]
    expected = np.block([[np.zeros((n, n)), np.eye(n)],
                         [-np.linalg.solve(a, rho * vf**2 * c + e), -rho * vf * np.linalg.solve(a, b)]])
    np.testing.assert_allclose(s, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())


def test_natural_modes_are_mass_normalised(plate):
    d = t.Design.c1(-13.84, 62.83)
    f, phi = plate.natural_modes(d)
    m = plate.matrices(d)
    np.testing.assert_allclose(phi.T @ m["A"] @ phi, np.eye(24), atol=1e-9)
    k = phi.T @ m["E"] @ phi
    np.testing.assert_allclose(np.diag(k), (2 * np.pi * f) ** 2, rtol=1e-9)
    np.testing.assert_allclose(f[:4], [9.620, 48.288, 63.595, 140.065], atol=6e-3)


def test_sweep_damping_crosses_zero_at_the_flutter_speed(plate):
    d = t.Design.c1()
    s = plate.sweep(d, speeds=[0.0, 30.0, 31.0, 31.3, 32.0])
    assert s["speed"].shape == (5,) and s["damping_ratio"].shape[0] == 5
    z = s["damping_ratio"]
    assert np.nanmin(z[2]) > 0 and np.nanmin(z[3]) < 0
    default = plate.sweep(d)
    assert default["speed"][0] == 0.0 and default["speed"][-1] == 150.0 and len(default["speed"]) == 301


def test_analyse_many_equals_one_at_a_time(plate):
    rng = np.random.default_rng(3)
    tow = rng.uniform(-60, 60, size=(12, 2))
    many = plate.analyse_many([0, -45, 45], tow, margins=True)
    for i, (a, b) in enumerate(tow):
        one = plate.analyse(t.Design([0, -45, 45], t0=a, t1=b))
        for key in ["flutter_speed", "divergence_speed", "instability_speed"]:
            v = one[key]
            assert (np.isnan(many[key][i]) and v is None) or many[key][i] == v, key
        h = one.hump_margin
        assert (h is None and np.isnan(many["hump_margin"][i])) or many["hump_margin"][i] == h["damping_ratio"]
        np.testing.assert_array_equal(many["natural_frequencies_hz"][i], one.natural_frequencies_hz)
        assert many["error"][i] is None
    per_ply = np.repeat(tow, 3, axis=0).reshape(12, 6)
    again = plate.analyse_many([0, -45, 45], per_ply)
    np.testing.assert_array_equal(again["instability_speed"], many["instability_speed"])


def test_unsteady_settings(plate):
    u = t.Plate(t.Settings(aero="unsteady", terms=6))
    r = u.analyse(t.Design.c1(), margins=False)
    assert r.aero_model == "unsteady"
    assert u.state_space(t.Design.c1(), 10.0).shape == (48, 48)


def test_ctrl_c_stops_a_long_analyse_many(plate):
    import _thread
    import threading
    import time

    tow = np.random.default_rng(5).uniform(-60, 60, size=(40_000, 2))
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    start = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            plate.analyse_many([0, -45, 45], tow)
    finally:
        timer.cancel()
    assert time.perf_counter() - start < 5
