"""Bad arguments give TypeError / ValueError naming the argument, never a
crash and never a silent conversion of an output array."""
import numpy as np
import pytest

import spot

GOOD = np.zeros((20, 30), np.float32)


def call_apply(a):
    spot.GaussianDiffusion().apply(a, 1.0, 0.2)


@pytest.mark.parametrize("bad, exc, words", [
    (None, TypeError, ["field", "None"]),
    ([[0.0, 1.0]], TypeError, ["field", "list"]),
    (GOOD.astype(np.float64), TypeError, ["field", "float64"]),
    (GOOD.astype(np.float16), TypeError, ["field", "float16"]),
    (GOOD.astype(np.int32), TypeError, ["field", "int32"]),
    (np.zeros(30, np.float32), ValueError, ["field", "dimension"]),
    (np.zeros((2, 3, 4), np.float32), ValueError, ["field", "dimension"]),
    (np.zeros((20, 60), np.float32)[:, ::2], ValueError, ["field", "contiguous"]),
    (np.zeros((30, 20), np.float32).T, ValueError, ["field", "contiguous"]),
    (np.zeros((40, 30), np.float32)[::-2], ValueError, ["field", "contiguous"]),
])
def test_bad_grid(bad, exc, words):
    with pytest.raises(exc) as e:
        call_apply(bad)
    for w in words:
        assert w in str(e.value)


def test_float64_output_is_not_converted():
    a = np.full((20, 30), 0.5)
    with pytest.raises(TypeError, match="float64"):
        spot.GaussianDiffusion().apply(a, 1.0, 0.2)
    assert np.all(a == 0.5)
    out = np.zeros((20, 30))
    with pytest.raises(TypeError, match="out"):
        spot.diffuse_reference(GOOD, 1.0, 0.2, out=out)


def test_read_only_output():
    a = GOOD.copy()
    a.flags.writeable = False
    with pytest.raises(ValueError, match="read-only"):
        call_apply(a)


def test_shape_mismatch_names_argument():
    with pytest.raises(ValueError, match="out: shape"):
        spot.diffuse_reference(GOOD, 1.0, 0.2, out=np.zeros((20, 31), np.float32))
    with pytest.raises(ValueError, match="occupancy"):
        spot.clear_occupied(GOOD.copy(), np.zeros((21, 30), np.float32), spot.BeliefParams())
    with pytest.raises(ValueError, match="ranges"):
        spot.clear_visible(GOOD.copy(), spot.CameraPose2D(), spot.FovParams(), np.zeros((2, 2), np.float32))
    with pytest.raises(TypeError, match="ranges"):
        spot.clear_visible(GOOD.copy(), spot.CameraPose2D(), spot.FovParams(), np.zeros(8))


def test_invalid_argument_carries_the_cpp_message():
    with pytest.raises(spot.InvalidArgument) as e:
        spot.GaussianDiffusion().apply(GOOD.copy(), -1.0, 0.2)
    assert isinstance(e.value, ValueError)
    assert "sigma_cells" in str(e.value) and "got -1" in str(e.value)
    with pytest.raises(spot.InvalidArgument, match="BeliefParams.sigma_v"):
        spot.BeliefParams(sigma_v=-1).validate()
    with pytest.raises(spot.InvalidArgument, match="resolution"):
        spot.clear_visible(GOOD.copy(), spot.CameraPose2D(), spot.FovParams(), np.full(8, np.inf, np.float32),
                           resolution=-1.0)
    with pytest.raises(spot.InvalidArgument, match=r"obstacles\[0\]\.cov_xx"):
        spot.validate_obstacles(np.array([[0, 0, 0, 0, -1.0, 0, 0]]))
    with pytest.raises(spot.InvalidArgument):
        spot.set_target("no-such-target")
    with pytest.raises(spot.InvalidArgument, match="control"):
        spot.UniformBSpline(np.zeros((3, 3)), 0.2)


def test_records_errors():
    s = spot.UniformBSpline(np.c_[np.linspace(0, 1, 5), np.zeros(5), np.ones(5)], 0.2)
    ru = spot.RecognizedUrgency()
    with pytest.raises(TypeError, match="obstacles"):
        ru.evaluate(s, None)
    with pytest.raises(ValueError, match="obstacles"):
        ru.evaluate(s, np.zeros((2, 12)))
    with pytest.raises(TypeError, match="obstacles"):
        ru.evaluate(s, "abc")
    with pytest.raises(TypeError, match="unknown field 'sigma'"):
        spot.UrgencyParams(sigma=1.0)
    with pytest.raises(TypeError):
        spot.BeliefParams(sigma_v="fast")


