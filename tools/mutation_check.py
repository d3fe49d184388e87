#!/usr/bin/python3
"""Mutation check: do the tests catch small semantic changes of the code?

Each mutant in MUTANTS below is one exact text replacement in one source
file (the pattern must occur exactly once there). For each mutant the script
applies it, rebuilds the listed targets incrementally in build/<preset>
(cmake --build build/<preset> --target ...), runs the relevant tests
(ctest -R <regex>), and puts the file back — always: after the run, on an
exception and on Ctrl-C (a copy of the original is kept in
build/<preset>/mutation_check/ until it is restored, and a later run restores
any copy left there first). A mutant is *killed* when a test fails, *survived*
when they all pass; a mutant that does not compile is reported as such (fix
its pattern). At the end it prints the table and the mutation score,
killed / (mutants − survivors listed as equivalent).

    /usr/bin/python3 tools/mutation_check.py                  # all mutants, release tree
    /usr/bin/python3 tools/mutation_check.py --only planner   # ids containing "planner"
    /usr/bin/python3 tools/mutation_check.py --list           # the table of mutants
    /usr/bin/python3 tools/mutation_check.py --check          # every pattern once? (no build)

Not part of CI (it rebuilds once per mutant: about 10 minutes for the whole
table on two cores, a minute when ccache already holds the mutated objects); ctest runs `--self-test`: `--check` and the table
printer on a canned result, no build. docs/testing.md describes it.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@dataclasses.dataclass(frozen=True)
class Mutant:
    id: str           # short name: <area>.<what>
    file: str         # path from the repository root
    pattern: str      # exact text, must occur exactly once in `file`
    replacement: str
    tests: str        # ctest -R regex of the tests that should catch it
    targets: tuple    # build targets those tests need
    equivalent: str = ""  # why a survivor is equivalent (not counted in the score)


T_DIFF = ("test_belief_diffusion_test",)
T_RASTER = ("test_belief_recognized_raster_test",)
T_VIS = ("test_visibility_visibility_test",)
T_YAW = ("test_visibility_sector_yaw_test",)
T_POT = ("test_urgency_potential_urgency_test",)
T_REC = ("test_urgency_recognized_urgency_test",)
T_REG = ("test_urgency_region_test",)
T_OCC = ("test_mapping_occupancy_test",)
T_DT = ("test_mapping_distance_field_test",)
T_GUIDE = ("test_planner_guide_path_test",)
T_OPT = ("test_planner_optimizer_test",)
T_TRACK = ("test_planner_tracker_test",)
T_TRAJ = ("test_planner_trajectory_test",)
T_SAFETY = ("test_planner_safety_check_test", "test_planner_safety_test")
T_ACCEPT = T_SAFETY + ("test_planner_acceptance_test",)
T_METRICS = ("test_sim_metrics_test",)

MUTANTS = [
    # --- belief: diffusion (B1, B2), clearing (B3), recognized raster (B4)
    Mutant("belief.taps_cache_sigma", "kernels/belief/diffusion.cc",
           "taps_.size() != static_cast<std::size_t>(2 * r + 1) || taps_sigma_ != sigma_cells ||",
           "taps_.size() != static_cast<std::size_t>(2 * r + 1) ||",
           r"^(Diffuse|DiffuseReference|GaussianTaps)\.", T_DIFF),
    Mutant("belief.taps_cache_truncation", "kernels/belief/diffusion.cc",
           "|| taps_sigma_ != sigma_cells ||\n      taps_truncation_ != truncation_sigmas)",
           "|| taps_sigma_ != sigma_cells)",
           r"^(Diffuse|DiffuseReference|GaussianTaps)\.", T_DIFF,
           equivalent="the taps depend on σ and R only; the truncation enters through R, "
                      "which the size check compares"),
    Mutant("belief.sigma_cells_units", "kernels/belief/belief_params.cc",
           "return std::sqrt(params.sigma_v * elapsed_s) / resolution;",
           "return std::sqrt(params.sigma_v * elapsed_s) * resolution;",
           r"^(Diffuse|DiffuseReference|GaussianTaps)\.", T_DIFF),
    Mutant("belief.clear_occupied_threshold", "kernels/belief/clear_occupied.cc",
           "m[i] = o[i] >= threshold ? 0.0f : m[i];",
           "m[i] = o[i] > threshold ? 0.0f : m[i];",
           r"^ClearOccupied\.", T_DIFF),
    Mutant("belief.raster_age_growth", "kernels/belief/recognized_raster.cc",
           "const double growth = 0.5 * params.sigma_a * obstacle.age_s * obstacle.age_s;",
           "const double growth = 0.5 * params.sigma_a * obstacle.age_s;",
           r"^RecognizedRaster\.", T_RASTER),
    Mutant("belief.raster_normalisation", "kernels/belief/recognized_raster.cc",
           "g.norm = 1.0 / (2.0 * std::numbers::pi * std::sqrt(det));",
           "g.norm = 1.0 / (std::numbers::pi * std::sqrt(det));",
           r"^RecognizedRaster\.", T_RASTER),
    # --- visibility (V1–V3) and camera yaw (Y1–Y5)
    Mutant("visibility.return_bin_edge", "kernels/visibility/visibility_sector.hpp",
           "bool before_return(int b, double r2) const { return r2 < range2_[b + 1]; }",
           "bool before_return(int b, double r2) const { return r2 <= range2_[b + 1]; }",
           r"^Visibility\.", T_VIS),
    Mutant("visibility.fov_clockwise_edge_closed", "kernels/visibility/visibility_sector.hpp",
           "front(dx, dy) > 0.0 && cross(0, dx, dy) >= 0.0 &&",
           "front(dx, dy) > 0.0 && cross(0, dx, dy) > 0.0 &&",
           r"^Visibility\.", T_VIS),
    Mutant("visibility.fov_counter_clockwise_edge_open", "kernels/visibility/visibility_sector.hpp",
           "           cross(bins_, dx, dy) < 0.0;",
           "           cross(bins_, dx, dy) <= 0.0;",
           r"^Visibility\.", T_VIS),
    Mutant("visibility.simd_bin_edge", "kernels/visibility/visibility_simd.cc",
           "hn::IfThenElse(hn::Ge(cross_g1, zero), above, at));",
           "hn::IfThenElse(hn::Gt(cross_g1, zero), above, at));",
           r"^Visibility\.", T_VIS),
    Mutant("visibility.range_min_scalar_rows", "kernels/visibility/visibility_simd.cc",
           "if (r2 >= s.r_min2() && s.before_return(",
           "if (r2 > 4.0 * s.r_min2() && s.before_return(",
           r"^Visibility\.", T_VIS),
    Mutant("visibility.depth_nearest_return", "kernels/visibility/depth_returns_simd.cc",
           "colmin[u] = std::min(colmin[u], z * k[u]);",
           "colmin[u] = std::max(colmin[u], z * k[u]);",
           r"^DepthToReturns\.", T_VIS),
    Mutant("visibility.depth_last_bin", "kernels/visibility/depth_returns_reference.cc",
           "return b >= 0.0 && b < bins ? static_cast<int>(b) : -1;",
           "return b >= 0.0 && b < bins - 1 ? static_cast<int>(b) : -1;",
           r"^DepthToReturns\.", T_VIS),
    Mutant("yaw.wrap_into_0_2pi", "kernels/visibility/sector_yaw.cc",
           "double yaw = std::remainder((middle + 0.5 * W) * r.bin_width, kTwoPi);",
           "double yaw = std::fmod((middle + 0.5 * W) * r.bin_width, kTwoPi);",
           r"^(SectorYaw|SectorYawParams)\.", T_YAW),
    Mutant("yaw.scene_version_cache", "kernels/visibility/occlusion_scene.cc",
           "if (s.built && s.has_version && s.version == version && s.threshold == occupied_threshold &&",
           "if (s.built && s.has_version && s.threshold == occupied_threshold &&",
           r"^(SectorYaw|OcclusionScene)\.", T_YAW),
    # --- urgency (U1–U8) and region integrals (R1–R3)
    Mutant("urgency.potential_cutoff", "kernels/urgency/potential_urgency_simd.cc",
           "const double k2 = params.cutoff_sigmas * params.cutoff_sigmas;",
           "const double k2 = params.cutoff_sigmas;",
           r"^(PotentialUrgency|UrgencyNodes|UrgencyParams)\.", T_POT),
    Mutant("urgency.row_span_margin", "kernels/urgency/potential_urgency_simd.cc",
           "const auto lo = hn::Min(hn::Max(hn::Sub(hn::Sub(centre, hw), hn::Set(d, 1.0f)), zero), nxf);",
           "const auto lo = hn::Min(hn::Max(hn::Sub(centre, hw), zero), nxf);",
           r"^(PotentialUrgency|UrgencyNodes|UrgencyParams)\.", T_POT,
           equivalent="practically: the margin only covers float rounding of the span at the "
                      "cutoff circle, where a node's Gaussian factor is exp(-cutoff_sigmas^2/2) "
                      "= 3.7e-6 of its peak, below the kernel's 1e-5 tolerance"),
    Mutant("urgency.recognized_discount_sign", "kernels/urgency/recognized_urgency_sundials.cc",
           "if (pb.inv_discount > 0) weight *= std::exp(-t * pb.inv_discount);",
           "if (pb.inv_discount > 0) weight *= std::exp(t * pb.inv_discount);",
           r"^(RecognizedUrgency|RecognizedUrgencyValidation)\.", T_REC),
    Mutant("urgency.disk_band_area", "kernels/urgency/region_simd.cc",
           "const V area = hn::MulAdd(Use(d, c.r2), dphi, hn::MulSub(t1, h1, hn::Mul(t0, h0)));",
           "const V area = hn::MulAdd(Use(d, c.r2), dphi, hn::MulAdd(t1, h1, hn::Mul(t0, h0)));",
           r"^(DiskIntegrator|DiskLattice|DiskParams|DiskRegion)\.", T_REG),
    Mutant("urgency.lattice_generation", "kernels/urgency/disk_lattice.cc",
           "if (seen == generation_) return n;",
           "if (seen != 0) return n;",
           r"^(DiskIntegrator|DiskLattice|DiskParams|DiskRegion)\.", T_REG),
    # --- mapping: occupancy (M1–M3), distance transforms (D1–D3)
    Mutant("mapping.log_odds_miss", "kernels/mapping/occupancy.cc",
           "l_miss_ = static_cast<float>(logit(params.p_miss));",
           "l_miss_ = static_cast<float>(logit(params.p_min));",
           r"^(OccupancyMap|OccupancyInflate|OccupancyParams)\.", T_OCC),
    Mutant("mapping.inflation_radius", "kernels/mapping/occupancy.cc",
           "const double r = p.inflation_radius / res;",
           "const double r = p.inflation_radius / res + 1.0;",
           r"^(OccupancyMap|OccupancyInflate|OccupancyParams)\.", T_OCC),
    Mutant("mapping.sdt_wide_free_up_sweep", "kernels/mapping/distance_transform_simd.cc",
           "for (int pass = 0; pass < (g_free ? 2 : 1); ++pass) {",
           "for (int pass = 0; pass < 1; ++pass) {",
           r"^(DistanceTransform|DistanceTransformReference|DistanceField)\.", T_DT),
    Mutant("mapping.dt_wide_column_tail", "kernels/mapping/distance_transform_simd.cc",
           "for (int i = iv; i < i1; ++i) row[i] = std::min(row[i], below[i] + 1);",
           "for (int i = iv; i < i1; ++i) row[i] = std::min(row[i], below[i]);",
           r"^(DistanceTransform|DistanceTransformReference|DistanceField)\.", T_DT),
    Mutant("mapping.field_cell_centre", "kernels/mapping/distance_field.cc",
           "const double u = (coord - origin) / res - 0.5;  // in cell-centre units",
           "const double u = (coord - origin) / res;  // in cell-centre units",
           r"^(DistanceTransform|DistanceTransformReference|DistanceField)\.", T_DT),
    # --- planner: guide path (P1–P4), optimizer (O1–O5), tracker (K1–K7), spline (T1)
    Mutant("guide.diagonal_cost", "kernels/planner/guide_path.cc",
           "constexpr double kSqrt2 = 1.41421356237309505;",
           "constexpr double kSqrt2 = 1.0;",
           r"^GuidePath\.", T_GUIDE),
    Mutant("guide.reuse_deviation", "kernels/planner/guide_path.cc",
           "if (deviation <= params_.reuse_max_deviation) {",
           "if (deviation <= 100.0 * params_.reuse_max_deviation + 1.0) {",
           r"^GuidePath\.", T_GUIDE),
    Mutant("optimizer.collision_gradient_sign", "kernels/planner/optimizer.cc",
           "g[i].x() -= p.lambda_c * slope * gx;",
           "g[i].x() += p.lambda_c * slope * gx;",
           r"^Optimizer\.", T_OPT),
    Mutant("optimizer.feasibility_ratio", "kernels/planner/optimizer.cc",
           "ratio = std::max(ratio, v / p.v_max);",
           "ratio = std::min(ratio, v / p.v_max);",
           r"^Optimizer\.", T_OPT),
    Mutant("tracker.gate_distance", "kernels/planner/tracker.cc",
           "if (*d2 <= gate2) return true;",
           "if (*d2 <= 4.0 * gate2) return true;",
           r"^Tracker\.", T_TRACK),
    Mutant("tracker.max_age", "kernels/planner/tracker.cc",
           "return time - t.last_detection_time > max_age;",
           "return time - t.last_detection_time > 2.0 * max_age;",
           r"^Tracker\.", T_TRACK),
    Mutant("tracker.velocity_shrinkage", "kernels/planner/tracker.cc",
           "return v2 / (v2 + k * k * std::max(0.0, along));",
           "return v2 / (v2 + std::max(0.0, along));",
           r"^Tracker\.", T_TRACK),
    Mutant("trajectory.basis", "kernels/planner/trajectory.cc",
           "b[1] = (4 - 6 * u2 + 3 * u3) / 6;",
           "b[1] = (4 - 6 * u2 + 3 * u3) / 5;",
           r"^(UniformBSpline|SampleXy)\.", T_TRAJ),
    # --- planner decisions (O5, O10, braking, evasive, kept_previous)
    Mutant("planner.safety_static_margin_sign", "kernels/planner/safety.cc",
           "const double d = distance.distance(p.x(), p.y()) - margin;",
           "const double d = distance.distance(p.x(), p.y()) + margin;",
           r"^SafetyCheck\.", T_SAFETY),
    Mutant("planner.safety_dynamic_margin_sign", "kernels/planner/safety.cc",
           "const double reach = params.uav_radius + params.dynamic_margin;",
           "const double reach = params.uav_radius - params.dynamic_margin;",
           r"^SafetyCheck\.", T_SAFETY),
    Mutant("planner.safety_obstacle_growth_sign", "kernels/planner/safety.cc",
           "const double grown = reach + params.growth * (o.age_s + dt);",
           "const double grown = reach - params.growth * (o.age_s + dt);",
           r"^SafetyCheck\.", T_SAFETY),
    Mutant("planner.safety_failure_at_zero", "kernels/planner/safety.cc",
           "(r.static_clearance < 0.0 || r.dynamic_clearance < 0.0)) r.failure = t;",
           "(r.static_clearance <= 0.0 || r.dynamic_clearance < 0.0)) r.failure = t;",
           r"^SafetyCheck\.", T_SAFETY),
    Mutant("planner.safety_start_clamp", "kernels/planner/safety.cc",
           "distance.distance(p0.x(), p0.y()) - params.start_slack);",
           "distance.distance(p0.x(), p0.y()) + params.start_slack);",
           r"^SafetyCheck\.", T_SAFETY),
    Mutant("planner.partial_horizon", "kernels/planner/acceptance.cc",
           "return c.have && c.failure_time >= p.min_safe_horizon;",
           "return c.have && c.failure_time >= 2.0 * p.min_safe_horizon;",
           r"^(SafetyCheck|Acceptance)\.", T_ACCEPT),
    Mutant("planner.keep_previous", "kernels/planner/acceptance.cc",
           "if (previous_moving(a.previous, p)) return PlanStatus::kept_previous;",
           "if (false && previous_moving(a.previous, p)) return PlanStatus::kept_previous;",
           r"^(SafetyCheck|Acceptance)\.", T_ACCEPT),
    Mutant("planner.evasive_choice", "kernels/planner/acceptance.cc",
           "c.dynamic_clearance > a.braking_dynamic_clearance) {",
           "c.dynamic_clearance < a.braking_dynamic_clearance) {",
           r"^(SafetyCheck|Acceptance)\.", T_ACCEPT),
    Mutant("planner.evasive_needs_static_clearance", "kernels/planner/acceptance.cc",
           "if (c.have && c.static_clearance >= 0.0 && a.obstacles &&",
           "if (c.have && a.obstacles &&",
           r"^(SafetyCheck|Acceptance)\.", T_ACCEPT),
    Mutant("planner.escape_only_when_hitting", "kernels/planner/planner.cc",
           "if (directions <= 0 || obstacles.empty() || !(reference < params.escape_trigger)) return;",
           "if (directions <= 0 || obstacles.empty()) return;",
           r"^SafetyCheck\.Escape", ("test_planner_safety_check_test",)),
    Mutant("planner.escape_trigger", "kernels/planner/planner.cc",
           "!(reference < params.escape_trigger)) return;",
           "!(reference < 0.0)) return;",
           r"^SafetyCheck\.Escape", ("test_planner_safety_check_test",)),
    Mutant("planner.escape_must_be_better", "kernels/planner/planner.cc",
           "!(best_score.dynamic_clearance > reference)) {",
           "false) {",
           r"^SafetyCheck\.Escape", ("test_planner_safety_check_test",)),
    Mutant("planner.escape_choice_caps_clearance", "kernels/planner/escape.cc",
           "const double da = std::min(a.dynamic_clearance, enough);",
           "const double da = a.dynamic_clearance;",
           r"^(Escape|SafetyCheck\.Escape)", ("test_planner_escape_test", "test_planner_safety_check_test")),
    Mutant("planner.escape_brakes_after_go_time", "kernels/planner/escape.cc",
           "if (t > go_time) s += phase(vg, Eigen::Vector2d::Zero(), a_max, t - go_time, nullptr);",
           "if (t > go_time) s += vg * (t - go_time);",
           r"^(Escape|SafetyCheck\.Escape)", ("test_planner_escape_test", "test_planner_safety_check_test")),
    Mutant("planner.rebound_weight", "kernels/planner/solve_pool.cc",
           "heavier.lambda_c *= params.rebound_weight_factor;",
           "heavier.lambda_c *= 1.0;",
           r"^SolvePool\.", ("test_planner_solve_pool_test",)),
    Mutant("planner.reallocation_cap", "kernels/planner/solve_pool.cc",
           "if (cap > 0 && cap < full.max_iterations) {",
           "if (cap > 0 && cap > full.max_iterations) {",
           r"^SolvePool\.", ("test_planner_solve_pool_test",)),
    Mutant("planner.rebound_kept_when_safer", "kernels/planner/acceptance.cc",
           "return rebound_failure < 0.0 || rebound_failure > first_failure;",
           "return rebound_failure < 0.0 || rebound_failure >= 0.0;",
           r"^(SolvePool|Acceptance)\.", T_ACCEPT + ("test_planner_solve_pool_test",)),
    # --- simulator metrics (tools/sim/trial_log.cc)
    Mutant("metrics.lead_time_at_entry", "tools/sim/trial_log.cc",
           "if (first_detection >= 0 && first_detection <= enter)",
           "if (first_detection >= 0 && first_detection < enter)",
           r"^(ComputeMetrics|NearestRankPercentile|TrialOutcome)\.", T_METRICS,
           equivalent="detected exactly at entry adds time[enter] - time[first_detection] = 0 "
                      "to the lead sum, the same as adding nothing"),
    Mutant("metrics.lead_time_after_entry", "tools/sim/trial_log.cc",
           "if (first_detection >= 0 && first_detection <= enter)\n",
           "if (first_detection >= 0)\n",
           r"^(ComputeMetrics|NearestRankPercentile|TrialOutcome)\.", T_METRICS),
    Mutant("metrics.encounter_radius", "tools/sim/trial_log.cc",
           "if (distance <= d_f) {",
           "if (distance <= 0.9 * d_f) {",
           r"^(ComputeMetrics|NearestRankPercentile|TrialOutcome)\.", T_METRICS),
    Mutant("metrics.coverage_weights", "tools/sim/trial_log.cc",
           "within_time += weight[k];",
           "within_time += 1.0;",
           r"^(ComputeMetrics|NearestRankPercentile|TrialOutcome)\.", T_METRICS),
    Mutant("metrics.dynamic_clearance_radius", "tools/sim/trial_log.cc",
           "std::min(m.min_dynamic_clearance, distance - log.uav_radius - obstacle.radius);",
           "std::min(m.min_dynamic_clearance, distance - log.uav_radius);",
           r"^(ComputeMetrics|NearestRankPercentile|TrialOutcome)\.", T_METRICS),
    Mutant("metrics.p99", "tools/sim/trial_log.cc",
           "m.planner_time_p99 = nearest_rank_percentile(log.planner_time, 0.99);",
           "m.planner_time_p99 = nearest_rank_percentile(log.planner_time, 0.95);",
           r"^(ComputeMetrics|NearestRankPercentile|TrialOutcome)\.", T_METRICS),
]


@dataclasses.dataclass
class Result:
    mutant: Mutant
    status: str       # killed | survived | build_error | error
    seconds: float = 0.0
    detail: str = ""


def line_of(text: str, index: int) -> int:
    return text.count("\n", 0, index) + 1


def check_patterns(mutants) -> list[str]:
    """Errors for patterns that do not occur exactly once (or files missing)."""
    errors = []
    ids = set()
    for m in mutants:
        if m.id in ids:
            errors.append(f"{m.id}: duplicate id")
        ids.add(m.id)
        path = ROOT / m.file
        if not path.is_file():
            errors.append(f"{m.id}: {m.file} does not exist")
            continue
        count = path.read_text(encoding="utf-8").count(m.pattern)
        if count != 1:
            errors.append(f"{m.id}: pattern occurs {count} times in {m.file} (must be once)")
        if m.pattern == m.replacement:
            errors.append(f"{m.id}: replacement equals the pattern")
        if not m.targets:
            errors.append(f"{m.id}: no build targets")
    return errors


# A function definition's first line, at the top level or one indent deep (a
# member defined in its class): return type or qualified name, the name, "(".
DEFINITION = re.compile(r"^(?: {0,2})(?:[\w:<>,*&~\[\]]+\s+)*?(?:[\w:<>,*&~]+\s+)?"
                        r"(?P<name>~?[A-Za-z_][\w]*(?:::~?[A-Za-z_]\w*)*)\s*\(")
CONSTANT = re.compile(r"^(?:static\s+)?(?:inline\s+)?constexpr\s+[\w:<>]+\s+(?P<name>\w+)\s*=")
NOT_FUNCTIONS = {"if", "for", "while", "switch", "return", "catch", "sizeof", "static_assert",
                 "defined", "HWY_EXPORT", "HWY_DYNAMIC_DISPATCH", "TEST"}


def enclosing_function(text: str, index: int) -> str:
    """The name of the function definition that holds text[index] ("" if none
    found): the nearest line above, at most one indent deep, that opens a
    definition (a name and "(", then "{" on it or a following line before ";")."""
    lines = text[:index].split("\n")
    for k in range(len(lines) - 1, -1, -1):
        m = DEFINITION.match(lines[k])
        if (not m or "=" in lines[k][:m.start("name")] or m.group("name") in NOT_FUNCTIONS
                or m.group("name").startswith("std::")):
            continue
        rest = "\n".join(lines[k:k + 8])
        brace, semi = rest.find("{"), rest.find(";")
        if brace >= 0 and (semi < 0 or brace < semi):
            return m.group("name")
    return ""


def location(m: Mutant) -> str:
    """file:function of the mutated code (stable across unrelated edits, unlike a
    line number); a namespace-scope constant is named by itself."""
    path = ROOT / m.file
    try:
        text = path.read_text(encoding="utf-8")
        i = text.find(m.pattern)
        if i < 0:
            return m.file
        constant = CONSTANT.match(text[text.rfind("\n", 0, i) + 1:])
        name = constant.group("name") if constant else enclosing_function(text, i)
        return f"{m.file}:{name}" if name else m.file
    except OSError:
        return m.file


def score(results) -> tuple[int, int, int, float]:
    """(killed, counted, equivalent survivors, score in %) over mutants that built."""
    built = [r for r in results if r.status in ("killed", "survived")]
    killed = sum(r.status == "killed" for r in built)
    equivalent = sum(r.status == "survived" and bool(r.mutant.equivalent) for r in built)
    counted = len(built) - equivalent
    return killed, counted, equivalent, (100.0 * killed / counted if counted else float("nan"))


def format_table(results) -> str:
    rows = [("mutant", "where", "result", "first failing test", "s")]
    for r in results:
        status = r.status
        if status == "survived" and r.mutant.equivalent:
            status = "survived (equivalent)"
        killer = r.detail if r.status == "killed" else ""
        rows.append((r.mutant.id, location(r.mutant), status, killer, f"{r.seconds:.0f}"))
    widths = [max(len(row[c]) for row in rows) for c in range(len(rows[0]))]
    lines = []
    for k, row in enumerate(rows):
        lines.append("| " + " | ".join(cell.ljust(widths[c]) for c, cell in enumerate(row)) + " |")
        if k == 0:
            lines.append("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    killed, counted, equivalent, pct = score(results)
    others = [r for r in results if r.status not in ("killed", "survived")]
    lines.append("")
    lines.append(f"mutation score: {killed}/{counted} killed = {pct:.1f} % "
                 f"({equivalent} equivalent survivor(s) not counted"
                 + (f"; {len(others)} did not build or run" if others else "") + ")")
    for r in results:
        if r.status == "survived" and r.mutant.equivalent:
            lines.append(f"  equivalent: {r.mutant.id}: {r.mutant.equivalent}")
        elif r.status == "survived":
            lines.append(f"  SURVIVED: {r.mutant.id}: {r.mutant.file}: "
                         f"{r.mutant.pattern!r} -> {r.mutant.replacement!r}")
        elif r.status not in ("killed",):
            lines.append(f"  {r.status.upper()}: {r.mutant.id}: {r.detail}")
    return "\n".join(lines)


class Restorer:
    """Keeps a copy of each file it mutates until the original is back."""

    def __init__(self, backup_dir: Path):
        self.backup_dir = backup_dir
        self.backup_dir.mkdir(parents=True, exist_ok=True)
        self.active: dict[Path, Path] = {}

    def recover_leftovers(self):
        for meta in sorted(self.backup_dir.glob("*.json")):
            info = json.loads(meta.read_text())
            target, copy = Path(info["file"]), Path(info["copy"])
            if copy.is_file():
                shutil.copyfile(copy, target)
                print(f"restored {target} from a previous interrupted run", file=sys.stderr)
                copy.unlink()
            meta.unlink()

    def mutate(self, path: Path, new_text: str):
        key = path.as_posix().replace("/", "_")
        copy = self.backup_dir / (key + ".orig")
        shutil.copyfile(path, copy)
        (self.backup_dir / (key + ".json")).write_text(json.dumps({"file": str(path), "copy": str(copy)}))
        self.active[path] = copy
        path.write_text(new_text, encoding="utf-8")

    def restore_all(self):
        for path, copy in list(self.active.items()):
            shutil.copyfile(copy, path)
            copy.unlink()
            key = path.as_posix().replace("/", "_")
            (self.backup_dir / (key + ".json")).unlink(missing_ok=True)
            del self.active[path]


def run(cmd, log, timeout):
    """Runs cmd in the repository root, its output into the log; (exit status, output)."""
    log.write("$ " + " ".join(cmd) + "\n")
    log.flush()
    p = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       timeout=timeout, text=True, errors="replace")
    log.write(p.stdout)
    log.flush()
    return p.returncode, p.stdout


def ctest_command(build_dir: str, regex: str) -> list:
    return ["ctest", "--test-dir", build_dir, "-R", regex, "--no-tests=error", "--timeout", "600",
            "--stop-on-failure"]


def failed_tests(output: str) -> list:
    """Test names from ctest's "The following tests FAILED:" list."""
    names, listing = [], False
    for line in output.splitlines():
        if line.startswith("The following tests FAILED"):
            listing = True
        elif listing and " - " in line:
            names.append(line.split(" - ", 1)[1].rsplit(" (", 1)[0].strip())
    return names


