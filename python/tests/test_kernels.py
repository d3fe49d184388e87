"""Kernels from Python: zero-copy semantics and results equal to the C++ path
bit for bit (the `spot kernels` CLI, and the fast kernels' documented exact
agreement with their references)."""
import json

import numpy as np
import pytest

import spot

ORIGIN = (-3.2, 1.7)
RES = 0.1


def test_version_and_dispatch():
    assert spot.version() == spot.__version__
    assert spot.current_target() in spot.available_targets() or spot.current_target() == "best"
    assert isinstance(spot.build_info()["commit"], str)
    assert issubclass(spot.InvalidArgument, ValueError)


def test_diffuse_matches_cli_bit_for_bit(cli, belief, tmp_path):
    np.save(tmp_path / "mp.npy", belief)
    params = spot.BeliefParams()
    sigma = spot.diffusion_sigma_cells(params, 0.3, RES)
    for impl in ("fast", "reference"):
        out = tmp_path / impl
        cli("kernels", "diffuse", "--grid", tmp_path / "mp.npy", "--origin", *ORIGIN, "--resolution", RES,
            "--elapsed", 0.3, "--impl", impl, "--out", out)
        expected = np.load(out / "diffused.npy")
        if impl == "fast":
            # The CLI's spot::Grid layout (aligned, padded rows): the fast
            # diffusion's aligned-row SIMD path, as in C++.
            got = spot.as_grid(belief)
            spot.GaussianDiffusion().apply(got, sigma, params.prior, params.truncation_sigmas)
            # Any other row layout: within one float32 ulp of it (the
            # unaligned-row path rounds differently in the last bit).
            plain = belief.copy()
            spot.GaussianDiffusion().apply(plain, sigma, params.prior, params.truncation_sigmas)
            assert np.max(np.abs(plain - expected)) <= 2.4e-7
        else:
            got = spot.diffuse_reference(belief, sigma, params.prior, params.truncation_sigmas)
        assert got.dtype == np.float32 and got.shape == belief.shape
        assert np.array_equal(got, expected.astype(np.float32)), impl


def test_grid_layout():
    g = spot.grid(5, 75, 0.25)
    assert g.shape == (5, 75) and g.dtype == np.float32 and np.all(g == 0.25)
    assert g.strides == (4 * spot.padded_stride(75), 4) and g.ctypes.data % 64 == 0
    assert not g.base[:, 75:].any() if g.base.ndim == 2 else True


def test_predict_equals_apply(belief):
    params = spot.BeliefParams()
    a = belief.copy()
    spot.predict_potential_belief(a, params, 0.2, spot.GaussianDiffusion(), origin=ORIGIN, resolution=RES)
    b = belief.copy()
    spot.GaussianDiffusion().apply(b, spot.diffusion_sigma_cells(params, 0.2, RES), params.prior)
    assert np.array_equal(a, b)


def test_urgency_matches_cli_bit_for_bit(cli, belief, spline, tmp_path):
    np.save(tmp_path / "mp.npy", belief)
    q = spline.control_points
    (tmp_path / "traj.yaml").write_text(
        "knot_span: %r\ncontrol_points:\n%s" % (spline.knot_span, "".join(
            "  - [%r, %r, %r]\n" % tuple(map(float, p)) for p in q)))
    obstacles = [spot.RecognizedObstacle(x=1.5, y=2.0, vx=-0.5, vy=0.1, cov_xx=0.04, cov_yy=0.03, age_s=0.2),
                 spot.RecognizedObstacle(x=3.0, y=0.0, vx=0.0, vy=1.0, cov_xx=0.01, cov_xy=0.002, cov_yy=0.02)]
    (tmp_path / "obs.yaml").write_text("obstacles:\n" + "".join(
        "  - {position: [%r, %r], velocity: [%r, %r], covariance: [%r, %r, %r], age: %r, radius: %r}\n"
        % (o.x, o.y, o.vx, o.vy, o.cov_xx, o.cov_xy, o.cov_yy, o.age_s, o.radius) for o in obstacles))
    origin = (-1.0, -2.0)
    for impl in ("fast", "reference"):
        out = tmp_path / impl
        cli("kernels", "urgency", "--grid", tmp_path / "mp.npy", "--origin", *origin, "--resolution", RES,
            "--trajectory", tmp_path / "traj.yaml", "--obstacles", tmp_path / "obs.yaml", "--impl", impl,
            "--out", out)
        expected = np.load(out / "urgency_potential.npy").astype(np.float32)
        fn = spot.potential_urgency if impl == "fast" else spot.potential_urgency_reference
        got = fn(belief, spline, spot.UrgencyParams(), origin=origin, resolution=RES)
        assert np.array_equal(got, expected), impl
        ur = spot.RecognizedUrgency().evaluate(spline, obstacles, spot.RecognizedUrgencyParams())
        assert ur.tolist() == json.load(open(out / "urgency.json"))["recognized"]


