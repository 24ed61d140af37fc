"""The studies from Python against the same commands of the CLI (identical JSON: the same
study on the same seed), strategies written in Python at the plugin seam, progress callbacks
and interruption."""

import threading
import _thread
import time

import numpy as np
import pytest

import towsteer as t


def without_times(x):
    """A report without its wall-clock timings (the only values that differ between runs)."""
    if isinstance(x, dict):
        return {k: without_times(v) for k, v in x.items() if k not in ("seconds", "total_seconds")}
    if isinstance(x, list):
        return [without_times(v) for v in x]
    return x


def test_optimise_equals_the_cli(plate, cli):
    c = cli("optimise", "--layup", "0,-45,45", "--pop", "8", "--gens", "3", "--seed", "5", "--jde", "--min-radius", "0.4", "--json")
    p = plate.optimise(t.Design.c1(), pop=8, gens=3, seed=5, jde=True, min_radius=0.4)
    assert p.kind == "optimum"
    assert p.to_dict() == c


def test_optimise_per_ply_with_a_damping_requirement_equals_the_cli(cli):
    c = cli("optimise", "--layup", "0,-45,45", "--pop", "6", "--gens", "2", "--per-ply", "--damping-required", "0.01", "--bounds", "-60,60", "--json")
    p = t.Plate(t.Settings(damping_required=0.01)).optimise([0, -45, 45], pop=6, gens=2, per_ply=True, bounds=(-60, 60))
    assert p.to_dict() == c


def test_robust_equals_the_cli(plate, cli):
    c = cli("robust", "--layup", "0,-45,45", "--t0", "-2.005", "--t1", "35.53", "--samples", "20", "--sampler", "sobol", "--json")
    p = plate.robust(t.Design.c1(-2.005, 35.53), samples=20, sampler="sobol")
    assert p.to_dict() == c
    assert abs(p.nominal - 37.351) < 1e-3


def test_pareto_equals_the_cli(plate, cli, tmp_path):
    c = cli("pareto", "--layup", "0,-45,45", "--pop", "6", "--gens", "2", "--samples", "8", "--out", str(tmp_path), "--json")
    p = plate.pareto(t.Design.c1(), pop=6, gens=2, samples=8)
    assert p.to_dict() == c


def test_lp_optimise_equals_the_cli(plate, cli):
    c = cli("lp-optimise", "--layup", "0,-45,45", "--stations", "3", "--seed", "2", "--json")
    p = plate.lp_optimise([0, -45, 45], stations=3, seed=2)
    assert p.to_dict() == c


def test_reproduce_runs_the_studies_it_is_made_of():
    """The paper's study on a coarse plate (M = 6, 2 samples: about 17 s; the CLI runs only the
    default plate, about 50 s with 6 samples): its steps are the studies above, which equal
    the CLI's; here its baseline and optimum equal the analysis and the optimum run alone."""
    plate = t.Plate(t.Settings(terms=6))
    r = plate.reproduce(samples=2, extended=False, seed=3)
    assert r.kind == "reproduction" and r.samples == 2 and r.seed == 3
    c1 = r.cases[0]
    assert c1["case"] == "C1"
    assert c1["baseline"]["flutter_speed"] == plate.analyse(t.Design.c1(), margins=False).flutter_speed
    alone = plate.optimise(t.Design.c1(), seed=3)
    assert (c1["optimum"]["t0"], c1["optimum"]["t1"]) == (alone.t0, alone.t1)
    assert set(r.cases[1]) == set(c1) and r.cases[1]["case"] == "C2"


class Nominal(t.Objective):
    """The built-in objective instability-speed, in Python."""

    name = "nominal"
    values = [("instability speed", "maximise")]

    def evaluate(self, nominal, samples):
        return nominal["instability_speed"]


def test_a_python_objective_is_used_as_the_built_in_one(plate):
    built_in = plate.optimise(t.Design.c1(), pop=6, gens=2)
    ours = plate.optimise(t.Design.c1(), pop=6, gens=2, objective=Nominal())
    assert ours.objective == "python.nominal"
    assert (ours.t0, ours.t1, ours.objective_value) == (built_in.t0, built_in.t1, built_in.objective_value)


def test_a_python_objective_of_the_samples_and_a_function(plate):
    def worst(nominal, samples):
        return float(np.min(samples["instability_speed"]))

    r = plate.optimise(t.Design.c1(), pop=5, gens=1, objective=worst, samples=4, bounds=(-20, 20))
    assert r.objective == "python.worst" and r.analyses == r.evaluations * 5


class Grid(t.Sampler):
    name = "grid"

    def __init__(self):
        self.calls = []

    def sample(self, n, dims, seed):
        self.calls.append((n, dims, seed))
        return (np.arange(n * dims).reshape(n, dims) % 7 + 0.5) / 7.0


def test_a_python_sampler_gives_the_perturbations(plate):
    grid = Grid()
    d = t.Design.c1(-2.005, 35.53)
    r = plate.robust(d, samples=10, sampler=grid, amplitude=2.0, seed=3)
    assert grid.calls == [(10, 2, 3)]
    u = grid.sample(10, 2, 3)
    tow = np.column_stack([-2.005 + (2 * u[:, 0] - 1) * 2.0, 35.53 + (2 * u[:, 1] - 1) * 2.0])
    speeds = plate.analyse_many([0, -45, 45], tow)["instability_speed"]
    assert r.sampler == "python.grid"
    assert abs(r.mean - speeds.mean()) < 1e-9 * r.mean


def test_an_exception_in_a_python_strategy_is_raised_by_the_study(plate):
    def broken(nominal, samples):
        raise ZeroDivisionError("from the objective")

    with pytest.raises(ZeroDivisionError, match="from the objective"):
        plate.optimise(t.Design.c1(), pop=4, gens=1, objective=broken)


def test_progress_is_reported_after_every_generation(plate):
    seen = []
    plate.optimise(t.Design.c1(), pop=5, gens=4, progress=lambda label, done, total: seen.append((label, done, total)))
    assert seen == [("optimise", k, 4) for k in range(5)]


def test_an_exception_in_the_progress_callback_stops_the_study(plate):
    def stop(label, done, total):
        if done == 2:
            raise KeyboardInterrupt

    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        plate.optimise(t.Design.c1(), pop=8, gens=10_000, progress=stop)
    assert time.perf_counter() - start < 30


def test_ctrl_c_interrupts_a_running_study(plate):
    timer = threading.Timer(1.0, _thread.interrupt_main)
    timer.start()
    start = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            plate.optimise(t.Design.c1(), pop=10, gens=100_000)
    finally:
        timer.cancel()
    assert time.perf_counter() - start < 10