def run_mutant(m: Mutant, preset: str, restorer: Restorer, log, jobs: int) -> Result:
    path = ROOT / m.file
    original = path.read_text(encoding="utf-8")
    if original.count(m.pattern) != 1:
        return Result(m, "error", 0.0, f"pattern occurs {original.count(m.pattern)} times")
    t0 = time.monotonic()
    build_dir = f"build/{preset}"
    try:
        restorer.mutate(path, original.replace(m.pattern, m.replacement, 1))
        log.write(f"\n===== {m.id} ({location(m)})\n")
        rc, _ = run(["cmake", "--build", build_dir, "-j", str(jobs), "--target", *m.targets], log, 3600)
        if rc != 0:
            return Result(m, "build_error", time.monotonic() - t0, f"cmake --build exited {rc}")
        rc, output = run(ctest_command(build_dir, m.tests), log, 3600)
        status = "killed" if rc != 0 else "survived"
        return Result(m, status, time.monotonic() - t0, ", ".join(failed_tests(output)))
    except subprocess.TimeoutExpired:
        return Result(m, "killed", time.monotonic() - t0, "timed out")
    finally:
        restorer.restore_all()


def self_test() -> int:
    """The table and score on a canned result (no build): ctest's smoke test."""
    fake = [Result(MUTANTS[0], "killed", 12.0, "Diffuse.ReusedObjectMatchesAFreshOne"),
            Result(MUTANTS[1], "survived", 9.0),
            Result(MUTANTS[2], "survived", 8.0), Result(MUTANTS[3], "killed", 7.0),
            Result(MUTANTS[4], "build_error", 3.0, "cmake --build exited 1")]
    table = format_table(fake)
    print(table)
    killed, counted, equivalent, pct = score(fake)
    ok = (killed, counted, equivalent) == (2, 3, 1) and abs(pct - 200.0 / 3.0) < 1e-9
    ok = ok and "66.7 %" in table and "SURVIVED: " + MUTANTS[2].id in table
    ok = ok and "equivalent: " + MUTANTS[1].id in table and "BUILD_ERROR" in table
    ok = ok and "Diffuse.ReusedObjectMatchesAFreshOne" in table
    canned = ("The following tests FAILED:\n\t 12 - SafetyCheck.DynamicMarginEvasive (Failed)\n"
              "\t 13 - Walls/BlindCorner.Avoids/0 (SEGFAULT)\nErrors while running CTest\n")
    ok = ok and failed_tests(canned) == ["SafetyCheck.DynamicMarginEvasive", "Walls/BlindCorner.Avoids/0"]
    if not ok:
        print("self-test: unexpected table or score", file=sys.stderr)
        return 1
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--preset", default="release", help="build tree build/<preset> (default release)")
    ap.add_argument("--only", default="", help="run the mutants whose id contains this text")
    ap.add_argument("--list", action="store_true", help="print the mutants and exit")
    ap.add_argument("--check", action="store_true",
                    help="verify that every pattern occurs exactly once, no build")
    ap.add_argument("--self-test", action="store_true",
                    help="--check, then the table printer on a canned result (ctest's smoke test)")
    ap.add_argument("--jobs", type=int, default=2, help="build jobs (default 2)")
    ap.add_argument("--no-baseline", action="store_true",
                    help="skip the check that the unmutated tree passes the selected tests")
    ap.add_argument("--json", default="", help="also write the results to this JSON file")
    args = ap.parse_args()

    build_dir = ROOT / "build" / args.preset
    if (build_dir / "mutation_check").is_dir():
        # A run killed without a chance to clean up (SIGKILL, power) left a
        # mutated file behind: put the original back first.
        Restorer(build_dir / "mutation_check").recover_leftovers()
    errors = check_patterns(MUTANTS)
    if args.self_test:
        for e in errors:
            print("error: " + e, file=sys.stderr)
        rc = self_test()
        if not errors:
            print(f"{len(MUTANTS)} mutants, every pattern occurs exactly once")
        return 2 if errors else rc
    if args.list:
        for m in MUTANTS:
            print(f"{m.id:40} {location(m):50} {m.tests}")
        print(f"{len(MUTANTS)} mutants")
    if errors:
        for e in errors:
            print("error: " + e, file=sys.stderr)
        return 2
    if args.check:
        print(f"{len(MUTANTS)} mutants, every pattern occurs exactly once")
        return 0
    if args.list:
        return 0

    if not (build_dir / "CMakeCache.txt").is_file():
        print(f"error: {build_dir} is not configured (cmake --preset {args.preset})", file=sys.stderr)
        return 2
    restorer = Restorer(build_dir / "mutation_check")
    selected = [m for m in MUTANTS if args.only in m.id]
    log_path = build_dir / "mutation_check" / "log.txt"
    results = []

    def on_signal(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, on_signal)
    try:
        with open(log_path, "w", encoding="utf-8") as log:
            if not args.no_baseline:
                # The unmutated tree must pass every selected test set, or a
                # failure would count as a kill.
                targets = sorted({t for m in selected for t in m.targets})
                rc, _ = run(["cmake", "--build", str(build_dir), "-j", str(args.jobs), "--target",
                             *targets], log, 3600)
                for regex in sorted({m.tests for m in selected}):
                    if rc == 0:
                        rc, output = run(ctest_command(str(build_dir), regex), log, 3600)
                if rc != 0:
                    print(f"error: the unmutated tree does not build or pass its tests ({log_path})",
                          file=sys.stderr)
                    return 1
                print(f"baseline: the unmutated tree passes the {len({m.tests for m in selected})} "
                      "test sets", flush=True)
            for k, m in enumerate(selected):
                r = run_mutant(m, args.preset, restorer, log, args.jobs)
                results.append(r)
                print(f"[{k + 1}/{len(selected)}] {m.id}: {r.status} ({r.seconds:.0f} s)", flush=True)
    except KeyboardInterrupt:
        print("interrupted; sources restored", file=sys.stderr)
    finally:
        restorer.restore_all()
    print()
    print(format_table(results))
    print(f"(build and test output: {log_path})")
    if args.json:
        Path(args.json).write_text(json.dumps([
            {"id": r.mutant.id, "file": r.mutant.file, "status": r.status, "seconds": r.seconds,
             "detail": r.detail, "equivalent": r.mutant.equivalent} for r in results], indent=1))
    # Leave the build tree matching the restored sources.
    targets = sorted({t for r in results for t in r.mutant.targets})
    if targets:
        try:
            subprocess.run(["cmake", "--build", str(build_dir), "-j", str(args.jobs), "--target",
                            *targets], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        except KeyboardInterrupt:
            print("interrupted the final rebuild; run cmake --build before testing", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
