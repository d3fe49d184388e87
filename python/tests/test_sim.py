"""spot.sim against the CLI: run_trial == `spot run`, evaluate == `spot eval`'s
results.json (everything but the planner's wall-time figures, which depend
on the machine)."""
import json
import math
import threading
import time

import numpy as np

import spot
import spot.sim


def strip_wall_time(x):
    """Drops the keys holding wall-clock measurements (planner_ms_*)."""
    if isinstance(x, dict):
        return {k: strip_wall_time(v) for k, v in x.items() if not k.startswith("planner_ms")}
    if isinstance(x, list):
        return [strip_wall_time(v) for v in x]
    return x


def test_scenarios():
    names = spot.sim.builtin_scenario_names()
    assert names[:4] == ["street", "corner", "museum", "forest"]
    sc = spot.sim.load_scenario("corner")
    assert sc.name == "corner" and sc.boxes.shape[1] == 6 and len(sc.dynamics) >= 1
    same = spot.sim.parse_scenario(spot.sim.builtin_scenario_yaml("corner"), "text")
    assert np.array_equal(same.boxes, sc.boxes)


def test_run_trial_matches_spot_run(cli, tmp_path):
    cli("run", "--scenario", "corner", "--method", "spot", "--seed", 1, "--out", tmp_path)
    expected = json.load(open(tmp_path / "corner_spot_1.json"))
    got = spot.sim.run_trial("corner", "spot", 1)
    assert got["outcome"] == expected["outcome"] and got["end_time"] == expected["end_time"]
    m = dict(got["metrics"])
    assert m.pop("outcome") == expected["outcome"]
    assert strip_wall_time(m) == strip_wall_time(expected["metrics"])
    log = got["log"]
    samples = expected["samples"]
    assert len(log["time"]) == len(samples)
    assert log["time"].tolist() == [s["t"] for s in samples]
    assert log["position"].tolist() == [s["p"] for s in samples]
    assert log["velocity"].tolist() == [s["v"] for s in samples]
    assert log["camera_yaw"].tolist() == [s["camera_yaw"] for s in samples]
    for k, o in enumerate(log["obstacles"]):
        assert o["position"].tolist() == [s["obstacles"][k]["p"] for s in samples]
        assert o["detected"].tolist() == [s["obstacles"][k]["detected"] for s in samples]
        assert o["detectable"].tolist() == [s["obstacles"][k]["detectable"] for s in samples]
        assert not (o["detected"] & ~o["detectable"]).any()  # what was seen was detectable
    assert len(log["planner_time"]) == len(expected["planner_time_ms"])


def test_evaluate_matches_spot_eval(cli, tmp_path):
    cli("eval", "--scenario", "corner", "--methods", "spot", "--trials", 1, "--no-pictures", "--quiet",
        "--out", tmp_path)
    expected = json.load(open(tmp_path / "results.json"))
    got = spot.sim.evaluate(["corner"], ["spot"], trials=1)
    assert set(got) == set(expected)
    # The build block names the commit and dirtiness at each binary's build
    # (the CLI and the module may be built at different times).
    assert set(got["config"].pop("build")) == set(expected["config"].pop("build"))
    assert strip_wall_time(got) == strip_wall_time(expected)


def test_trial_releases_the_gil():
    """A trial runs with the GIL released: Python threads keep running."""
    ticks = []
    result = {}

    def work():
        result["t"] = spot.sim.run_trial("corner", "ego", 3)

    th = threading.Thread(target=work)
    th.start()
    while th.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.005)
    th.join()
    assert result["t"]["outcome"] in ("success", "collision", "timeout")
    assert len(ticks) > 20          # the main thread was not blocked for the trial
    gaps = np.diff(ticks)
    assert gaps.max() < 1.0


def test_trial_snapshots_do_not_change_the_trial():
    plain = spot.sim.run_trial("corner", "spot", 2)
    snap = spot.sim.run_trial("corner", "spot", 2, snapshots=[2.0, 5.0])
    assert plain["log"]["position"].tolist() == snap["log"]["position"].tolist()
    s = snap["snapshots"]
    assert len(s) == 2 and 2.0 <= s[0]["time"] < s[1]["time"]
    mp = s[0]["layers"]["potential_belief"]
    assert mp["array"].dtype == np.float32 and mp["array"].ndim == 2
    assert s[0]["trajectory"].duration() > 0 and len(s[0]["sector"]["bins"]) == 360


def test_generated_family_worlds():
    assert spot.sim.family_names() == ["street", "corridors", "corner", "forest"]
    w = spot.sim.generate_world("corner", 3, 7)
    assert w.name == "corner_003"
    # The YAML reproduces the world exactly, and the same call the same world.
    again = spot.sim.parse_scenario(spot.sim.scenario_to_yaml(w), "text")
    assert np.array_equal(again.boxes, w.boxes) and again.time_limit == w.time_limit
    assert np.array_equal(spot.sim.generate_world("corner", 3, 7).boxes, w.boxes)
    assert not np.array_equal(spot.sim.generate_world("corner", 4, 7).boxes, w.boxes)
    try:
        spot.sim.generate_world("plaza", 0, 1)
    except ValueError as e:
        assert "plaza" in str(e)
    else:
        raise AssertionError("an unknown family must raise")
