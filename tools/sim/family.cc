// Generated scenario families (tools/sim/family.hpp): the four generators,
// the feasibility check and the YAML writer.
#include "tools/sim/family.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <queue>
#include <sstream>

#include "spot/error.hpp"
#include "tools/sim/rng.hpp"

namespace spot::sim {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kUavRadius = 0.25;
constexpr double kPedRadius = 0.3;

// Streams, not operator+ chains: GCC 12 at -O3 warns (-Wrestrict, a false
// positive) on std::string concatenations.
template <typename... T>
std::string cat(const T&... parts) {
  std::ostringstream out;
  (out << ... << parts);
  return out.str();
}

// To the nearest multiple of 1 / per_unit: k / per_unit is the double
// nearest to the decimal, so the YAML shows "15.011", not 15.011000000000001.
double round_to(double v, double per_unit) {
  return std::round(v * per_unit) / per_unit + 0.0;
}  // + 0.0: no -0
double mm(double v) { return round_to(v, 1000.0); }

// Integer in [lo, hi].
int uniform_int(Rng& rng, int lo, int hi) {
  return lo + static_cast<int>(rng.next() % static_cast<std::uint64_t>(hi - lo + 1));
}

bool chance(Rng& rng, double p) { return rng.uniform() < p; }

void add_box(Scenario& s, double x0, double y0, double x1, double y1, double h) {
  StaticBox b;
  b.min = {x0, y0, 0.0};
  b.max = {x1, y1, h};
  s.boxes.push_back(b);
}

DynamicSpec pedestrian(std::vector<Vector2d> path, double speed, PathMode mode) {
  DynamicSpec d;
  d.path = std::move(path);
  d.speed = speed;
  d.mode = mode;
  return d;
}

double box_distance(const StaticBox& b, const Vector2d& p) {
  const double dx = std::max({b.min.x() - p.x(), 0.0, p.x() - b.max.x()});
  const double dy = std::max({b.min.y() - p.y(), 0.0, p.y() - b.max.y()});
  return std::hypot(dx, dy);
}

double static_distance(const Scenario& s, const Vector2d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (const StaticBox& b : s.boxes) d = std::min(d, box_distance(b, p));
  for (const StaticCylinder& c : s.cylinders)
    d = std::min(d, std::max(0.0, (p - c.center).norm() - c.radius));
  return d;
}

// Every point of the polyline (sampled every 5 cm) clear of the static
// footprints by `clearance`.
bool path_clear(const Scenario& s, const std::vector<Vector2d>& path, double clearance) {
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / 0.05)));
    for (int k = 0; k <= n; ++k) {
      const Vector2d p = path[i] + (path[i + 1] - path[i]) * (static_cast<double>(k) / n);
      if (static_distance(s, p) < clearance) return false;
    }
  }
  return true;
}

// ---------------------------------------------------------------------------
// Rounding and the feasibility check.

void round_scenario(Scenario& s) {
  for (double& b : s.bounds) b = mm(b);
  for (int a = 0; a < 3; ++a) {
    s.start[a] = mm(s.start[a]);
    s.goal[a] = mm(s.goal[a]);
  }
  for (StaticBox& b : s.boxes)
    for (int a = 0; a < 3; ++a) {
      b.min[a] = mm(b.min[a]);
      b.max[a] = mm(b.max[a]);
    }
  for (StaticCylinder& c : s.cylinders) {
    c.center = {mm(c.center.x()), mm(c.center.y())};
    c.radius = mm(c.radius);
    c.height = mm(c.height);
  }
  for (DynamicSpec& d : s.dynamics) {
    for (Vector2d& p : d.path) p = {mm(p.x()), mm(p.y())};
    d.speed = round_to(d.speed, 100.0);
    d.start_delay = round_to(d.start_delay, 100.0);
    if (d.trigger_uav_x_greater) d.trigger_uav_x_greater = mm(*d.trigger_uav_x_greater);
    if (d.trigger_uav_x_less) d.trigger_uav_x_less = mm(*d.trigger_uav_x_less);
    if (d.trigger_uav_y_greater) d.trigger_uav_y_greater = mm(*d.trigger_uav_y_greater);
    if (d.trigger_uav_y_less) d.trigger_uav_y_less = mm(*d.trigger_uav_y_less);
  }
}

