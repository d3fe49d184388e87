// Guide path (include/spot/guide_path.hpp, docs/model.md P1–P4): A* with an
// octile heuristic on the inflated occupancy grid, nearest-free-cell snapping
// of blocked endpoints, goal clamping to the window, line-of-sight
// shortcutting, the local goal at the planning horizon, path validity checks.
#include "spot/guide_path.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include "spot/error.hpp"

namespace spot {
namespace {

constexpr float kSqrt2f = 1.41421356237309505f;
constexpr double kSqrt2 = 1.41421356237309505;
// Relative tolerance (in segment parameter t ∈ [0, 1]) under which a segment
// is taken to pass through a cell corner: both side cells are then checked.
// Conservative: a segment that grazes a corner within rounding is treated as
// touching both side cells.
constexpr double kCornerTolerance = 1e-9;

void check_grid(ConstGridView grid, const char* owner) {
  grid.geometry().validate();
  if (grid.empty()) {
    throw InvalidArgument(std::string(owner) + ".inflated: grid must not be empty (got " +
                          std::to_string(grid.nx()) + "x" + std::to_string(grid.ny()) + ")");
  }
  if (grid.data() == nullptr) {
    throw InvalidArgument(std::string(owner) + ".inflated: data must not be null");
  }
  if (grid.stride() < grid.nx()) {
    throw InvalidArgument(std::string(owner) + ".inflated: stride must be >= nx (got " +
                          std::to_string(grid.stride()) + " < " + std::to_string(grid.nx()) + ")");
  }
}

void check_point(const char* owner, const char* field, PathPoint p) {
  if (!std::isfinite(p[0]) || !std::isfinite(p[1])) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s.%s: must be finite (got %g, %g)", owner, field, p[0], p[1]);
    throw InvalidArgument(buf);
  }
}

void check_path(const char* owner, std::span<const PathPoint> path) {
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (!std::isfinite(path[k][0]) || !std::isfinite(path[k][1])) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s.path[%zu]: must be finite (got %g, %g)", owner, k,
                    path[k][0], path[k][1]);
      throw InvalidArgument(buf);
    }
  }
}

// Blocked: value >= threshold, or NaN (the comparison is false for NaN).
inline bool blocked_value(float v, float threshold) { return !(v < threshold); }

inline bool blocked_cell(ConstGridView grid, int i, int j, float threshold) {
  if (!grid.geometry().contains(i, j)) return true;
  return blocked_value(grid.row(j)[i], threshold);
}

// Continuous cell coordinates: cell i spans [i, i + 1).
inline double to_cell_x(const GridGeometry& g, double x) { return (x - g.origin_x) / g.resolution; }
inline double to_cell_y(const GridGeometry& g, double y) { return (y - g.origin_y) / g.resolution; }

inline bool inside_window(const GridGeometry& g, double cx, double cy) {
  return cx >= 0.0 && cy >= 0.0 && cx < g.nx && cy < g.ny;
}

inline int floor_cell(double c) { return static_cast<int>(std::floor(c)); }

// P3: true when the segment (x0, y0)–(x1, y1), in continuous cell
// coordinates, crosses only free cells (Amanatides–Woo traversal of its
// supercover; at a corner crossing both side cells must be free).
bool segment_free(ConstGridView grid, float threshold, double x0, double y0, double x1, double y1) {
  int i = floor_cell(x0), j = floor_cell(y0);
  const int ie = floor_cell(x1), je = floor_cell(y1);
  if (blocked_cell(grid, i, j, threshold)) return false;
  const double dx = std::abs(x1 - x0), dy = std::abs(y1 - y0);
  const int di = x1 > x0 ? 1 : -1, dj = y1 > y0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double t_delta_x = dx > 0.0 ? 1.0 / dx : kInf;
  const double t_delta_y = dy > 0.0 ? 1.0 / dy : kInf;
  double t_max_x = dx > 0.0 ? (di > 0 ? (i + 1 - x0) : (x0 - i)) / dx : kInf;
  double t_max_y = dy > 0.0 ? (dj > 0 ? (j + 1 - y0) : (y0 - j)) / dy : kInf;
  int crossings = std::abs(ie - i) + std::abs(je - j);
  while (crossings > 0) {
    if (std::abs(t_max_x - t_max_y) <= kCornerTolerance) {
      if (blocked_cell(grid, i + di, j, threshold) || blocked_cell(grid, i, j + dj, threshold)) {
        return false;
      }
      i += di;
      j += dj;
      t_max_x += t_delta_x;
      t_max_y += t_delta_y;
      crossings -= 2;
    } else if (t_max_x < t_max_y) {
      i += di;
      t_max_x += t_delta_x;
      --crossings;
    } else {
      j += dj;
      t_max_y += t_delta_y;
      --crossings;
    }
    if (blocked_cell(grid, i, j, threshold)) return false;
  }
  return true;
}

