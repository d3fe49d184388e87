"""The Planner from Python: a short closed loop on synthetic depth frames."""
import numpy as np

import spot

INTR = spot.DepthIntrinsics(width=160, height=90, fx=84.0, fy=84.0, cx=80.0, cy=45.0)


def depth_frame(t, pos, yaw, wall_x=4.0):
    """A depth image of a wall at x = wall_x seen from pos (z-depth along the axis)."""
    d = np.zeros((90, 160), np.float32)
    u = (np.arange(160) + 0.5 - INTR.cx) / INTR.fx          # x_c / z_c per column
    ang = yaw - np.arctan(u)                                 # world azimuth per column
    dist = (wall_x - pos[0]) / np.maximum(np.cos(ang), 1e-6)  # horizontal distance to the wall
    z = dist * np.cos(np.arctan(u))                          # z-depth
    d[:] = np.where((np.cos(ang) > 0.1) & (dist < 6.0), z, 0.0).astype(np.float32)
    dets = np.array([[2.0 + 0.1 * t, 1.0]])                  # one walker, records as an array
    return spot.SensorFrame(t, spot.CameraPose3D(x=pos[0], y=pos[1], z=pos[2], yaw=yaw), depth=d,
                            intrinsics=INTR, detections=dets)


def run(steps=12):
    params = spot.PlannerParams(window_size=16.0, distance_window=16.0)
    params.optimizer.time_budget_s = 10.0   # deterministic: iteration cap only
    params.replan_budget = 10.0
    planner = spot.Planner(params, [0.0, 0.0, 1.2])
    pos, yaw, outs = np.array([0.0, 0.0, 1.2]), 0.0, []
    for k in range(steps):
        t = k / 30.0
        out = planner.step(t, pos, [0, 0, 0], [0, 0, 0], yaw, [3.0, 3.0, 1.2], frames=[depth_frame(t, pos, yaw)])
        outs.append(out)
        yaw = out["camera_yaw_command"]
    return planner, outs


def test_planner_loop():
    planner, outs = run()
    statuses = {o["status"] for o in outs}
    assert "replanned" in statuses or "replanned_partial" in statuses
    last = [o for o in outs if o["trajectory"] is not None][-1]
    traj = last["trajectory"]
    assert traj.control_points.shape[1] == 3 and traj.duration() > 0
    assert set(last["times"]) >= {"predict", "visibility", "optimize", "total"}
    assert last["obstacles"].shape[1] == 9
    layers = planner.layers()
    n = planner.params.window_cells()
    mp = layers["potential_belief"]
    assert mp["array"].shape == (n, n) and mp["array"].dtype == np.float32
    assert (mp["array"] == 0).any()                  # the camera cleared part of M_p
    assert layers["recognized_belief"]["array"].max() > 0   # the tracked walker
    assert np.array_equal(planner.potential_belief(), mp["array"])
    assert planner.guide_path().shape[1] == 2
    assert len(planner.sector()["bins"]) == 360


def test_planner_deterministic():
    _, a = run(8)
    _, b = run(8)
    for x, y in zip(a, b):
        assert x["status"] == y["status"] and x["camera_yaw_target"] == y["camera_yaw_target"]
        if x["trajectory"] is not None:
            assert np.array_equal(x["trajectory"].control_points, y["trajectory"].control_points)


def test_returns_frames():
    planner = spot.Planner(spot.PlannerParams(window_size=10.0), [0.0, 0.0, 1.0])
    frame = spot.SensorFrame(0.0, spot.CameraPose3D(z=1.0), returns=np.full(87, np.inf, np.float32),
                             detections=[spot.Detection(x=2.0, y=0.5)])
    out = planner.step(0.0, [0, 0, 1], [0, 0, 0], [0, 0, 0], 0.0, [3, 0, 1], frames=[frame])
    assert out["status"] != "no_replan"


def test_sensor_model_set_once():
    """sensor and uav_radius are set once; the planner runs on derived()."""
    params = spot.PlannerParams(window_size=10.0)
    params.sensor.range_max = 5.0
    params.uav_radius = 0.3
    params.validate()
    d = params.derived()
    assert d.fov.range_max == d.sector.fov.range_max == d.disk.radius == d.occupancy.max_range == 5.0
    assert d.optimizer.uav_radius == d.occupancy.inflation_radius == 0.3
    assert spot.Planner(params, [0.0, 0.0, 1.0]).params.disk.radius == 5.0
    params.disk.radius = 4.0
    try:
        params.validate()
        raise AssertionError("a disagreeing copy was accepted")
    except spot.InvalidArgument as e:
        assert "PlannerParams.disk.radius" in str(e) and "PlannerParams.sensor.range_max" in str(e)


def test_threads_share_one_workspace():
    """Two threads calling kernels on one workspace (GIL released inside) wait
    for each other: same results as one after the other, no crash."""
    import threading

    d = spot.GaussianDiffusion()
    grids = [spot.grid(200, 200, 0.2) for _ in range(4)]
    for g in grids:
        g[100, 100] = 1.0
    expected = spot.grid(200, 200, 0.2)
    expected[100, 100] = 1.0
    for _ in range(20):
        d.apply(expected, 2.0, 0.2)

    def work(g):
        for _ in range(20):
            d.apply(g, 2.0, 0.2)

    threads = [threading.Thread(target=work, args=(g,)) for g in grids]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for g in grids:
        assert np.array_equal(g, expected)


def test_planner_layers_while_stepping():
    import threading

    planner, _ = run(3)
    stop = []
    errors = []

    def reader():
        while not stop:
            try:
                planner.layers()
            except Exception as e:  # pragma: no cover - reported below
                errors.append(e)

    th = threading.Thread(target=reader)
    th.start()
    pos = np.array([0.0, 0.0, 1.2])
    for k in range(3, 12):
        t = k / 30.0
        planner.step(t, pos, [0, 0, 0], [0, 0, 0], 0.0, [3.0, 3.0, 1.2], frames=[depth_frame(t, pos, 0.0)])
    stop.append(1)
    th.join()
    assert not errors


def test_dynamic_mask():
    planner = spot.Planner(spot.PlannerParams(window_size=10.0), [0.0, 0.0, 1.2])
    f = depth_frame(0.0, np.array([0.0, 0.0, 1.2]), 0.0)
    for mask in (np.zeros((90, 160), np.uint8), np.zeros((90, 160), bool)):
        f.dynamic_mask = mask
        planner.step(0.0, [0, 0, 1.2], [0, 0, 0], [0, 0, 0], 0.0, [3, 0, 1.2], frames=[f])
    f.dynamic_mask = np.zeros((90, 160), np.int32)
    import pytest
    with pytest.raises(TypeError, match="dynamic_mask"):
        planner.step(0.0, [0, 0, 1.2], [0, 0, 0], [0, 0, 0], 0.0, [3, 0, 1.2], frames=[f])
