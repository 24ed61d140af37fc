"""Bad input raises ValueError or TypeError naming the parameter, the value and the accepted
range (as the library states them); nothing crashes the interpreter."""

import numpy as np
import pytest

import towsteer as t


@pytest.mark.parametrize(
    "kwargs, error, text",
    [
        (dict(span=-1), ValueError, "span must be positive, got -1"),
        (dict(span=2e3), ValueError, "span must lie in [0.05, 10], got 2000"),
        (dict(terms=0), ValueError, "terms must lie in [1, 20], got 0"),
        (dict(terms=-3), ValueError, "terms must lie in [1, 20], got -3"),
        (dict(terms=21), ValueError, "terms must lie in [1, 20], got 21"),
        (dict(terms=2.5), TypeError, "terms must be a whole number, got 2.5"),
        (dict(terms=True), TypeError, "terms must be a whole number"),
        (dict(v_max=1e7), ValueError, "v_max must lie in [0.1, 400], got 1e7"),
        (dict(v_max=float("nan")), ValueError, "v_max must be a finite number"),
        (dict(chord="wide"), TypeError, "chord must be a number"),
        (dict(damping_required=-0.1), ValueError, "damping_required must lie in [0, 0.5], got -0.1"),
        (dict(terms=20, gauss_points=21), ValueError, "gauss_points must lie in [22, 1024], got 21"),
        (dict(wingspan=1), TypeError, "unknown key 'wingspan'"),
        (dict(aero="viscous"), ValueError, 'aero must be "quasi-steady" or "unsteady"'),
        (dict(aero=1), TypeError, "aero must be"),
    ],
)
def test_bad_settings(kwargs, error, text):
    with pytest.raises(error) as e:
        t.Settings(**kwargs)
    assert text in str(e.value)


@pytest.mark.parametrize(
    "args, kwargs, error, text",
    [
        (([],), {}, ValueError, "must lie in [1, 1000], got 0"),
        (("0,45",), {}, TypeError, "layup must be a sequence of ply angles"),
        (([0, "x"],), {}, TypeError, "layup[1] must be a number"),
        (([0, float("nan")],), {}, ValueError, "layup[1] must be a finite number"),
        (([0],), dict(t1=720), ValueError, "t1 must lie in [-360, 360], got 720"),
        (([0],), dict(t0="a"), TypeError, "t0 must be a number"),
        (([0, 45],), dict(ply_tow=[[1, 2]]), ValueError, "ply_tow must have shape (2, 2)"),
        (([0, 45],), dict(ply_tow=[[1, 2], [3]]), ValueError, "ply_tow must have shape (2, 2)"),
        (([0],), dict(ply_tow=[[1, 2]], t0=1), ValueError, "either t0/t1"),
        (([0],), dict(ply_tow=[[400, 2]]), ValueError, "ply_tow T0 must lie in [-360, 360], got 400"),
    ],
)
def test_bad_designs(args, kwargs, error, text):
    with pytest.raises(error) as e:
        t.Design(*args, **kwargs)
    assert text in str(e.value)


def test_bad_calls(plate):
    d = t.Design.c1()
    with pytest.raises(TypeError, match="design must be a towsteer.Design"):
        plate.analyse([0, 45])
    with pytest.raises(ValueError, match="v must be a non-negative airspeed in m/s, got -1"):
        plate.state_space(d, -1.0)
    with pytest.raises(TypeError, match="v must be a number"):
        plate.state_space(d, "fast")
    with pytest.raises(ValueError, match=r"tow must have shape \(n, 2\) .* or \(n, 6\)"):
        plate.analyse_many([0, -45, 45], np.zeros((3, 4)))
    with pytest.raises(ValueError, match=r"tow\[1\]: t1 must lie in \[-360, 360\], got 500"):
        plate.analyse_many([0, -45, 45], np.array([[0.0, 0.0], [0.0, 500.0]]))
    with pytest.raises(ValueError, match="speeds must be finite, non-negative and ascending"):
        plate.sweep(d, speeds=[10.0, 5.0])
    with pytest.raises(ValueError, match="damping_ratio must lie in \\[0, 0.5\\], got 0.7"):
        plate.gradients(d, damping_ratio=0.7)
    with pytest.raises(TypeError, match="settings must be a towsteer.Settings"):
        t.Plate(3)


def test_laminate_bounds_name_the_values():
    thick = t.Design([0.0] * 29)
    with pytest.raises(ValueError, match="thickness over chord must be at most 0.1"):
        t.Plate().analyse(thick)


@pytest.mark.parametrize(
    "kwargs, error, text",
    [
        (dict(pop=2), ValueError, "pop must be a whole number in 4..=100000, got 2"),
        (dict(pop=5.5), TypeError, "pop must be a whole number"),
        (dict(gens=-1), ValueError, "gens must be a whole number in 0..=1000000, got -1"),
        (dict(de_f=5.0), ValueError, "de_f (the differential weight F) must lie in (0, 2], got 5"),
        (dict(de_cr=-0.5), ValueError, "de_cr (the crossover probability CR) must lie in [0, 1], got -0.5"),
        (dict(bounds=(10, -10)), ValueError, "bounds must be (LO, HI) with -360 <= LO < HI <= 360 degrees, got (10, -10)"),
        (dict(bounds=5), TypeError, "bounds must be two numbers"),
        (dict(strategy="best2bin"), ValueError, "strategy must be one of rand1bin, best1bin"),
        (dict(objective="fastest"), ValueError, "no objective strategy named 'fastest'"),
        (dict(objective=3), TypeError, "objective must be a strategy name"),
        (dict(min_radius=-1.0), ValueError, "min-radius = -1 is not admissible"),
        (dict(population=20), TypeError, "unknown option 'population'"),
        (dict(resume=True), ValueError, "resume=True needs a checkpoint file"),
        (dict(progress=3), TypeError, "progress must be a callable"),
        (dict(samples=4, amplitude=100.0), ValueError, "amplitude = 100 is not admissible"),
    ],
)
def test_bad_study_options(plate, kwargs, error, text):
    with pytest.raises(error) as e:
        plate.optimise(t.Design.c1(), **kwargs)
    assert text in str(e.value)


def test_an_infeasible_constraint_is_named(plate):
    # A fibre turning less than s / 1e4 rad = 0.0017 degrees over the span: no design found.
    with pytest.raises(t.InfeasibleError, match="minimum steering radius 10000"):
        plate.optimise(t.Design.c1(), pop=4, gens=1, min_radius=1e4, bounds=(-60, 60))
