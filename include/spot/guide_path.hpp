// spot/guide_path.hpp — the guide path of the trajectory optimizer (SPEC 3.3,
// docs/model.md P1–P4): A* on the inflated 2-D occupancy grid (unknown =
// free) from the UAV to the goal, simplified by line-of-sight shortcutting,
// and the local goal at the planning horizon along it.
//
// Scalar code only (a graph search does not vectorize); the planner holds its
// node arrays and heap across calls, so a search on a grid no larger than the
// previous one does not allocate.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "spot/export.hpp"
#include "spot/grid.hpp"

namespace spot SPOT_API {

// A point (x, y) in world coordinates, m.
using PathPoint = std::array<double, 2>;

// Parameters of the guide-path search. validate() throws
// spot::InvalidArgument naming the field.
struct GuidePathParams {
  double horizon = 7.5;              // m, local goal = local_goal(path, horizon) (P4); finite >= 0
  int max_expansions = 200000;       // A* expansions before Status::expansion_limit, >= 1
  bool allow_diagonal = true;        // 8-connected moves (cost √2·res) where both side cells
                                     // are free (no corner cutting); false: 4-connected
  int snap_radius_cells = 10;        // blocked start/goal: nearest free cell within this
                                     // Euclidean radius, in cells, [0, 1000]
  float blocked_threshold = 0.5f;    // an inflated value >= this (or NaN) is blocked; every
                                     // other value, unknown included, is free; finite
  bool shortcut = true;              // string pulling after the search (P3)
  double reuse_max_deviation = 1.0;  // m, plan_reusing(): keep the previous path only if the
                                     // start is within this distance of it, finite >= 0
  void validate() const;
};

// Outcome of a search. The first four leave a path to the (possibly moved)
// goal in path_out; the others leave path_out empty, except expansion_limit,
// which leaves the path to the expanded cell nearest the goal.
enum class GuidePathStatus {
  ok,                    // path from the start cell to the goal cell
  start_blocked,         // start cell blocked: searched from the nearest free cell (snap)
  goal_blocked,          // goal cell blocked: searched to the nearest free cell (snap)
  goal_outside_window,   // goal outside the grid: searched to the clamped goal (P4)
  start_outside_window,  // start outside the grid: no search
  no_path,               // goal unreachable, or no free cell within the snap radius
  expansion_limit,       // max_expansions reached before the goal
};

// "ok", "start_blocked", ... (the enumerator's name).
const char* to_string(GuidePathStatus status);
// True for the statuses that leave a complete path in path_out.
bool has_path(GuidePathStatus status);

// Details of the last plan() / plan_reusing().
struct GuidePathInfo {
  int expansions = 0;              // nodes expanded (closed) by the search
  double raw_cost = 0.0;           // m, octile length of the grid path before shortcutting (P1)
  int start_i = -1, start_j = -1;  // cell the search started from
  int goal_i = -1, goal_j = -1;    // cell the search aimed at
  bool start_moved = false;        // start snapped to a free cell
  bool goal_moved = false;         // goal snapped to a free cell
  bool goal_clamped = false;       // goal clamped to the window (P4)
  bool reused = false;             // plan_reusing() kept the previous path
};

class GuidePlanner {
 public:
  using Status = GuidePathStatus;

  // Throws spot::InvalidArgument unless params.validate() passes.
  explicit GuidePlanner(const GuidePathParams& params = {});

  // Allocates the node pool and heap for grids of up to nx·ny cells, so that
  // the first plan() on such a grid allocates only if the heap outgrows its
  // reservation. 0 <= nx, ny <= kMaxGridSide.
  void reserve(int nx, int ny);