// Nearest free cell to (ci, cj) within Euclidean radius `radius` cells
// (ties: lowest j, then lowest i). False when there is none.
bool nearest_free(ConstGridView grid, float threshold, int radius, int ci, int cj, int& out_i,
                  int& out_j) {
  long best = std::numeric_limits<long>::max();
  const long r2 = static_cast<long>(radius) * radius;
  for (int j = std::max(0, cj - radius); j <= std::min(grid.ny() - 1, cj + radius); ++j) {
    const float* row = grid.row(j);
    for (int i = std::max(0, ci - radius); i <= std::min(grid.nx() - 1, ci + radius); ++i) {
      const long d2 = static_cast<long>(i - ci) * (i - ci) + static_cast<long>(j - cj) * (j - cj);
      if (d2 <= r2 && d2 < best && !blocked_value(row[i], threshold)) {
        best = d2;
        out_i = i;
        out_j = j;
      }
    }
  }
  return best != std::numeric_limits<long>::max();
}

// P2: octile distance in cells (Manhattan when 4-connected).
inline float heuristic(int i, int j, int gi, int gj, bool diagonal) {
  const int ax = std::abs(i - gi), ay = std::abs(j - gj);
  if (!diagonal) return static_cast<float>(ax + ay);
  const int lo = std::min(ax, ay), hi = std::max(ax, ay);
  return static_cast<float>(hi - lo) + kSqrt2f * static_cast<float>(lo);
}

}  // namespace

void GuidePathParams::validate() const {
  detail::require_range("GuidePathParams", "horizon", horizon, 0.0, 1e9);
  detail::require_range("GuidePathParams", "max_expansions", max_expansions, 1.0,
                        static_cast<double>(std::numeric_limits<int>::max()));
  detail::require_range("GuidePathParams", "snap_radius_cells", snap_radius_cells, 0.0, 1000.0);
  detail::require_finite("GuidePathParams", "blocked_threshold", blocked_threshold);
  detail::require_range("GuidePathParams", "reuse_max_deviation", reuse_max_deviation, 0.0, 1e9);
}

const char* to_string(GuidePathStatus status) {
  switch (status) {
    case GuidePathStatus::ok:
      return "ok";
    case GuidePathStatus::start_blocked:
      return "start_blocked";
    case GuidePathStatus::goal_blocked:
      return "goal_blocked";
    case GuidePathStatus::goal_outside_window:
      return "goal_outside_window";
    case GuidePathStatus::start_outside_window:
      return "start_outside_window";
    case GuidePathStatus::no_path:
      return "no_path";
    case GuidePathStatus::expansion_limit:
      return "expansion_limit";
  }
  return "unknown";
}

bool has_path(GuidePathStatus status) {
  return status == GuidePathStatus::ok || status == GuidePathStatus::start_blocked ||
         status == GuidePathStatus::goal_blocked || status == GuidePathStatus::goal_outside_window;
}

GuidePlanner::GuidePlanner(const GuidePathParams& params) : params_(params) { params_.validate(); }