def test_urgency_out_and_in_place(belief, spline):
    ws = spot.PotentialUrgency()
    out = np.zeros_like(belief)
    r = spot.potential_urgency(belief, spline, spot.UrgencyParams(), out=out, workspace=ws)
    assert r is out
    assert ws.stats["nodes"] > 0
    inplace = belief.copy()
    spot.potential_urgency(inplace, spline, spot.UrgencyParams(), out=inplace)
    assert np.array_equal(inplace, out)


def test_records_as_arrays_or_structs(spline):
    obs = [spot.RecognizedObstacle(x=1.0, y=0.5, cov_xx=0.02, cov_yy=0.02)]
    arr = np.array([[1.0, 0.5, 0.0, 0.0, 0.02, 0.0, 0.02]])
    ru = spot.RecognizedUrgency()
    assert ru.evaluate(spline, obs).tolist() == ru.evaluate(spline, arr).tolist()
    a = spot.rasterize_recognized(obs, spot.BeliefParams(), shape=(40, 50), origin=(-1, -1))
    b = spot.rasterize_recognized(arr, spot.BeliefParams(), out=np.zeros((40, 50), np.float32), origin=(-1, -1))
    assert np.array_equal(a, b) and a.max() > 0
    ref = spot.rasterize_recognized_reference(obs, spot.BeliefParams(), shape=(40, 50), origin=(-1, -1))
    assert np.max(np.abs(a - ref)) <= 1e-5 * ref.max() + 1e-7


def test_visibility_fast_equals_reference(belief):
    cam = spot.CameraPose2D(x=0.5, y=4.0, yaw=0.3)
    fov = spot.FovParams()
    ranges = np.full(64, np.inf, np.float32)
    ranges[10:20] = 1.5
    a, b = belief.copy(), belief.copy()
    spot.clear_visible(a, cam, fov, ranges, origin=ORIGIN, resolution=RES)
    spot.clear_visible_reference(b, cam, fov, ranges, origin=ORIGIN, resolution=RES)
    assert np.array_equal(a, b)
    assert (a == 0).sum() > (belief == 0).sum()
    mask = np.zeros_like(belief)
    spot.mark_visible(mask, cam, fov, ranges, origin=ORIGIN, resolution=RES)
    assert np.array_equal(mask == 1, (a == 0) & (belief != 0) | ((mask == 1) & (belief == 0)))
    g = spot.GridGeometry(origin_x=ORIGIN[0], origin_y=ORIGIN[1], resolution=RES, nx=75, ny=53)
    spans = spot.visible_spans(g, cam, fov, ranges)
    assert sum(int(e - b) for _, b, e in spans) == int(mask.sum())


def test_row_padded_view_is_zero_copy(belief):
    """A row slice of a wider array (strides (k·4, 4)) is used in place."""
    wide = np.zeros((53, 96), np.float32)
    wide[:, :75] = belief
    view = wide[:, :75]
    assert not view.flags.c_contiguous
    cam, fov = spot.CameraPose2D(x=0.5, y=4.0), spot.FovParams()
    ranges = np.full(32, np.inf, np.float32)
    spot.clear_visible(view, cam, fov, ranges, origin=ORIGIN, resolution=RES)
    ref = belief.copy()
    spot.clear_visible(ref, cam, fov, ranges, origin=ORIGIN, resolution=RES)
    assert np.array_equal(wide[:, :75], ref)
    assert not wide[:, 75:].any()


def test_depth_to_returns():
    intr = spot.DepthIntrinsics(width=160, height=90, fx=84.0, fy=84.0, cx=80.0, cy=45.0)
    depth = np.full((90, 160), 3.0, np.float32)
    pose = spot.CameraPose3D(x=0, y=0, z=1.2, yaw=0.0)
    fov = spot.FovParams()
    r = spot.depth_to_azimuth_returns(depth, intr, pose, 0.3, 2.5, fov, bins=64)
    ref = spot.depth_to_azimuth_returns_reference(depth, intr, pose, 0.3, 2.5, fov, bins=64)
    assert r.dtype == np.float32 and r.shape == (64,)
    assert np.all(np.abs(r - ref) <= 4e-7 * ref)
    out = np.empty(64, np.float32)
    assert spot.depth_to_azimuth_returns(depth, intr, pose, 0.3, 2.5, fov, out=out) is out