  // A* (P1, P2) from the cell holding `start` to the cell holding `goal` on
  // `inflated` (cells >= blocked_threshold or NaN are blocked). path_out is
  // overwritten with world points at cell centres, first the start cell,
  // last the goal cell (a single point when they coincide), then shortcut
  // (P3) if params.shortcut. Adjustments (status in this order of
  // precedence when several apply): start_blocked, goal_outside_window,
  // goal_blocked. Throws spot::InvalidArgument for an empty or invalid grid
  // (geometry, null data, stride < nx) or a non-finite start / goal.
  // Cost: O(E log E) for E expanded cells (<= max_expansions), plus
  // O(n·L) for shortcutting (n raw path cells, L longest shortcut in cells);
  // no allocation once the pool and path buffers have grown to the problem.
  // Priority: lower f, then larger g; the remaining ties fall to the heap
  // order, which is a function of the inputs, so equal inputs give equal
  // paths.
  Status plan(ConstGridView inflated, PathPoint start, PathPoint goal,
              std::vector<PathPoint>& path_out);

  // Reuse of the previous path: if `path_inout` (a previous result for the
  // same goal) still ends at the goal cell plan() would aim at (goal inside
  // the window, possibly snapped), the start cell is free, and the start
  // lies within reuse_max_deviation of the path, the path is re-anchored
  // (start cell centre, then the path from the first vertex ahead of the
  // start: docs/model.md P5 says which are behind) and kept when
  // path_still_valid(); status ok (or goal_blocked) and
  // last_info().reused. Otherwise it calls plan(). Same preconditions, and
  // the points of path_inout must be finite.
  Status plan_reusing(ConstGridView inflated, PathPoint start, PathPoint goal,
                      std::vector<PathPoint>& path_inout);

  const GuidePathInfo& last_info() const { return info_; }
  const GuidePathParams& params() const { return params_; }

 private:
  // Priority key: bits of f (>= 0, so they order like the float) above the
  // complemented bits of g: smaller key = lower f, then larger g.
  struct HeapEntry {
    std::uint64_t key;
    std::int32_t node;
  };
  struct Target {
    Status status;
    int si, sj, gi, gj;
  };
  Target resolve_endpoints(ConstGridView grid, PathPoint start, PathPoint goal);
  Status search(ConstGridView grid, int si, int sj, int gi, int gj);
  void trace_back(std::int32_t reached, int nx, double resolution);  // raw_path_, info_.raw_cost
  void next_generation();
  void heap_push(HeapEntry entry);
  HeapEntry heap_pop();
  void emit_path(ConstGridView grid, std::vector<PathPoint>& path_out);

  GuidePathParams params_;
  GuidePathInfo info_;
  // One node per cell, the three fields side by side (12 bytes, one memory
  // access per visited cell).
  struct Node {
    float g;              // g-cost in cells, valid where stamp == generation_
    std::int32_t parent;  // parent cell index, −1 at the start
    std::uint32_t stamp;  // generation_: open, generation_ + 1: closed
  };
  std::vector<Node> nodes_;
  std::uint32_t generation_ = 0;
  std::vector<HeapEntry> heap_;         // binary min-heap on key, lazy deletion
  std::vector<std::int32_t> raw_path_;  // cell indices, start first
  std::vector<std::int32_t> simplified_;
  std::vector<PathPoint> scratch_;  // plan_reusing() re-anchored path
};

// P4: the point at arc length `horizon` along the polyline `path`, or its last
// point when the path is shorter. Throws spot::InvalidArgument for an empty
// path, a non-finite point or a horizon that is not finite >= 0. O(n).
PathPoint local_goal(std::span<const PathPoint> path, double horizon);

// True when every point of `path` lies in the grid and in a free cell and every
// segment crosses only free cells (supercover of the segment; where it passes
// exactly through a cell corner both side cells must be free, the no-corner-
// cutting rule of the search). False for an empty path. Throws
// spot::InvalidArgument for an invalid grid, a non-finite point or a
// non-finite threshold. Cost O(Σ segment lengths in cells).
bool path_still_valid(std::span<const PathPoint> path, ConstGridView inflated,
                      float blocked_threshold = 0.5f);

}  // namespace SPOT_API
