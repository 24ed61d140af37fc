"""``Plate.analyse`` against ``towsteer analyse --json`` of the same build: every key, every
number to the last digit (both are the same computation; the JSON text round-trips doubles
exactly), on 50 random designs and on non-default settings given both ways."""

import json

import numpy as np
import pytest

import towsteer as t


def assert_same(py, cli):
    assert set(py) == set(cli), (sorted(set(py) ^ set(cli)))
    for key in cli:
        assert py[key] == cli[key], (key, py[key], cli[key])


def test_fifty_random_designs_agree_on_every_key(plate, cli, tmp_path):
    """Also the designs the model refuses (a one-ply laminate too flexible for the ceiling):
    the CLI's error line and the package's ValueError say the same."""
    rng = np.random.default_rng(30)
    designs = []
    for _ in range(50):
        plies = int(rng.integers(1, 5))
        layup = [float(a) for a in rng.integers(-6, 7, size=plies) * 15]
        t0, t1 = (float(x) for x in np.round(rng.uniform(-90, 90, size=2), 3))
        designs.append(t.Design(layup, t0=t0, t1=t1))
    batch = tmp_path / "designs.jsonl"
    batch.write_text("".join(json.dumps(d.to_dict()) + "\n" for d in designs))
    out = cli("analyse", "--batch", str(batch), "--json", lines=True, fails=True)
    assert len(out) == 50
    refused = 0
    for d, c in zip(designs, out):
        if "error" in c:
            refused += 1
            with pytest.raises(ValueError) as e:
                plate.analyse(d)
            assert str(e.value) == c["error"]
        else:
            assert_same(plate.analyse(d).to_dict(), c)
    assert refused < 10


def test_settings_given_as_flags_and_as_keywords_agree(cli):
    cases = [
        (["--terms", "8", "--v-max", "90"], dict(terms=8, v_max=90)),
        (["--damping-required", "0.01", "--air-density", "1.0"], dict(damping_required=0.01, air_density=1.0)),
        (["--gauss-points", "40"], dict(gauss_points=40)),
        (["--aero", "unsteady", "--terms", "6"], dict(aero="unsteady", terms=6)),
    ]
    for flags, kwargs in cases:
        c = cli("analyse", "--layup", "0,-45,45", "--t0", "-13.84", "--t1", "62.83", "--json", *flags)
        p = t.Plate(t.Settings(**kwargs)).analyse(t.Design.c1(-13.84, 62.83)).to_dict()
        assert_same(p, c)


def test_no_margins_agrees(plate, cli):
    c = cli("analyse", "--layup", "-45,45,45", "--t0", "-12", "--t1", "13.69", "--json", "--no-margins")
    assert_same(plate.analyse(t.Design.c2(-12, 13.69), margins=False).to_dict(), c)
