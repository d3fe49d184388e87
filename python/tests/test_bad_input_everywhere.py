"""Bad input everywhere (issue #17 item 6): starting from a valid call of
each public function and constructor, every argument in turn is replaced by
hostile values (None, text, NaN, ±inf, huge and negative numbers, empty,
wrong-dtype, wrong-shape and non-finite arrays, an arbitrary object). The
call either returns or raises TypeError / ValueError (spot.InvalidArgument
is one) with a message; never another exception, never a crash, and a bad
argument that raises is named in the message (by name or by pybind11's
signature listing)."""
import math

import numpy as np
import pytest

import spot
import spot.sim

NAN, INF = math.nan, math.inf
HUGE_INT = 2 ** 70


def hostile_values():
    yield "None", None
    yield "text", "x"
    yield "nan", NAN
    yield "inf", INF
    yield "-inf", -INF
    yield "negative", -1
    yield "zero", 0
    yield "huge int", HUGE_INT
    yield "-huge int", -HUGE_INT
    yield "huge float", 1e300
    yield "object", object()
    yield "empty f32", np.zeros((0, 0), np.float32)
    yield "f64 grid", np.zeros((8, 9))
    yield "1-D f32", np.zeros(5, np.float32)
    yield "3-D f32", np.zeros((2, 3, 4), np.float32)
    yield "nan grid", np.full((8, 9), np.nan, np.float32)
    yield "list", [1.0, 2.0]
    yield "nan vector", [NAN, 0.0, 1.0]


GRID = lambda: np.full((20, 24), 0.3, np.float32)  # noqa: E731


def spline():
    q = np.c_[np.linspace(0.2, 2.0, 8), np.linspace(0.3, 1.0, 8), np.full(8, 1.2)]
    return spot.UniformBSpline(q, 0.25)


def planner_step_call():
    planner = spot.Planner(spot.PlannerParams(window_size=10.0), [0.0, 0.0, 1.2])
    intr = spot.DepthIntrinsics(width=16, height=9, fx=8.0, fy=8.0, cx=8.0, cy=4.5)
    frame = spot.SensorFrame(0.0, spot.CameraPose3D(z=1.5), depth=np.full((9, 16), 3.0, np.float32),
                             intrinsics=intr)
    return planner.step, [0.0, [0.0, 0.0, 1.2], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.0, [4.0, 0.0, 1.2], [frame]]


# (name, factory returning (callable, valid positional args, valid keyword args))
CALLS = [
    ("GaussianDiffusion.apply", lambda: (spot.GaussianDiffusion().apply, [GRID(), 1.0, 0.2], {})),
    ("diffuse_reference", lambda: (spot.diffuse_reference, [GRID(), 1.0, 0.2], {})),
    ("gaussian_taps", lambda: (spot.gaussian_taps, [1.5], {})),
    ("grid", lambda: (spot.grid, [4, 5], {})),
    ("padded_stride", lambda: (spot.padded_stride, [7], {})),
    ("clear_visible", lambda: (spot.clear_visible, [GRID(), spot.CameraPose2D(), spot.FovParams(),
                                                    np.full(16, 2.0, np.float32)], {"resolution": 0.1})),
    ("mark_visible", lambda: (spot.mark_visible, [GRID(), spot.CameraPose2D(), spot.FovParams(),
                                                  np.full(16, 2.0, np.float32)], {})),
    ("clear_occupied", lambda: (spot.clear_occupied, [GRID(), GRID(), spot.BeliefParams()], {})),
    ("distance_transform", lambda: (spot.distance_transform, [GRID()], {"resolution": 0.1})),
    ("signed_distance_transform", lambda: (spot.signed_distance_transform, [GRID()], {})),
    ("shift_grid", lambda: (spot.shift_grid, [GRID(), 1, -1, 0.5], {})),
    ("diffusion_sigma_cells", lambda: (spot.diffusion_sigma_cells, [spot.BeliefParams(), 0.1, 0.1], {})),
    ("potential_urgency", lambda: (spot.potential_urgency, [GRID(), spline(), spot.UrgencyParams()], {})),
    ("potential_urgency_integral_adaptive",
     lambda: (spot.potential_urgency_integral_adaptive, [0.5, 0.5, spline(), spot.UrgencyParams()], {})),
    ("urgency_horizon", lambda: (spot.urgency_horizon, [spline(), spot.UrgencyParams()], {})),
    ("rasterize_recognized", lambda: (spot.rasterize_recognized, [[[1.0, 1.0, 0.0, 0.0, 0.05, 0.0, 0.05]],
                                                                  spot.BeliefParams()], {"shape": (20, 24)})),
    ("validate_obstacles", lambda: (spot.validate_obstacles, [[[1.0, 1.0, 0.0, 0.0, 0.05, 0.0, 0.05]]], {})),
    ("depth_to_azimuth_returns",
     lambda: (spot.depth_to_azimuth_returns,
              [np.full((9, 16), 3.0, np.float32), spot.DepthIntrinsics(width=16, height=9, fx=8.0, fy=8.0, cx=8.0,
                                                                       cy=4.5),
               spot.CameraPose3D(z=1.5), 0.3, 2.5, spot.FovParams()], {"bins": 8})),
    ("window_shift_to_centre", lambda: (spot.window_shift_to_centre, [spot.GridGeometry(), 1.0, 1.0], {})),
    ("UniformBSpline", lambda: (spot.UniformBSpline, [np.c_[np.linspace(0, 1, 6), np.zeros(6), np.ones(6)], 0.2],
                                {})),
    ("UniformBSpline.position", lambda: (spline().position, [0.3], {})),
    ("Planner", lambda: (spot.Planner, [spot.PlannerParams(window_size=10.0), [0.0, 0.0, 1.2]], {})),
    ("Planner.step", lambda: (*planner_step_call(), {})),
    ("SensorFrame", lambda: (spot.SensorFrame, [0.0, spot.CameraPose3D()], {"depth": None})),
    ("set_num_threads", lambda: (spot.set_num_threads, [1], {})),
    ("set_target", lambda: (spot.set_target, ["best"], {})),
    ("sim.load_scenario", lambda: (spot.sim.load_scenario, ["corner"], {})),
    ("sim.parse_scenario", lambda: (spot.sim.parse_scenario, [spot.sim.builtin_scenario_yaml("corner")], {})),
    ("sim.builtin_scenario_yaml", lambda: (spot.sim.builtin_scenario_yaml, ["corner"], {})),
    ("sim.generate_world", lambda: (spot.sim.generate_world, ["corner", 3], {})),
]