// Length of the shortest 8-connected path from start to goal on a 0.1 m grid
// of the footprints inflated by `inflate` (and the bounds shrunk by it);
// negative when the goal is unreachable.
double grid_path_length(const Scenario& s, double inflate) {
  constexpr double res = 0.1;
  const double x0 = s.bounds[0], y0 = s.bounds[1];
  const int nx = static_cast<int>(std::floor((s.bounds[2] - x0) / res));
  const int ny = static_cast<int>(std::floor((s.bounds[3] - y0) / res));
  if (nx < 2 || ny < 2) return -1.0;
  std::vector<unsigned char> blocked(static_cast<std::size_t>(nx) * ny, 0);
  const auto centre = [&](int i, int j) {
    return Vector2d(x0 + (i + 0.5) * res, y0 + (j + 0.5) * res);
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Vector2d c = centre(i, j);
      if (c.x() < s.bounds[0] + inflate || c.x() > s.bounds[2] - inflate ||
          c.y() < s.bounds[1] + inflate || c.y() > s.bounds[3] - inflate)
        blocked[static_cast<std::size_t>(j) * nx + i] = 1;
    }
  const auto mark = [&](double bx0, double by0, double bx1, double by1, auto&& dist) {
    const int i0 = std::max(0, static_cast<int>(std::floor((bx0 - inflate - x0) / res)));
    const int j0 = std::max(0, static_cast<int>(std::floor((by0 - inflate - y0) / res)));
    const int i1 = std::min(nx - 1, static_cast<int>(std::floor((bx1 + inflate - x0) / res)));
    const int j1 = std::min(ny - 1, static_cast<int>(std::floor((by1 + inflate - y0) / res)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        if (dist(centre(i, j)) < inflate) blocked[static_cast<std::size_t>(j) * nx + i] = 1;
  };
  for (const StaticBox& b : s.boxes)
    mark(b.min.x(), b.min.y(), b.max.x(), b.max.y(),
         [&](const Vector2d& p) { return box_distance(b, p); });
  for (const StaticCylinder& c : s.cylinders)
    mark(c.center.x() - c.radius, c.center.y() - c.radius, c.center.x() + c.radius,
         c.center.y() + c.radius,
         [&](const Vector2d& p) { return (p - c.center).norm() - c.radius; });
  const auto cell = [&](const Vector3d& p, int& i, int& j) {
    i = std::clamp(static_cast<int>(std::floor((p.x() - x0) / res)), 0, nx - 1);
    j = std::clamp(static_cast<int>(std::floor((p.y() - y0) / res)), 0, ny - 1);
  };
  int si, sj, gi, gj;
  cell(s.start, si, sj);
  cell(s.goal, gi, gj);
  const std::size_t start = static_cast<std::size_t>(sj) * nx + si,
                    goal = static_cast<std::size_t>(gj) * nx + gi;
  if (blocked[start] || blocked[goal]) return -1.0;
  std::vector<double> dist(blocked.size(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  dist[start] = 0.0;
  open.push({0.0, start});
  while (!open.empty()) {
    const auto [d, c] = open.top();
    open.pop();
    if (d > dist[c]) continue;
    if (c == goal) return d;
    const int i = static_cast<int>(c % nx), j = static_cast<int>(c / nx);
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        if (di == 0 && dj == 0) continue;
        const int a = i + di, b = j + dj;
        if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
        const std::size_t n = static_cast<std::size_t>(b) * nx + a;
        if (blocked[n]) continue;
        // No corner cutting past a blocked cell.
        if (di != 0 && dj != 0 &&
            (blocked[static_cast<std::size_t>(j) * nx + a] ||
             blocked[static_cast<std::size_t>(b) * nx + i]))
          continue;
        const double nd = d + res * ((di != 0 && dj != 0) ? std::numbers::sqrt2 : 1.0);
        if (nd < dist[n]) {
          dist[n] = nd;
          open.push({nd, n});
        }
      }
  }
  return -1.0;
}

bool same_scenario(const Scenario& a, const Scenario& b);

// The feasibility rule of family.hpp; on success sets the time limit.
bool finish_world(Scenario& s) {
  round_scenario(s);
  for (const DynamicSpec& d : s.dynamics) {
    if ((d.path.front() - s.start.head<2>()).norm() < 1.5) return false;
    for (std::size_t k = 0; k < d.path.size(); ++k) {
      if (d.path[k].x() < s.bounds[0] || d.path[k].x() > s.bounds[2] ||
          d.path[k].y() < s.bounds[1] || d.path[k].y() > s.bounds[3])
        return false;
      if (k > 0 && (d.path[k] - d.path[k - 1]).norm() < 0.05) return false;
    }
    if (!path_clear(s, d.path, d.radius)) return false;
  }
  const double length = grid_path_length(s, kUavRadius + 0.05);
  if (length < 22.0 || length > 50.0) return false;
  s.time_limit = std::round(12.0 + length);
  try {
    const Scenario back = parse_scenario(scenario_to_yaml(s), s.source, kUavRadius);
    if (!same_scenario(back, s)) return false;
  } catch (const InvalidArgument&) {
    return false;
  }
  return true;
}

bool same_spec(const DynamicSpec& a, const DynamicSpec& b) {
  return a.radius == b.radius && a.height == b.height && a.path == b.path && a.speed == b.speed &&
         a.mode == b.mode && a.trigger_uav_x_greater == b.trigger_uav_x_greater &&
         a.trigger_uav_x_less == b.trigger_uav_x_less &&
         a.trigger_uav_y_greater == b.trigger_uav_y_greater &&
         a.trigger_uav_y_less == b.trigger_uav_y_less && a.start_delay == b.start_delay;
}

bool same_scenario(const Scenario& a, const Scenario& b) {
  if (a.name != b.name || a.bounds != b.bounds || a.start != b.start || a.goal != b.goal ||
      a.time_limit != b.time_limit || a.boxes.size() != b.boxes.size() ||
      a.cylinders.size() != b.cylinders.size() || a.dynamics.size() != b.dynamics.size() ||
      a.randomize.speed_jitter != b.randomize.speed_jitter ||
      a.randomize.phase_jitter != b.randomize.phase_jitter ||
      a.randomize.seed_offset != b.randomize.seed_offset)
    return false;
  for (std::size_t i = 0; i < a.boxes.size(); ++i)
    if (a.boxes[i].min != b.boxes[i].min || a.boxes[i].max != b.boxes[i].max) return false;
  for (std::size_t i = 0; i < a.cylinders.size(); ++i)
    if (a.cylinders[i].center != b.cylinders[i].center ||
        a.cylinders[i].radius != b.cylinders[i].radius ||
        a.cylinders[i].height != b.cylinders[i].height)
      return false;
  for (std::size_t i = 0; i < a.dynamics.size(); ++i)
    if (!same_spec(a.dynamics[i], b.dynamics[i])) return false;
  return true;
}

// ---------------------------------------------------------------------------
// street

void generate_street(Scenario& s, Rng& rng) {
  const double length = rng.uniform(30.0, 50.0);
  const double width = rng.uniform(6.0, 10.0);
  const double half = width / 2.0, depth = 4.5, height = 12.0;
  const double xe = length;  // the street runs x in [-3, xe]
  s.bounds = {-3.0, -half - depth - 0.5, xe, half + depth + 0.5};
  s.start = {0.0, 0.0, 1.2};
  s.goal = {xe - 5.0, 0.0, 1.2};
  struct Interval {
    double x0, x1;
  };
  // Alleys per side (index 0 south, 1 north).
  std::vector<Interval> alleys[2];
  for (int side = 0; side < 2; ++side) {
    const int n = uniform_int(rng, 1, 2);
    for (int tries = 0; tries < 40 && static_cast<int>(alleys[side].size()) < n; ++tries) {
      const double w = rng.uniform(2.0, 3.0);
      const double x = rng.uniform(6.0, xe - 10.0);
      bool ok = true;
      for (const Interval& a : alleys[side])
        if (x < a.x1 + 4.0 && x + w > a.x0 - 4.0) ok = false;
      if (ok) alleys[side].push_back({x, x + w});
    }
    std::sort(alleys[side].begin(), alleys[side].end(),
              [](const Interval& a, const Interval& b) { return a.x0 < b.x0; });
    // Building fronts between the alleys.
    const double y0 = side == 0 ? -half - depth : half, y1 = side == 0 ? -half : half + depth;
    double x = -3.0;
    for (const Interval& a : alleys[side]) {
      add_box(s, x, y0, a.x0, y1, height);
      x = a.x1;
    }
    add_box(s, x, y0, xe, y1, height);
  }
  // Parked vehicles along the kerbs, clear of the alley mouths; in narrow
  // streets the kerbs alternate (no overlap in x across the street).
  const bool stagger = width < 7.0;
  std::vector<Interval> vehicles[2];
  std::vector<StaticBox> vehicle_boxes[2];
  for (int side = 0; side < 2; ++side) {
    double x = rng.uniform(1.5, 4.0);
    while (true) {
      const double len = rng.uniform(4.0, 5.5), w = rng.uniform(1.8, 2.0),
                   h = rng.uniform(2.2, 2.8);
      if (x + len > xe - 2.0) break;
      bool ok = true;
      for (const Interval& a : alleys[side])
        if (x < a.x1 + 0.5 && x + len > a.x0 - 0.5) ok = false;
      if (stagger && side == 1)
        for (const Interval& v : vehicles[0])
          if (x < v.x1 + 0.5 && x + len > v.x0 - 0.5) ok = false;
      if (ok) {
        const double y0 = side == 0 ? -half + 0.1 : half - 0.1 - w,
                     y1 = side == 0 ? -half + 0.1 + w : half - 0.1;
        add_box(s, x, y0, x + len, y1, h);
        vehicles[side].push_back({x, x + len});
        vehicle_boxes[side].push_back(s.boxes.back());
        x += len + rng.uniform(1.0, 7.0);
      } else {
        x += rng.uniform(0.5, 2.0);
      }
    }
  }
  const double kerb = half - 0.7;  // pedestrians' y at a kerb
  const int count = uniform_int(rng, 2, 4);
  for (int p = 0, tries = 0; p < count && tries < 60; ++tries) {
    const double speed = rng.uniform(0.8, 1.6);
    const double kind = rng.uniform();
    DynamicSpec d;
    double cross_x = 0.0;
    if (kind < 0.45) {  // stepping out from behind a vehicle
      const int side = uniform_int(rng, 0, 1);
      if (vehicles[side].empty()) continue;
      const Interval& v = vehicles[side][rng.next() % vehicles[side].size()];
      cross_x = v.x1 + rng.uniform(0.5, 1.0);
      const double y = side == 0 ? -kerb : kerb;
      d = pedestrian({{cross_x, y}, {cross_x + rng.uniform(-1.0, 1.0), -y}}, speed,
                     PathMode::pingpong);
    } else if (kind < 0.8) {  // out of an alley across the street
      const int side = uniform_int(rng, 0, 1);
      if (alleys[side].empty()) continue;
      const Interval& a = alleys[side][rng.next() % alleys[side].size()];
      cross_x = (a.x0 + a.x1) / 2.0;
      const double y = side == 0 ? -half - depth + 0.8 : half + depth - 0.8;
      d = pedestrian({{cross_x, y}, {cross_x + rng.uniform(-1.0, 1.0), side == 0 ? kerb : -kerb}},
                     speed, PathMode::pingpong);
    } else {  // patrolling diagonally across the lane
      cross_x = rng.uniform(8.0, xe - 10.0);
      const double y = chance(rng, 0.5) ? kerb : -kerb, dx = rng.uniform(3.0, 5.0);
      d = pedestrian({{cross_x, y}, {cross_x + dx, -y}, {cross_x + 2.0 * dx, y}}, speed,
                     PathMode::pingpong);
    }
    if (cross_x > s.goal.x() - 1.5) continue;  // not beyond the goal
    d.trigger_uav_x_greater = std::max(0.5, cross_x - rng.uniform(4.0, 8.0));
    d.start_delay = rng.uniform() < 0.3 ? rng.uniform(0.0, 1.0) : 0.0;
    if (!path_clear(s, d.path, d.radius + 0.05)) continue;
    s.dynamics.push_back(d);
    ++p;
  }
  s.randomize = {0.2, 1.0, 12000};
}

// ---------------------------------------------------------------------------
// corridors

void generate_corridors(Scenario& s, Rng& rng) {
  const double lx = rng.uniform(28.0, 42.0), wc = rng.uniform(2.8, 3.8), t = 0.3, h = 3.0;
  const double depth = rng.uniform(5.0, 8.0);
  const double hc = wc / 2.0;
  const bool side_corridor = chance(rng, 0.5);
  const double ws = rng.uniform(2.8, 3.8);
  const double xs = side_corridor ? rng.uniform(0.55 * lx, lx - ws - 3.0) : 0.0;
  const double ytop = hc + t + depth;  // inside of the north outer wall
  s.bounds = {-1.0, -ytop - t - 1.0, lx + 1.0, ytop + t + 1.0};
  s.start = {1.2, 0.0, 1.2};
  s.goal = side_corridor ? Vector3d(xs + ws / 2.0, ytop - 1.2, 1.2) : Vector3d(lx - 1.5, 0.0, 1.2);
  // Outer walls.
  add_box(s, -t, -ytop - t, lx + t, -ytop, h);
  add_box(s, -t, ytop, lx + t, ytop + t, h);
  add_box(s, -t, -ytop, 0.0, ytop, h);
  add_box(s, lx, -ytop, lx + t, ytop, h);
  struct Door {
    double x0, x1;  // opening in the corridor wall
    double room_y;  // a point inside the room, on the door's centre line
  };
  std::vector<Door> doors[2];  // 0 south, 1 north
  for (int side = 0; side < 2; ++side) {
    // Row segments (between the outer walls, around the side corridor).
    std::vector<std::pair<double, double>> rows;
    if (side == 1 && side_corridor) {
      rows = {{0.0, xs - t}, {xs + ws + t, lx}};
      add_box(s, xs - t, hc + t, xs, ytop, h);
      add_box(s, xs + ws, hc + t, xs + ws + t, ytop, h);
    } else {
      rows = {{0.0, lx}};
    }
    const double wy0 = side == 0 ? -hc - t : hc, wy1 = side == 0 ? -hc : hc + t;
    const double ry0 = side == 0 ? -ytop : hc + t, ry1 = side == 0 ? -hc - t : ytop;
    std::vector<std::pair<double, double>> openings;  // in the corridor wall
    if (side == 1 && side_corridor) openings.push_back({xs, xs + ws});
    for (const auto& [a, b] : rows) {
      // Rooms [r0, r1] of 5–9 m, partitions at r1 (0.3 m thick).
      double r0 = a;
      while (r0 < b - 0.5) {
        double r1 = r0 + rng.uniform(5.0, 9.0);
        if (r1 > b - 5.0) r1 = b;
        const double inner1 = r1 < b ? r1 : b;
        if (inner1 - r0 >= 3.0) {
          const double dw = rng.uniform(1.2, 1.6);
          const double dx = rng.uniform(r0 + 0.8, inner1 - 0.8 - dw);
          openings.push_back({dx, dx + dw});
          const double room_y =
              side == 0 ? ry1 - rng.uniform(1.2, 2.0) : ry0 + rng.uniform(1.2, 2.0);
          doors[side].push_back({dx, dx + dw, room_y});
          // Display cases, clear of the door and the walls.
          const int cases = uniform_int(rng, 1, 2);
          for (int c = 0, tries = 0; c < cases && tries < 30; ++tries) {
            const bool along = chance(rng, 0.5);
            const double sx = along ? 2.0 : 1.0, sy = along ? 1.0 : 2.0;
            if (inner1 - r0 < sx + 1.4 || ry1 - ry0 < sy + 1.4) break;
            const double cx = rng.uniform(r0 + 0.7, inner1 - 0.7 - sx),
                         cy = rng.uniform(ry0 + 0.7, ry1 - 0.7 - sy);
            const Vector2d door_c((dx + dx + dw) / 2.0, side == 0 ? ry1 : ry0);
            StaticBox box;
            box.min = {cx, cy, 0.0};
            box.max = {cx + sx, cy + sy, 2.6};
            if (box_distance(box, door_c) < 2.2 || box_distance(box, {door_c.x(), room_y}) < 1.0)
              continue;
            s.boxes.push_back(box);
            ++c;
          }
        }
        if (r1 < b) add_box(s, r1, ry0, r1 + t, ry1, h);
        r0 = r1 + t;
      }
    }
    std::sort(openings.begin(), openings.end());
    double x = 0.0;
    for (const auto& [o0, o1] : openings) {
      if (o0 > x) add_box(s, x, wy0, o0, wy1, h);
      x = o1;
    }
    if (x < lx) add_box(s, x, wy0, lx, wy1, h);
  }
  const double corridor_y = hc - 0.8;  // a door point's y inside the corridor
  const int count = uniform_int(rng, 2, 4);
  const double xmax_way = side_corridor ? xs : lx;
  for (int p = 0, tries = 0; p < count && tries < 60; ++tries) {
    const double speed = rng.uniform(0.8, 1.6);
    const double kind = rng.uniform();
    DynamicSpec d;
    double cross_x = 0.0;
    if (kind < 0.5) {  // south door → north door across the corridor
      if (doors[0].empty() || doors[1].empty()) continue;
      const Door& a = doors[0][rng.next() % doors[0].size()];
      const double ax = (a.x0 + a.x1) / 2.0;
      const Door* best = nullptr;
      for (const Door& b : doors[1])
        if (best == nullptr ||
            std::abs((b.x0 + b.x1) / 2.0 - ax) < std::abs((best->x0 + best->x1) / 2.0 - ax))
          best = &b;
      const double bx = (best->x0 + best->x1) / 2.0;
      if (std::abs(bx - ax) > 6.0) continue;
      std::vector<Vector2d> path = {{ax, a.room_y}, {ax, -corridor_y}};
      if (std::abs(bx - ax) > 0.3) path.push_back({bx, corridor_y});
      path.push_back({bx, best->room_y});
      if (std::abs(bx - ax) <= 0.3) path[path.size() - 1].x() = ax;
      d = pedestrian(path, speed, PathMode::pingpong);
      cross_x = std::min(ax, bx);
      if (d.path.size() == 3) d.path = {d.path[0], d.path[2]};
    } else if (kind < 0.8) {  // out of a door 0.8–1.4 m into the corridor and back
      const int side = uniform_int(rng, 0, 1);
      if (doors[side].empty()) continue;
      const Door& a = doors[side][rng.next() % doors[side].size()];
      cross_x = (a.x0 + a.x1) / 2.0;
      const double out = rng.uniform(0.8, 1.4);
      d = pedestrian({{cross_x, a.room_y}, {cross_x, side == 0 ? -hc + out : hc - out}}, speed,
                     PathMode::pingpong);
    } else {  // patrolling 3–5 m along a wall of a corridor at least 3.2 m wide
      if (wc < 3.2) continue;
      const double y = chance(rng, 0.5) ? hc - 0.4 : -hc + 0.4;
      cross_x = rng.uniform(6.0, std::max(7.0, xmax_way - 6.0));
      d = pedestrian({{cross_x, y}, {cross_x + rng.uniform(3.0, 5.0), y}}, speed,
                     PathMode::pingpong);
    }
    if (cross_x > (side_corridor ? xs + ws : s.goal.x() - 1.5)) continue;  // not beyond the way
    // One encounter at a time: each pedestrian's x range 2.5 m from the others'.
    double lo = d.path[0].x(), hi = lo;
    for (const Vector2d& w : d.path) {
      lo = std::min(lo, w.x());
      hi = std::max(hi, w.x());
    }
    if (lo < s.start.x() + 6.0) continue;  // no ambush at take-off
    bool apart = true;
    for (const DynamicSpec& o : s.dynamics)
      for (const Vector2d& w : o.path) apart = apart && (w.x() < lo - 2.5 || w.x() > hi + 2.5);
    if (!apart) continue;
    d.trigger_uav_x_greater = std::max(0.5, cross_x - rng.uniform(4.0, 7.0));
    if (!path_clear(s, d.path, d.radius + 0.05)) continue;
    s.dynamics.push_back(d);
    ++p;
  }
  s.randomize = {0.2, 1.0, 13000};
}

// ---------------------------------------------------------------------------
// corner

// Clips a convex polygon by n·p <= c (Sutherland–Hodgman).
std::vector<Vector2d> clip(const std::vector<Vector2d>& poly, const Vector2d& n, double c) {
  std::vector<Vector2d> out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vector2d& a = poly[i];
    const Vector2d& b = poly[(i + 1) % poly.size()];
    const double da = n.dot(a) - c, db = n.dot(b) - c;
    if (da <= 0) out.push_back(a);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  return out;
}

// Separating-axis test: does the open square (lo, hi) meet the polygon's
// interior? Touching along an edge does not count.
bool intersects(const std::vector<Vector2d>& poly, const Vector2d& lo, const Vector2d& hi) {
  if (poly.size() < 3) return false;
  const Vector2d sq[4] = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  const auto separated = [&](const Vector2d& axis) {
    double a0 = std::numeric_limits<double>::infinity(), a1 = -a0, b0 = a0, b1 = -a0;
    for (const Vector2d& p : poly) {
      a0 = std::min(a0, axis.dot(p));
      a1 = std::max(a1, axis.dot(p));
    }
    for (const Vector2d& p : sq) {
      b0 = std::min(b0, axis.dot(p));
      b1 = std::max(b1, axis.dot(p));
    }
    const double eps = 1e-9;
    return a1 <= b0 + eps || b1 <= a0 + eps;
  };
  if (separated({1, 0}) || separated({0, 1})) return false;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vector2d e = poly[(i + 1) % poly.size()] - poly[i];
    if (separated(Vector2d(-e.y(), e.x()).normalized())) return false;
  }
  return true;
}

void generate_corner(Scenario& s, Rng& rng) {
  const double w1 = rng.uniform(2.5, 4.0), w2 = rng.uniform(2.5, 4.0);
  const double alpha = rng.uniform(60.0, 120.0) * std::numbers::pi / 180.0;
  const double cx = rng.uniform(12.0, 18.0), l2 = rng.uniform(13.0, 22.0);
  const double x0 = -1.5;
  const Vector2d c(cx, w1 / 2.0);                       // inner corner
  const Vector2d d2(std::cos(alpha), std::sin(alpha));  // leg 2 direction
  const Vector2d n2(d2.y(), -d2.x());                   // into leg 2 from its inner wall
  // Leg 1: x >= x0, |y| <= w1/2, u = (p - c)·n2 <= w2.
  // Leg 2: 0 <= u <= w2, s = (p - c)·d2 <= l2, y >= -w1/2.
  const double big = 200.0;
  const std::vector<Vector2d> box = {{-big, -big}, {big, -big}, {big, big}, {-big, big}};
  std::vector<Vector2d> leg1 = box;
  leg1 = clip(leg1, {-1, 0}, -x0);
  leg1 = clip(leg1, {0, 1}, w1 / 2.0);
  leg1 = clip(leg1, {0, -1}, w1 / 2.0);
  leg1 = clip(leg1, n2, n2.dot(c) + w2);
  std::vector<Vector2d> leg2 = box;
  leg2 = clip(leg2, n2, n2.dot(c) + w2);
  leg2 = clip(leg2, -n2, -n2.dot(c));
  leg2 = clip(leg2, d2, d2.dot(c) + l2);
  leg2 = clip(leg2, {0, -1}, w1 / 2.0);
  const std::vector<Vector2d>* legs[2] = {&leg1, &leg2};
  double bx0 = 1e9, by0 = 1e9, bx1 = -1e9, by1 = -1e9;
  for (const auto* leg : legs)
    for (const Vector2d& p : *leg) {
      bx0 = std::min(bx0, p.x());
      by0 = std::min(by0, p.y());
      bx1 = std::max(bx1, p.x());
      by1 = std::max(by1, p.y());
    }
  // Wall squares on a 0.25 m grid, merged row by row.
  const double g = 0.25, band = 0.5;
  const double gx0 = std::floor((bx0 - band - g) / g) * g,
               gy0 = std::floor((by0 - band - g) / g) * g;
  const int nx = static_cast<int>(std::ceil((bx1 + band + g - gx0) / g));
  const int ny = static_cast<int>(std::ceil((by1 + band + g - gy0) / g));
  // Runs of wall squares per row; a run continued with the same extent in
  // the next row grows the same box.
  struct Open {
    int i0, i1, j0;
  };
  std::vector<Open> open;
  const auto emit = [&](const Open& o, int j1) {
    add_box(s, gx0 + o.i0 * g, gy0 + o.j0 * g, gx0 + o.i1 * g, gy0 + j1 * g, 3.0);
  };
  for (int j = 0; j <= ny; ++j) {
    std::vector<std::pair<int, int>> runs;
    int run = -1;
    for (int i = 0; j < ny && i <= nx; ++i) {
      bool wall = false;
      if (i < nx) {
        const Vector2d lo(gx0 + i * g, gy0 + j * g), hi(lo.x() + g, lo.y() + g);
        const Vector2d blo(lo.x() - band, lo.y() - band), bhi(hi.x() + band, hi.y() + band);
        const bool free = intersects(leg1, lo, hi) || intersects(leg2, lo, hi);
        const bool near = intersects(leg1, blo, bhi) || intersects(leg2, blo, bhi);
        wall = !free && near;
      }
      if (wall && run < 0) run = i;
      if (!wall && run >= 0) {
        runs.push_back({run, i});
        run = -1;
      }
    }
    std::vector<Open> next;
    for (const Open& o : open) {
      const bool continued =
          std::find(runs.begin(), runs.end(), std::make_pair(o.i0, o.i1)) != runs.end();
      if (continued) {
        next.push_back(o);
      } else {
        emit(o, j);
      }
    }
    for (const auto& r : runs) {
      bool known = false;
      for (const Open& o : open) known = known || (o.i0 == r.first && o.i1 == r.second);
      if (!known) next.push_back({r.first, r.second, j});
    }
    open = std::move(next);
  }
  s.bounds = {gx0 - 0.5, gy0 - 0.5, gx0 + nx * g + 0.5, gy0 + ny * g + 0.5};
  s.start = {0.0, 0.0, 1.2};
  const Vector2d goal = c + d2 * (l2 - 1.5) + n2 * (w2 / 2.0);
  s.goal = {goal.x(), goal.y(), 1.2};
  // The pedestrian deep in leg 2 walking toward the corner.
  {
    const double depth = rng.uniform(5.0, std::min(11.0, l2 - 2.0));
    const double u0 = rng.uniform(0.6, w2 - 0.6), u1 = rng.uniform(0.6, w2 - 0.6);
    const Vector2d a = c + d2 * depth + n2 * u0;
    const Vector2d b = c + d2 * rng.uniform(0.5, 1.5) + n2 * u1;
    DynamicSpec d = pedestrian({a, b}, rng.uniform(0.8, 1.6), PathMode::once);
    d.trigger_uav_x_greater = cx - rng.uniform(0.5, 4.0);
    d.start_delay = chance(rng, 0.3) ? rng.uniform(0.0, 1.0) : 0.0;
    s.dynamics.push_back(d);
  }
  if (chance(rng, 0.4)) {  // a second one crossing leg 2 further on
    const double at = rng.uniform(std::min(6.0, l2 - 3.0), l2 - 3.0);
    const bool from_inner = chance(rng, 0.5);
    const Vector2d a = c + d2 * at + n2 * (from_inner ? 0.5 : w2 - 0.5);
    const Vector2d b = c + d2 * (at + rng.uniform(-1.0, 1.0)) + n2 * (from_inner ? w2 - 0.5 : 0.5);
    DynamicSpec d = pedestrian({a, b}, rng.uniform(0.8, 1.6), PathMode::pingpong);
    d.trigger_uav_x_greater = cx - rng.uniform(0.0, 2.0);
    s.dynamics.push_back(d);
  }
  s.randomize = {0.2, 1.0, 11000};
}

// ---------------------------------------------------------------------------
// forest

void generate_forest(Scenario& s, Rng& rng) {
  const double lf = rng.uniform(25.0, 40.0), hw = rng.uniform(5.0, 8.0);
  const double density = rng.uniform(6.0, 15.0);  // trees per 100 m²
  s.bounds = {-2.0, -hw - 2.0, lf + 2.0, hw + 2.0};
  s.start = {0.0, 0.0, 1.2};
  s.goal = {lf, 0.0, 1.2};
  // Crossing pedestrians at x spread along the flight, alternately sides,
  // each with the trunk that hides it; redrawn until no crossing passes
  // within 0.8 m of another's trunk.
  const int count = uniform_int(rng, 2, 5);
  struct Crossing {
    Vector2d a, b;
  };
  const auto segment_distance = [](const Vector2d& p, const Vector2d& a, const Vector2d& b) {
    const Vector2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (p - (a + ab * t)).norm();
  };
  std::vector<Crossing> crossings;
  std::vector<StaticCylinder> hiders;
  const double span = (lf - 6.0) / count;
  for (int tries = 0; tries < 20; ++tries) {
    crossings.clear();
    hiders.clear();
    for (int k = 0; k < count; ++k) {
      const double x = 4.0 + span * (k + rng.uniform(0.3, 0.7));
      const double y = (chance(rng, 0.5) ? 1.0 : -1.0) * (hw - 1.0);
      crossings.push_back({{x, y}, {x + rng.uniform(0.0, 3.0), -y}});
      StaticCylinder hider;
      hider.center = {x - 1.0, y > 0 ? y - 1.0 : y + 1.0};
      hider.radius = 0.4;
      hider.height = 5.0;
      hiders.push_back(hider);
    }
    bool ok = true;
    for (const Crossing& c : crossings)
      for (const StaticCylinder& h : hiders)
        if (segment_distance(h.center, c.a, c.b) < h.radius + kPedRadius + 0.1) ok = false;
    if (ok) break;
  }
  for (std::size_t k = 0; k < crossings.size(); ++k) {
    DynamicSpec d =
        pedestrian({crossings[k].a, crossings[k].b}, rng.uniform(0.8, 1.6), PathMode::pingpong);
    d.trigger_uav_x_greater = std::max(0.5, crossings[k].a.x() - rng.uniform(5.0, 10.0));
    s.dynamics.push_back(d);
    s.cylinders.push_back(hiders[k]);
  }
  const int trees = static_cast<int>(std::round(density / 100.0 * (lf - 3.0) * (2.0 * hw + 1.2)));
  for (int k = 0, tries = 0; k < trees && tries < 40 * trees; ++tries) {
    StaticCylinder c;
    c.center = {rng.uniform(1.5, lf - 1.5), rng.uniform(-hw - 0.6, hw + 0.6)};
    c.radius = rng.uniform(0.2, 0.4);
    c.height = 5.0;
    if ((c.center - s.start.head<2>()).norm() < 1.8 + c.radius ||
        (c.center - s.goal.head<2>()).norm() < 1.8 + c.radius)
      continue;
    bool ok = true;
    for (const StaticCylinder& o : s.cylinders)
      if ((o.center - c.center).norm() < o.radius + c.radius + 1.3) ok = false;
    for (const Crossing& x : crossings)
      if (segment_distance(c.center, x.a, x.b) < c.radius + kPedRadius + 0.3) ok = false;
    if (!ok) continue;
    s.cylinders.push_back(c);
    ++k;
  }
  s.randomize = {0.2, 1.0, 14000};
}

std::uint64_t family_id(const std::string& family) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a
  for (unsigned char ch : family) h = (h ^ ch) * 1099511628211ULL;
  return h;
}

std::string number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string point(const Vector2d& p) { return cat("[", number(p.x()), ", ", number(p.y()), "]"); }
std::string point(const Vector3d& p) {
  return cat("[", number(p.x()), ", ", number(p.y()), ", ", number(p.z()), "]");
}

}  // namespace