void GuidePlanner::reserve(int nx, int ny) {
  detail::require_range("GuidePlanner.reserve", "nx", nx, 0.0, kMaxGridSide);
  detail::require_range("GuidePlanner.reserve", "ny", ny, 0.0, kMaxGridSide);
  const std::size_t cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  if (nodes_.size() < cells) {
    // New stamps start at 0, which no live generation uses (generation_ >= 2).
    nodes_.resize(cells, Node{0.0f, -1, 0u});
  }
  heap_.reserve(std::max<std::size_t>(1024, cells / 2));
  // Touch the reservation's pages now (resize writes them), not in the
  // first large search (docs/performance.md "Tail latency").
  const std::size_t kept = heap_.size();
  heap_.resize(heap_.capacity());
  heap_.resize(kept);
  raw_path_.reserve(2 * static_cast<std::size_t>(nx + ny) + 16);
  simplified_.reserve(2 * static_cast<std::size_t>(nx + ny) + 16);
  scratch_.reserve(2 * static_cast<std::size_t>(nx + ny) + 16);
}

void GuidePlanner::next_generation() {
  // Stamps identify this search's open (generation_) and closed
  // (generation_ + 1) cells, so nothing is cleared between searches; only on
  // wrap-around (every ~2^31 searches) are the stamps reset.
  if (generation_ >= std::numeric_limits<std::uint32_t>::max() - 3) {
    for (Node& node : nodes_) node.stamp = 0u;
    generation_ = 0;
  }
  generation_ += 2;
}

namespace {
inline std::uint64_t priority_key(float f, float g) {
  std::uint32_t fb = 0, gb = 0;
  std::memcpy(&fb, &f, sizeof fb);
  std::memcpy(&gb, &g, sizeof gb);
  return (static_cast<std::uint64_t>(fb) << 32) | static_cast<std::uint32_t>(~gb);
}
inline float key_f(std::uint64_t key) {
  const auto fb = static_cast<std::uint32_t>(key >> 32);
  float f = 0.0f;
  std::memcpy(&f, &fb, sizeof f);
  return f;
}
inline float key_g(std::uint64_t key) {
  const auto gb = ~static_cast<std::uint32_t>(key);
  float g = 0.0f;
  std::memcpy(&g, &gb, sizeof g);
  return g;
}
}  // namespace

// Binary min-heap on the integer key. Equal keys need no further order for
// determinism: the sequence of heap operations is a function of the input.
void GuidePlanner::heap_push(HeapEntry entry) {
  heap_.push_back(entry);
  HeapEntry* h = heap_.data();
  std::size_t hole = heap_.size() - 1;
  while (hole > 0) {
    const std::size_t parent = (hole - 1) / 2;
    if (!(entry.key < h[parent].key)) break;
    h[hole] = h[parent];
    hole = parent;
  }
  h[hole] = entry;
}

GuidePlanner::HeapEntry GuidePlanner::heap_pop() {
  HeapEntry* h = heap_.data();
  const HeapEntry top = h[0];
  const HeapEntry last = heap_.back();
  heap_.pop_back();
  const std::size_t n = heap_.size();
  if (n == 0) return top;
  std::size_t hole = 0;
  for (;;) {
    std::size_t child = 2 * hole + 1;
    if (child >= n) break;
    // The smaller child, chosen without a branch (the comparison is
    // unpredictable).
    child += static_cast<std::size_t>(child + 1 < n && h[child + 1].key < h[child].key);
    if (!(h[child].key < last.key)) break;
    h[hole] = h[child];
    hole = child;
  }
  h[hole] = last;
  return top;
}

