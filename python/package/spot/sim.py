"""spot.sim: the closed-loop simulator of tools/sim (scenarios, trials, evaluations).

    import spot.sim
    trial = spot.sim.run_trial("corner", "spot", seed=1)
    trial["metrics"]["lead_time_s"], trial["log"]["position"].shape

    results = spot.sim.evaluate(["corner"], ["spot"], trials=1)   # the results.json document
"""
import json as _json
import math as _math

from . import _core

_sim = _core.sim
SimConfig = _sim.SimConfig
Scenario = _sim.Scenario
builtin_scenario_names = _sim.builtin_scenario_names
builtin_scenario_yaml = _sim.builtin_scenario_yaml
load_scenario = _sim.load_scenario
parse_scenario = _sim.parse_scenario
method_names = _sim.method_names
run_trial = _sim.run_trial
family_names = _sim.family_names
generate_world = _sim.generate_world
scenario_to_yaml = _sim.scenario_to_yaml


def evaluate(scenarios=None, methods="spot,spot_star,ego,aasa", trials=10, seed=1, jobs=0, d_f=3.0,
             recognized_weight=_math.nan, config=None):
    """Runs an evaluation as ``spot eval`` does and returns its results.json document as dicts.

    scenarios: None (all builtins), a name/file, a Scenario, or a list of them.
    methods: a comma-separated string or a list of names (spot, spot_star, ego, aasa, omni).
    trials per scenario and method; trial k uses seed + k. jobs: worker threads (0: hardware's).
    config: a SimConfig (its d_f and recognized_weight are replaced by the arguments).
    The trials run with the GIL released. Non-finite numbers appear as None, as in the file.
    """
    text = _sim._evaluate_json(scenarios, methods, int(trials), int(seed), int(jobs), float(d_f),
                               float(recognized_weight), config if config is not None else SimConfig())
    return _json.loads(text)


__all__ = ["SimConfig", "Scenario", "builtin_scenario_names", "builtin_scenario_yaml", "load_scenario",
           "parse_scenario", "method_names", "run_trial", "evaluate", "family_names", "generate_world",
           "scenario_to_yaml"]