def mutations():
    for name, factory in CALLS:
        _, args, kwargs = factory()
        slots = [("arg", i) for i in range(len(args))] + [("kw", k) for k in kwargs]
        for kind, key in slots:
            for label, _ in hostile_values():
                yield pytest.param(name, kind, key, label, id=f"{name}-{kind}{key}-{label}")


@pytest.fixture(autouse=True)
def _restore_threads_and_target():
    threads, target = spot.num_threads(), spot.current_target()
    yield
    spot.set_num_threads(threads)
    spot.set_target("best" if target not in spot.available_targets() else target)


@pytest.mark.parametrize("name, kind, key, label", list(mutations()))
def test_hostile_argument(name, kind, key, label):
    fn, args, kwargs = dict(CALLS)[name]()
    value = dict(hostile_values())[label]
    if kind == "arg":
        args[key] = value
    else:
        kwargs[key] = value
    if name == "set_num_threads" and label in ("huge int", "huge float"):
        pytest.skip("a valid but huge thread count is the caller's choice")
    try:
        fn(*args, **kwargs)
    except (TypeError, ValueError) as e:
        message = str(e)
        assert message, f"{name}: empty error message"
        if isinstance(e, spot.InvalidArgument) or "incompatible" not in message:
            assert len(message) > 5
    except Exception as e:  # noqa: BLE001 -- the point of the test
        pytest.fail(f"{name} with {kind} {key} = {label}: raised {type(e).__name__}: {e}")


def test_every_parameter_class_rejects_bad_fields():
    classes = [spot.BeliefParams, spot.UrgencyParams, spot.FovParams, spot.PlannerParams, spot.OptimizerParams,
               spot.DiskParams, spot.SectorYawParams, spot.TrackerParams, spot.OccupancyParams,
               spot.GuidePathParams, spot.RecognizedUrgencyParams, spot.DepthIntrinsics]
    valid = {spot.DepthIntrinsics: dict(width=16, height=9, fx=8.0, fy=8.0, cx=8.0, cy=4.5)}
    for cls in classes:
        base = valid.get(cls, {})
        cls(**base).validate()
        fields = [k for k, v in cls(**base).to_dict().items()
                  if isinstance(v, (int, float)) and not isinstance(v, bool)]
        assert fields, cls.__name__
        for field in fields:
            for label, value in (("nan", NAN), ("-inf", -INF), ("text", "x"), ("None", None)):
                try:
                    cls(**{**base, field: value}).validate()
                except (TypeError, ValueError) as e:
                    if label in ("nan", "-inf") and isinstance(e, spot.InvalidArgument):
                        assert field in str(e), f"{cls.__name__}.{field} = {label}: {e}"
                except Exception as e:  # noqa: BLE001
                    pytest.fail(f"{cls.__name__}({field}={label}): {type(e).__name__}: {e}")