const std::vector<std::string>& family_names() {
  static const std::vector<std::string> names = {"street", "corridors", "corner", "forest"};
  return names;
}

Scenario generate_world(const std::string& family, int world_index, std::uint64_t world_seed,
                        const std::string& key) {
  const auto& names = family_names();
  if (std::find(names.begin(), names.end(), family) == names.end()) {
    std::ostringstream list;
    for (std::size_t i = 0; i < names.size(); ++i) list << (i ? ", " : "") << names[i];
    throw InvalidArgument(cat(key, ": unknown family '", family, "' (expected ", list.str(), ")"));
  }
  if (world_index < 0)
    throw InvalidArgument(cat(key, ": world index must be >= 0 (got ", world_index, ")"));
  char index[16];
  std::snprintf(index, sizeof index, "%03d", world_index);
  for (std::uint64_t attempt = 0; attempt < 64; ++attempt) {
    Rng rng(splitmix64_mix(splitmix64_mix(world_seed ^ family_id(family)) +
                           static_cast<std::uint64_t>(world_index)) +
            attempt * 0x632be59bd9b4e019ULL);
    Scenario s;
    s.name = cat(family, "_", index);
    s.source = cat("family:", family, "/", world_index, "/", world_seed);
    if (family == "street") {
      generate_street(s, rng);
    } else if (family == "corridors") {
      generate_corridors(s, rng);
    } else if (family == "corner") {
      generate_corner(s, rng);
    } else {
      generate_forest(s, rng);
    }
    if (!s.dynamics.empty() && finish_world(s)) return s;
  }
  throw InvalidArgument(cat(key, ": could not generate a feasible ", family, " world ", world_index,
                            " from seed ", world_seed));
}

