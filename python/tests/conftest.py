"""Shared fixtures of the Python tests: the spot CLI (for bit-for-bit checks
against the C++ path) and small inputs."""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import spot

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli_path():
    """The `spot` executable: $SPOT_CLI (set by ctest) or build/release/tools/spot."""
    p = os.environ.get("SPOT_CLI") or str(ROOT / "build" / "release" / "tools" / "spot")
    return p if os.path.exists(p) else None


@pytest.fixture
def cli():
    p = cli_path()
    if p is None:
        pytest.skip("spot CLI not built (set SPOT_CLI)")

    def run(*args, cwd=None):
        r = subprocess.run([p, *map(str, args)], capture_output=True, text=True, cwd=cwd)
        assert r.returncode == 0, r.stderr + r.stdout
        return r.stdout

    return run


@pytest.fixture
def belief():
    """A 53 × 75 float32 field in [0, 1] (widths not multiples of 16: the
    Python arrays have row stride nx, the CLI's grids a padded one)."""
    rng = np.random.default_rng(7)
    a = rng.random((53, 75), dtype=np.float32)
    a[20:30, 10:40] = 0.0
    return a


@pytest.fixture
def spline():
    q = np.array([[0.0, 0.0, 1.2], [0.4, 0.1, 1.2], [0.9, 0.3, 1.2], [1.5, 0.6, 1.2],
                  [2.0, 1.0, 1.2], [2.6, 1.3, 1.2], [3.1, 1.5, 1.2]])
    return spot.UniformBSpline(q, 0.24)