GuidePlanner::Target GuidePlanner::resolve_endpoints(ConstGridView grid, PathPoint start,
                                                     PathPoint goal) {
  const GridGeometry& geo = grid.geometry();
  const float thr = params_.blocked_threshold;
  Target t{Status::ok, -1, -1, -1, -1};
  const double sx = to_cell_x(geo, start[0]), sy = to_cell_y(geo, start[1]);
  if (!inside_window(geo, sx, sy)) {
    t.status = Status::start_outside_window;
    return t;
  }
  t.si = std::min(floor_cell(sx), geo.nx - 1);
  t.sj = std::min(floor_cell(sy), geo.ny - 1);
  if (blocked_cell(grid, t.si, t.sj, thr)) {
    int i = 0, j = 0;
    if (!nearest_free(grid, thr, params_.snap_radius_cells, t.si, t.sj, i, j)) {
      t.status = Status::no_path;
      return t;
    }
    t.si = i;
    t.sj = j;
    info_.start_moved = true;
  }

  double gx = to_cell_x(geo, goal[0]), gy = to_cell_y(geo, goal[1]);
  if (!inside_window(geo, gx, gy)) {
    // P4: clamp the goal to the window. From the start point (moved onto the
    // rectangle of boundary-cell centres [0.5, nx − 0.5] × [0.5, ny − 0.5]),
    // follow the straight line toward the goal to where it leaves that
    // rectangle (Liang–Barsky exit); that boundary cell is the goal.
    const double x0 = std::clamp(sx, 0.5, geo.nx - 0.5), y0 = std::clamp(sy, 0.5, geo.ny - 0.5);
    const double ex = gx - x0, ey = gy - y0;
    double t_exit = 1.0;
    if (ex > 0) t_exit = std::min(t_exit, (geo.nx - 0.5 - x0) / ex);
    if (ex < 0) t_exit = std::min(t_exit, (0.5 - x0) / ex);
    if (ey > 0) t_exit = std::min(t_exit, (geo.ny - 0.5 - y0) / ey);
    if (ey < 0) t_exit = std::min(t_exit, (0.5 - y0) / ey);
    t_exit = std::max(t_exit, 0.0);
    gx = x0 + t_exit * ex;
    gy = y0 + t_exit * ey;
    info_.goal_clamped = true;
  }
  t.gi = std::clamp(floor_cell(gx), 0, geo.nx - 1);
  t.gj = std::clamp(floor_cell(gy), 0, geo.ny - 1);
  if (blocked_cell(grid, t.gi, t.gj, thr)) {
    int i = 0, j = 0;
    if (!nearest_free(grid, thr, params_.snap_radius_cells, t.gi, t.gj, i, j)) {
      t.status = Status::no_path;
      return t;
    }
    t.gi = i;
    t.gj = j;
    info_.goal_moved = true;
  }
  if (info_.start_moved) {
    t.status = Status::start_blocked;
  } else if (info_.goal_clamped) {
    t.status = Status::goal_outside_window;
  } else if (info_.goal_moved) {
    t.status = Status::goal_blocked;
  }
  return t;
}

// P1, P2: A* over cells; g in cells (float), f = g + h, closed cells are never
// reopened (the octile heuristic is consistent).
GuidePlanner::Status GuidePlanner::search(ConstGridView grid, int si, int sj, int gi, int gj) {
  const int nx = grid.nx(), ny = grid.ny();
  reserve(nx, ny);
  next_generation();
  const std::uint32_t open = generation_, closed = generation_ + 1;
  const float thr = params_.blocked_threshold;
  const bool diagonal = params_.allow_diagonal;
  const float* base = grid.data();
  const std::ptrdiff_t stride = grid.stride();

  heap_.clear();
  raw_path_.clear();
  Node* nodes = nodes_.data();
  const std::int32_t start = sj * nx + si, goal = gj * nx + gi;
  nodes[start] = Node{0.0f, -1, open};
  heap_push({priority_key(heuristic(si, sj, gi, gj, diagonal), 0.0f), start});

  std::int32_t best = start;  // closed cell with the lowest h (for expansion_limit)
  float best_h = std::numeric_limits<float>::infinity();
  int expansions = 0;
  Status status = Status::no_path;
  std::int32_t reached = -1;
  while (!heap_.empty()) {
    const HeapEntry top = heap_pop();
    const std::int32_t n = top.node;
    Node& current = nodes[n];
    const float top_g = key_g(top.key);
    // Lazy deletion: skip entries of closed cells and superseded entries.
    if (current.stamp == closed || top_g > current.g) continue;
    current.stamp = closed;
    ++expansions;
    const int j = n / nx, i = n - j * nx;
    const float h = key_f(top.key) - top_g;
    if (h < best_h) {
      best_h = h;
      best = n;
    }
    if (n == goal) {
      status = Status::ok;
      reached = n;
      break;
    }
    if (expansions >= params_.max_expansions) {
      status = Status::expansion_limit;
      reached = best;
      break;
    }
    const float gn = current.g;
    const auto relax = [&](int mi, int mj, std::int32_t m, float step) {
      Node& next = nodes[m];
      if (next.stamp == closed) return;
      const float gm = gn + step;
      if (next.stamp == open && !(gm < next.g)) return;
      next = Node{gm, n, open};
      heap_push({priority_key(gm + heuristic(mi, mj, gi, gj, diagonal), gm), m});
    };
    // Free axis neighbours, tested once: a diagonal move needs both of its
    // side cells free (no corner cutting).
    const float* c = base + static_cast<std::ptrdiff_t>(j) * stride + i;
    const bool e = i + 1 < nx && !blocked_value(c[1], thr);
    const bool w = i > 0 && !blocked_value(c[-1], thr);
    const bool no = j + 1 < ny && !blocked_value(c[stride], thr);
    const bool so = j > 0 && !blocked_value(c[-stride], thr);
    if (e) relax(i + 1, j, n + 1, 1.0f);
    if (w) relax(i - 1, j, n - 1, 1.0f);
    if (no) relax(i, j + 1, n + nx, 1.0f);
    if (so) relax(i, j - 1, n - nx, 1.0f);
    if (diagonal) {
      if (e && no && !blocked_value(c[stride + 1], thr)) relax(i + 1, j + 1, n + nx + 1, kSqrt2f);
      if (w && no && !blocked_value(c[stride - 1], thr)) relax(i - 1, j + 1, n + nx - 1, kSqrt2f);
      if (e && so && !blocked_value(c[-stride + 1], thr)) relax(i + 1, j - 1, n - nx + 1, kSqrt2f);
      if (w && so && !blocked_value(c[-stride - 1], thr)) relax(i - 1, j - 1, n - nx - 1, kSqrt2f);
    }
  }
  info_.expansions = expansions;
  if (reached >= 0) trace_back(reached, nx, grid.resolution());
  return status;
}