std::string scenario_to_yaml(const Scenario& s) {
  std::ostringstream y;
  y << "# " << s.name << " — generated (" << s.source << ")\n";
  y << "name: " << s.name << "\n";
  y << "bounds: [" << number(s.bounds[0]) << ", " << number(s.bounds[1]) << ", "
    << number(s.bounds[2]) << ", " << number(s.bounds[3]) << "]\n";
  y << "start: " << point(s.start) << "\n";
  y << "goal: " << point(s.goal) << "\n";
  y << "time_limit: " << number(s.time_limit) << "\n";
  if (!s.boxes.empty() || !s.cylinders.empty()) {
    y << "static:\n";
    for (const StaticBox& b : s.boxes)
      y << "  - box: {min: " << point(b.min) << ", max: " << point(b.max) << "}\n";
    for (const StaticCylinder& c : s.cylinders)
      y << "  - cylinder: {center: " << point(c.center) << ", radius: " << number(c.radius)
        << ", height: " << number(c.height) << "}\n";
  }
  if (!s.dynamics.empty()) {
    y << "dynamic:\n";
    for (const DynamicSpec& d : s.dynamics) {
      y << "  - cylinder: {radius: " << number(d.radius) << ", height: " << number(d.height)
        << "}\n";
      y << "    path: [";
      for (std::size_t k = 0; k < d.path.size(); ++k) y << (k ? ", " : "") << point(d.path[k]);
      y << "]\n";
      y << "    speed: " << number(d.speed) << "\n";
      y << "    mode: " << to_string(d.mode) << "\n";
      // The file format holds one condition; several (set in code) cannot be written.
      const int conditions = (d.trigger_uav_x_greater ? 1 : 0) + (d.trigger_uav_x_less ? 1 : 0) +
                             (d.trigger_uav_y_greater ? 1 : 0) + (d.trigger_uav_y_less ? 1 : 0);
      if (conditions > 1)
        throw InvalidArgument(
            cat(s.name, ": a trigger with more than one condition cannot be written"));
      if (d.trigger_uav_x_greater)
        y << "    trigger: {uav_x_greater: " << number(*d.trigger_uav_x_greater) << "}\n";
      if (d.trigger_uav_x_less)
        y << "    trigger: {uav_x_less: " << number(*d.trigger_uav_x_less) << "}\n";
      if (d.trigger_uav_y_greater)
        y << "    trigger: {uav_y_greater: " << number(*d.trigger_uav_y_greater) << "}\n";
      if (d.trigger_uav_y_less)
        y << "    trigger: {uav_y_less: " << number(*d.trigger_uav_y_less) << "}\n";
      y << "    start_delay: " << number(d.start_delay) << "\n";
    }
  }
  y << "randomize: {speed_jitter: " << number(s.randomize.speed_jitter)
    << ", phase_jitter: " << number(s.randomize.phase_jitter)
    << ", seed_offset: " << s.randomize.seed_offset << "}\n";
  return y.str();
}

}  // namespace spot::sim
