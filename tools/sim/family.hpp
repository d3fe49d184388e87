// Generated scenario families (issue #13): many random worlds of one kind
// (street, corridors, corner, forest), each a plain Scenario that
// parse_scenario() accepts and scenario_to_yaml() writes (SPEC §4.1).
//
// Determinism: world (family, index, seed) is drawn from splitmix64 (rng.hpp)
// seeded by a mix of the three, with no std:: distributions; every generated
// number is rounded to 1 mm (speeds and times to 0.01), so the same triple
// gives the same Scenario on any machine. (The only libm calls are sin/cos
// of the corner angle and sqrt; their last-ulp differences vanish in the
// rounding.) A world that fails the feasibility check below is redrawn from
// a derived seed (attempt 1, 2, ...; deterministic); after 64 failed attempts
// generate_world throws.
//
// Feasibility (every world): the goal is reachable from the start on a 0.1 m
// grid of the static footprints inflated by 0.3 m (UAV radius 0.25 m + 5 cm),
// the grid path is 22–50 m long, every pedestrian waypoint and every point of
// its path (sampled every 5 cm) is clear of the static footprints by its
// radius, no pedestrian starts within 1.5 m of the UAV start, and
// parse_scenario(scenario_to_yaml(s)) accepts the world and reproduces it.
// The time limit is 12 s + 1.0 s per metre of that grid path.
//
// Families (ranges drawn uniformly; "trigger" = the pedestrian starts when
// the UAV's x exceeds a value a few metres before its crossing):
//  street    straight street along +x, length 30–50 m (goal 5 m before its
//            end), 6–10 m between the building fronts (12 m tall), 1–2 alleys
//            (2–3 m wide) per side, parked vehicles (4–5.5 × 1.8–2 m,
//            2.2–2.8 m tall) along both kerbs with random gaps (1–7 m; in
//            streets under 7 m wide the two kerbs never overlap in x, so a
//            lane of ≥ 2.5 m stays), 2–4 pedestrians: stepping out from
//            behind a vehicle and crossing, walking out of an alley across
//            the street, or patrolling diagonally across the lane
//            (pingpong); speeds 0.8–1.6 m/s.
//  corridors a museum: an east–west corridor (28–42 m long, 2.8–3.8 m wide,
//            0.3 m walls 3 m tall) between rows of rooms (5–8 m deep,
//            5–9 m wide, one 1.2–1.6 m door each, 1–2 display cases 1 × 2 m,
//            2.6 m tall); in half the worlds the goal is at the end of a
//            side corridor branching north through the rooms. 2–4
//            pedestrians (none within 6 m of the start along x; fewer when
//            they do not fit 2.5 m apart along x: one encounter at a
//            time): crossing the corridor from a south
//            door to a north door, stepping out of a door 0.8–1.4 m into the
//            corridor and back, or (corridors ≥ 3.2 m wide) patrolling 3–5 m
//            along a corridor wall, 0.4 m from it.
//  corner    an L corridor: leg 1 along +x (12–18 m to the inner corner,
//            2.5–4 m wide), then a left turn by α = 60–120° into leg 2
//            (2.5–4 m wide, 13–22 m long, goal 1.5 m before its end); walls
//            3 m tall. The walls are made of boxes by rasterising: the free
//            space is the union of the two (clipped) leg strips, and every
//            0.25 m grid square within 0.5 m of it that does not intersect it
//            (exact separating-axis test) is wall; squares are merged into
//            boxes row by row. So no wall reaches into the corridor, and the
//            inner corner — the occluding edge — is exact up to the 0.25 m
//            grid on the wall side only. One pedestrian walks from 5–11 m
//            deep in leg 2 toward the corner (mode once), triggered 0.5–4 m
//            before the UAV reaches the corner's x; in 40 % of the worlds a
//            second one crosses leg 2 further on (pingpong).
//  forest    trees (cylinders, radius 0.2–0.4 m, 5 m tall) at 6–15 per
//            100 m² over a 25–40 m × 10–16 m strip, ≥ 1.3 m free between
//            trunks, ≥ 1.8 m from start and goal; 2–5 pedestrians cross the
//            flight line (pingpong, start 1 m inside the strip's edge, ending
//            up to 3 m further along x), each with a trunk 1 m before its
//            start on the UAV's side that hides it, the crossing lines kept
//            clear of trees.
// Scenario.name is "<family>_<index>" (index zero-padded to 3 digits, e.g.
// "corner_017"), Scenario.source "family:<family>/<index>/<seed>".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/sim/scenario.hpp"

namespace spot::sim {

// street, corridors, corner, forest.
const std::vector<std::string>& family_names();

// World `world_index` (≥ 0) of `family` drawn from `world_seed`. Throws
// spot::InvalidArgument naming `key` for an unknown family or a negative
// index ("--family: unknown family 'x' (expected street, corridors, corner,
// forest)").
Scenario generate_world(const std::string& family, int world_index, std::uint64_t world_seed,
                        const std::string& key = "--family");

// The §4.1 YAML of a scenario (all fields, incl. triggers, start_delay and
// randomize), numbers in the shortest form that reads back to the same
// double, so parse_scenario(scenario_to_yaml(s), s.source) == s field by
// field.
std::string scenario_to_yaml(const Scenario& s);

}  // namespace spot::sim