// The raw cell path from the start to `reached` (parent links), and its
// octile length recounted in double from the steps (exact, not the float g).
void GuidePlanner::trace_back(std::int32_t reached, int nx, double resolution) {
  const Node* nodes = nodes_.data();
  for (std::int32_t c = reached; c >= 0; c = nodes[c].parent) raw_path_.push_back(c);
  std::reverse(raw_path_.begin(), raw_path_.end());
  int straight = 0, diag = 0;
  for (std::size_t k = 1; k < raw_path_.size(); ++k) {
    const int a = raw_path_[k - 1], b = raw_path_[k];
    const bool is_diag = (a % nx != b % nx) && (a / nx != b / nx);
    (is_diag ? diag : straight) += 1;
  }
  info_.raw_cost = (straight + kSqrt2 * diag) * resolution;
}

// P3: greedy string pulling on the raw cell path: from each kept cell, the
// next kept cell is the last one still in line of sight (segment_free between
// cell centres), so consecutive kept cells see each other.
void GuidePlanner::emit_path(ConstGridView grid, std::vector<PathPoint>& path_out) {
  const int nx = grid.nx();
  const GridGeometry& geo = grid.geometry();
  const std::vector<std::int32_t>* cells = &raw_path_;
  if (params_.shortcut && raw_path_.size() > 2) {
    simplified_.clear();
    simplified_.push_back(raw_path_.front());
    std::size_t anchor = 0;
    for (std::size_t k = 2; k < raw_path_.size(); ++k) {
      const int a = raw_path_[anchor], b = raw_path_[k];
      const bool visible = segment_free(grid, params_.blocked_threshold, a % nx + 0.5, a / nx + 0.5,
                                        b % nx + 0.5, b / nx + 0.5);
      if (!visible) {
        anchor = k - 1;
        simplified_.push_back(raw_path_[anchor]);
      }
    }
    simplified_.push_back(raw_path_.back());
    cells = &simplified_;
  }
  path_out.clear();
  for (const std::int32_t c : *cells) {
    path_out.push_back({geo.cell_centre_x(c % nx), geo.cell_centre_y(c / nx)});
  }
}