def test_depth_filter_median_and_noise_test():
    rng = np.random.default_rng(4)
    clean = (1.0 + 6.0 * np.add.outer(np.linspace(0, 0.4, 90), np.linspace(0, 0.6, 160))).astype(np.float32)
    noisy = (clean * (1.0 + 0.03 * rng.standard_normal(clean.shape))).astype(np.float32)
    noisy[rng.random(noisy.shape) < 0.05] = 0.0  # holes pass through
    noisy[3, 4] = np.nan
    for r in (1, 2, 3):
        out = spot.depth_median(noisy, r)
        ref = spot.depth_median_reference(noisy, r)
        assert out.dtype == np.float32 and out.shape == noisy.shape
        assert np.array_equal(out, ref, equal_nan=True)
    out = spot.depth_median(noisy)
    assert np.isnan(out[3, 4]) and np.all(out[noisy == 0.0] == 0.0)
    inner = (noisy[3:-3, 3:-3] > 0) & ~np.isnan(noisy[3:-3, 3:-3])
    err = lambda a: np.sqrt(np.mean((a[3:-3, 3:-3][inner] / clean[3:-3, 3:-3][inner] - 1.0) ** 2))
    assert err(out) < err(noisy) / 3.0
    e = spot.depth_noise_test(noisy)
    assert e.noisy and e.samples > 0 and 2 * e.above > e.samples
    ref = spot.depth_noise_test_reference(noisy)
    assert (e.samples, e.above, e.noisy) == (ref.samples, ref.above, ref.noisy)
    assert not spot.depth_noise_test(clean).noisy
    params = spot.DepthFilterParams()
    params.noise_threshold = 0.5  # σ 3 % is below this one
    assert not spot.depth_noise_test(noisy, params).noisy
    with pytest.raises(spot.InvalidArgument, match="radius"):
        spot.depth_median(noisy, 4)
    with pytest.raises(TypeError, match="depth"):
        spot.depth_median(noisy.astype(np.float64))
    p = spot.PlannerParams()
    assert p.depth_filter.mode == spot.DepthFilterMode.automatic
    p.depth_filter.noise_threshold = 0.0
    with pytest.raises(spot.InvalidArgument, match="noise_threshold"):
        p.validate()


def test_distance_transform_fast_equals_reference():
    occ = np.zeros((60, 70), np.float32)
    occ[10:20, 30:35] = 1.0
    occ[40, 5:60] = 1.0
    for fast, ref in ((spot.distance_transform, spot.distance_transform_reference),
                      (spot.signed_distance_transform, spot.signed_distance_transform_reference)):
        a = fast(occ, workspace=spot.DistanceTransformWorkspace(), resolution=0.05)
        b = ref(occ, resolution=0.05)
        # Equal squared cell distances (documented); the final sqrt·res in
        # float32 may differ by one ulp.
        assert np.allclose(a, b, rtol=2.5e-7, atol=0)
    f = spot.DistanceField()
    f.compute(occ, True, resolution=0.05)
    d, gx, gy = f.distance_gradient(1.0, 1.0)
    assert d == pytest.approx(f.distance(1.0, 1.0))
    assert f.array().shape == occ.shape


def test_disk_sums(belief):
    di = spot.DiskIntegrator()
    params = spot.DiskParams(radius=1.5)
    di.set_field(belief, params, origin=ORIGIN, resolution=RES)
    centres = np.array([[0.0, 4.0], [0.5, 3.5]])
    values, grads = di.evaluate(centres)
    assert values.shape == (2,) and grads.shape == (2, 2)
    assert values[0] == di.disk_value(0.0, 4.0)
    assert tuple(grads[1]) == di.contour_gradient(0.5, 3.5)
    ref = spot.disk_value_reference(belief, 0.0, 4.0, 1.5, origin=ORIGIN, resolution=RES)
    assert values[0] == pytest.approx(ref, rel=1e-3)
    g = spot.contour_gradient_reference(belief, 0.5, 3.5, params, origin=ORIGIN, resolution=RES)
    assert np.allclose(grads[1], g, rtol=1e-3, atol=1e-6)


def test_sector_yaw(belief):
    occ = np.zeros_like(belief)
    occ[30:33, 40:60] = 1.0
    scene = spot.OcclusionScene()
    assert scene.update(occ, 0.5, origin=ORIGIN, resolution=RES)
    cam = spot.CameraPose2D(x=0.5, y=4.0)
    params = spot.SectorYawParams(range=2.0)
    result = spot.SectorYawResult()
    r = spot.sector_yaw(scene, belief, [], cam, params, result=result, origin=ORIGIN, resolution=RES)
    assert r["best_yaw"] == result.best_yaw
    assert len(r["bins"]) == params.bin_count()
    fan = spot.sector_yaw_from_radii_reference if hasattr(spot, "sector_yaw_from_radii_reference") else None
    ref = spot.sector_yaw_fan_reference(occ, 0.5, belief, np.zeros((0, 3)), cam, params, origin=ORIGIN,
                                        resolution=RES)
    assert abs(ref["best_value"] - r["best_value"]) <= 1e-6 * max(1.0, abs(ref["best_value"]))


def test_spline_and_geometry(spline):
    assert spline.duration() == pytest.approx(4 * 0.24)
    p = spline.position(np.linspace(0, spline.duration(), 5))
    assert p.shape == (5, 3)
    s = spline.sample_xy([0.0, 0.1])
    assert s["x"][0] == p[0, 0]
    g = spot.GridGeometry(origin_x=-1, origin_y=-1, resolution=0.5, nx=4, ny=4)
    assert g.cell_x(0.1) == 2 and g.cell_centre_x(0) == -0.75
    assert spot.window_shift_to_centre(g, 1.9, -0.9) == (3, -2)  # cell (5, 0) to centre (2, 2)
    a = np.arange(16, dtype=np.float32).reshape(4, 4)
    new_origin = spot.shift_grid(a, 1, 0, -1.0, origin=(-1, -1), resolution=0.5)
    assert new_origin == (-0.5, -1.0)
    assert a[0].tolist() == [1, 2, 3, -1]
