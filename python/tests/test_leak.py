"""No leak over 10^4 calls: resident set size from /proc/self/statm before
and after, after a warm-up, with a tolerance for allocator noise."""
import os

import numpy as np
import pytest

import spot

N = 10_000
TOLERANCE_MB = 8.0


def rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def check(fn):
    for _ in range(200):
        fn()
    before = rss_mb()
    for _ in range(N):
        fn()
    grown = rss_mb() - before
    assert grown < TOLERANCE_MB, "RSS grew by %.1f MB over %d calls" % (grown, N)


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="needs /proc")
def test_no_leak_kernels():
    mp = spot.grid(64, 64, 0.2)
    d = spot.GaussianDiffusion()
    cam, fov = spot.CameraPose2D(x=3.2, y=3.2), spot.FovParams(range_max=2.0)
    ranges = np.full(32, np.inf, np.float32)
    spline = spot.UniformBSpline(np.c_[np.linspace(0, 1, 5), np.zeros(5), np.ones(5)], 0.2)
    obs = np.array([[1.0, 1.0, 0.5, 0.0, 0.01, 0.0, 0.01]])

    def calls():
        d.apply(mp, 0.5, 0.2)
        spot.clear_visible(mp, cam, fov, ranges)
        spot.rasterize_recognized(obs, spot.BeliefParams(), shape=(32, 32))
        spline.position(0.1)

    check(calls)


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="needs /proc")
def test_no_leak_errors():
    """Error paths (exceptions through the bindings) do not leak either."""
    bad64 = np.zeros((16, 16))
    d = spot.GaussianDiffusion()

    def calls():
        for bad in (bad64, None):
            try:
                d.apply(bad, 0.5, 0.2)
            except (TypeError, ValueError):
                pass
        try:
            spot.BeliefParams(sigma_v=-1.0).validate()
        except spot.InvalidArgument:
            pass

    check(calls)


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="needs /proc")
def test_no_leak_urgency():
    mp = spot.grid(24, 24, 0.2)
    out = spot.grid(24, 24)
    ws = spot.PotentialUrgency()
    spline = spot.UniformBSpline(np.c_[np.linspace(0, 1, 5), np.zeros(5), np.ones(5)], 0.2)
    params = spot.UrgencyParams(nodes=8, horizon_s=0.5)

    check(lambda: spot.potential_urgency(mp, spline, params, out=out, workspace=ws))