GuidePlanner::Status GuidePlanner::plan(ConstGridView inflated, PathPoint start, PathPoint goal,
                                        std::vector<PathPoint>& path_out) {
  check_grid(inflated, "GuidePlanner.plan");
  check_point("GuidePlanner.plan", "start", start);
  check_point("GuidePlanner.plan", "goal", goal);
  info_ = GuidePathInfo{};
  path_out.clear();
  const Target t = resolve_endpoints(inflated, start, goal);
  info_.start_i = t.si;
  info_.start_j = t.sj;
  info_.goal_i = t.gi;
  info_.goal_j = t.gj;
  if (t.status == Status::start_outside_window || t.status == Status::no_path) return t.status;
  const Status s = search(inflated, t.si, t.sj, t.gi, t.gj);
  if (s == Status::no_path) return s;
  emit_path(inflated, path_out);
  return s == Status::ok ? t.status : s;
}

namespace {

// m: how far along the path (arc length) past the closest segment the
// progress search of plan_reusing looks.
constexpr double kProgressLookahead = 1.0;
// cells: a later segment counts as about as close within this many cells.
constexpr double kProgressSlackCells = 2.0;

// Distance from `start` to segment k of the polyline.
double segment_distance(std::span<const PathPoint> path, std::size_t k, const PathPoint& start) {
  const PathPoint& a = path[k];
  const PathPoint& b = path[k + 1];
  const double ux = b[0] - a[0], uy = b[1] - a[1];
  const double len2 = ux * ux + uy * uy;
  double s = len2 > 0 ? ((start[0] - a[0]) * ux + (start[1] - a[1]) * uy) / len2 : 0.0;
  s = std::clamp(s, 0.0, 1.0);
  return std::hypot(a[0] + s * ux - start[0], a[1] + s * uy - start[1]);
}

// The segment of `path` the start has reached: the closest one, or, as the
// UAV may have passed the closest point's vertex (the closest point is then
// clamped to a segment end behind it), the last of the next segments within
// kProgressLookahead of arc length that is about as close (within
// kProgressSlackCells cells), so that the reused path never starts by
// turning back. *deviation: the largest distance among those taken.
std::size_t progress_segment(std::span<const PathPoint> path, const PathPoint& start,
                             double resolution, double* deviation) {
  double best_d = std::numeric_limits<double>::infinity();
  std::size_t best_k = 0;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const double d = segment_distance(path, k, start);
    if (d < best_d) {
      best_d = d;
      best_k = k;
    }
  }
  *deviation = best_d;
  const double slack = best_d + kProgressSlackCells * resolution;
  double arc = 0.0;
  for (std::size_t k = best_k + 1; k + 1 < path.size() && arc <= kProgressLookahead; ++k) {
    const double d = segment_distance(path, k, start);
    if (d <= slack) {
      best_k = k;
      *deviation = std::max(*deviation, d);
    }
    arc += std::hypot(path[k + 1][0] - path[k][0], path[k + 1][1] - path[k][1]);
  }
  return best_k;
}

}  // namespace

