"""Fixtures of the towsteer package's tests.

The tests run against the package on PYTHONPATH (as ``cargo test`` stages it: tests/cli/python.rs)
or installed with ``pip install ./python``. Those that compare with the command-line tool need
it: the environment variable TOWSTEER_CLI names the ``towsteer`` binary (``cargo test`` sets it
to the binary of the same build); without it they are skipped, except when CI is set.
"""

import json
import os
import subprocess

import pytest

import towsteer as t


@pytest.fixture(scope="session")
def plate():
    return t.Plate(t.Settings())


@pytest.fixture(scope="session")
def cli():
    """Runs the towsteer binary with the given arguments and returns its JSON output."""
    exe = os.environ.get("TOWSTEER_CLI")
    if not exe:
        if os.environ.get("CI"):
            pytest.fail("TOWSTEER_CLI must name the towsteer binary when CI is set")
        pytest.skip("TOWSTEER_CLI is not set (the towsteer binary to compare with)")

    def run(*args, stdin=None, lines=False, fails=False):
        """`fails`: a batch may have failed lines (exit code 1, each failure an error line)."""
        out = subprocess.run(
            [exe, *args], capture_output=True, text=True, input=stdin, timeout=600
        )
        ok = (0, 1) if fails else (0,)
        assert out.returncode in ok, f"towsteer {' '.join(args)} failed: {out.stderr}"
        if lines:
            return [json.loads(line) for line in out.stdout.splitlines() if line.strip()]
        return json.loads(out.stdout)

    return run