def test_planner_errors():
    p = spot.PlannerParams(window_size=10.0)
    p.belief.sigma_v = -2.0
    with pytest.raises(spot.InvalidArgument, match="sigma_v"):
        spot.Planner(p, [0, 0, 1])
    planner = spot.Planner(spot.PlannerParams(window_size=10.0), [0, 0, 1])
    with pytest.raises(TypeError, match="frames"):
        planner.step(0.0, [0, 0, 1], [0, 0, 0], [0, 0, 0], 0.0, [3, 0, 1], frames=[1, 2])
    cam = spot.CameraPose3D(z=1.0)
    frame = spot.SensorFrame(0.0, cam, depth=np.zeros((90, 160)), intrinsics=spot.DepthIntrinsics())
    with pytest.raises(TypeError, match=r"frames\[0\]\.depth"):
        planner.step(0.0, [0, 0, 1], [0, 0, 0], [0, 0, 0], 0.0, [3, 0, 1], frames=[frame])
    frame = spot.SensorFrame(0.0, cam, depth=np.zeros((80, 160), np.float32), intrinsics=spot.DepthIntrinsics())
    with pytest.raises(ValueError, match=r"frames\[0\]\.depth"):
        planner.step(0.0, [0, 0, 1], [0, 0, 0], [0, 0, 0], 0.0, [3, 0, 1], frames=[frame])
    with pytest.raises(ValueError, match="needs depth"):
        planner.step(0.0, [0, 0, 1], [0, 0, 0], [0, 0, 0], 0.0, [3, 0, 1], frames=[spot.SensorFrame(0.0, cam)])
    with pytest.raises(spot.InvalidArgument):
        planner.step(float("nan"), [0, 0, 1], [0, 0, 0], [0, 0, 0], 0.0, [3, 0, 1])


def test_sim_errors():
    with pytest.raises(spot.InvalidArgument):
        spot.sim.load_scenario("no-such-scenario")
    with pytest.raises(spot.InvalidArgument, match="method"):
        spot.sim.run_trial("corner", "nope")
    with pytest.raises(TypeError, match="scenario"):
        spot.sim.run_trial(42)


def test_overlapping_output():
    a = np.zeros((20, 31), np.float32)
    with pytest.raises(ValueError, match="overlap"):
        spot.diffuse_reference(a[:, :30], 1.0, 0.2, out=a[:, 1:])
    with pytest.raises(ValueError, match="overlap"):
        spot.distance_transform(a, out=a)
    s = spot.UniformBSpline(np.c_[np.linspace(0, 1, 5), np.zeros(5), np.ones(5)], 0.2)
    with pytest.raises(ValueError, match="overlap"):
        spot.potential_urgency(a[:, :30], s, spot.UrgencyParams(), out=a[:, 1:])


def test_bad_keyword_values():
    with pytest.raises(TypeError, match="shape"):
        spot.rasterize_recognized([], spot.BeliefParams(), shape="big")
    with pytest.raises(TypeError, match="out"):
        spot.rasterize_recognized([], spot.BeliefParams())
    intr = spot.DepthIntrinsics(width=4, height=3, fx=2.0, fy=2.0, cx=2.0, cy=1.5)
    with pytest.raises(TypeError, match="bins"):
        spot.depth_to_azimuth_returns(np.zeros((3, 4), np.float32), intr, spot.CameraPose3D(), 0.3, 2.5,
                                      spot.FovParams(), bins="x")
    with pytest.raises(ValueError, match="depth"):
        spot.depth_to_azimuth_returns(np.zeros((4, 3), np.float32), intr, spot.CameraPose3D(), 0.3, 2.5,
                                      spot.FovParams(), bins=8)


@pytest.mark.parametrize("shape", [(0, 0), (0, 5), (1, 7), (7, 1), (1, 1)])
def test_degenerate_grids_do_not_crash(shape):
    a = np.full(shape, 0.2, np.float32)
    for call in (lambda: spot.GaussianDiffusion().apply(a, 1.0, 0.2),
                 lambda: spot.clear_visible(a, spot.CameraPose2D(), spot.FovParams(), np.full(4, np.inf, np.float32)),
                 lambda: spot.distance_transform(a),
                 lambda: spot.diffuse_reference(a, 1.0, 0.2)):
        try:
            call()
        except ValueError:
            pass  # spot.InvalidArgument for an empty grid is fine; a crash is not