GuidePlanner::Status GuidePlanner::plan_reusing(ConstGridView inflated, PathPoint start,
                                                PathPoint goal,
                                                std::vector<PathPoint>& path_inout) {
  check_grid(inflated, "GuidePlanner.plan_reusing");
  check_point("GuidePlanner.plan_reusing", "start", start);
  check_point("GuidePlanner.plan_reusing", "goal", goal);
  check_path("GuidePlanner.plan_reusing", path_inout);
  if (path_inout.size() >= 2) {
    info_ = GuidePathInfo{};
    const Target t = resolve_endpoints(inflated, start, goal);
    const GridGeometry& geo = inflated.geometry();
    const PathPoint& last = path_inout.back();
    const double tol = 1e-6 * geo.resolution;
    const bool endpoints_usable = t.status == Status::ok || t.status == Status::goal_blocked;
    const bool same_goal = endpoints_usable && std::abs(last[0] - geo.cell_centre_x(t.gi)) <= tol &&
                           std::abs(last[1] - geo.cell_centre_y(t.gj)) <= tol;
    if (same_goal) {
      double deviation = 0.0;
      const std::size_t best_k = progress_segment(path_inout, start, geo.resolution, &deviation);
      if (deviation <= params_.reuse_max_deviation) {
        scratch_.clear();
        const PathPoint s0{geo.cell_centre_x(t.si), geo.cell_centre_y(t.sj)};
        scratch_.push_back(s0);
        const auto differs = [tol](const PathPoint& a, const PathPoint& b) {
          return std::abs(a[0] - b[0]) > tol || std::abs(a[1] - b[1]) > tol;
        };
        // Continue from the first vertex after the closest point that lies
        // ahead of the start (the step to it does not point back along its
        // segment), so that the reused path never starts by turning back.
        std::size_t first = best_k + 1;
        while (first + 1 < path_inout.size()) {
          const PathPoint& v = path_inout[first];
          const PathPoint& u = path_inout[first - 1];
          if ((v[0] - s0[0]) * (v[0] - u[0]) + (v[1] - s0[1]) * (v[1] - u[1]) > 0.0) break;
          ++first;
        }
        // The same for a vertex the start is past along the segment after
        // it: the step to it turns back by more than 90° from that segment
        // and the start lies within reuse_max_deviation of it (a UAV that
        // cut inside a sharp corner). Once re-anchored, such a path starts
        // at the UAV, so the incoming test above no longer sees the turn,
        // and every reuse kept flying back to the vertex: the UAV stalled
        // (GuidePath.PlanReusingDropsAPassedSharpCorner). The shortcut must
        // be free, else A* plans afresh.
        while (first + 1 < path_inout.size()) {
          const PathPoint& v = path_inout[first];
          const PathPoint& w = path_inout[first + 1];
          const bool turns_back =
              (v[0] - s0[0]) * (w[0] - v[0]) + (v[1] - s0[1]) * (w[1] - v[1]) < 0.0;
          if (!turns_back ||
              segment_distance(path_inout, first, s0) > params_.reuse_max_deviation) {
            break;
          }
          ++first;
        }
        for (std::size_t k = first; k < path_inout.size(); ++k) {
          if (differs(path_inout[k], scratch_.back())) scratch_.push_back(path_inout[k]);
        }
        if (path_still_valid(scratch_, inflated, params_.blocked_threshold)) {
          path_inout.assign(scratch_.begin(), scratch_.end());
          info_.start_i = t.si;
          info_.start_j = t.sj;
          info_.goal_i = t.gi;
          info_.goal_j = t.gj;
          info_.reused = true;
          return t.status;
        }
      }
    }
  }
  return plan(inflated, start, goal, path_inout);
}

PathPoint local_goal(std::span<const PathPoint> path, double horizon) {
  if (path.empty()) throw InvalidArgument("local_goal.path: must not be empty");
  check_path("local_goal", path);
  detail::require_range("local_goal", "horizon", horizon, 0.0, 1e300);
  double remaining = horizon;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const double ux = path[k + 1][0] - path[k][0], uy = path[k + 1][1] - path[k][1];
    const double len = std::hypot(ux, uy);
    if (len >= remaining && len > 0.0) {
      const double s = remaining / len;
      return {path[k][0] + s * ux, path[k][1] + s * uy};
    }
    remaining -= len;
  }
  return path.back();
}

bool path_still_valid(std::span<const PathPoint> path, ConstGridView inflated,
                      float blocked_threshold) {
  check_grid(inflated, "path_still_valid");
  check_path("path_still_valid", path);
  detail::require_finite("path_still_valid", "blocked_threshold", blocked_threshold);
  if (path.empty()) return false;
  const GridGeometry& geo = inflated.geometry();
  for (const PathPoint& p : path) {
    if (!inside_window(geo, to_cell_x(geo, p[0]), to_cell_y(geo, p[1]))) return false;
  }
  if (path.size() == 1) {
    const double cx = to_cell_x(geo, path[0][0]), cy = to_cell_y(geo, path[0][1]);
    return !blocked_cell(inflated, floor_cell(cx), floor_cell(cy), blocked_threshold);
  }
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    if (!segment_free(inflated, blocked_threshold, to_cell_x(geo, path[k][0]),
                      to_cell_y(geo, path[k][1]), to_cell_x(geo, path[k + 1][0]),
                      to_cell_y(geo, path[k + 1][1]))) {
      return false;
    }
  }
  return true;
}

}  // namespace spot
