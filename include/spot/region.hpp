// spot/region.hpp — disk sums of the urgency field around trajectory control
// points and their gradients by the boundary contour integral (docs/model.md
// R1, R2; paper §III-D, the J_v term). SPEC 3.2 "Region sums", 3.3 J_v.
//
// The field U (a density, e.g. U_p) lives on a Grid; it is
//   - piecewise constant per cell for the disk value (R1),
//   - bilinear on the lattice of cell centres for the contour gradient (R2),
//     the lattice clamped to the outermost cells in the half-cell strip along
//     the window's edge,
// and U = 0 outside the window [origin, origin + (nx, ny)·res] in both (the
// urgency of space outside the local window is not modelled).
//
// DiskIntegrator is the fast path: it takes the field once per replan
// (set_field: row prefix sums, O(cells)) and then answers many queries with
// different centres at O(rows of the disk + contour points) each. The
// *_reference functions are plain scalar double-precision code: the
// definitions the fast path is tested against.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "spot/export.hpp"
#include "spot/grid.hpp"

namespace spot SPOT_API {

// Largest disk radius, in cells of the grid it is evaluated on.
inline constexpr double kMaxDiskRadiusCells = 65536.0;
// Largest explicit number of contour points.
inline constexpr int kMaxContourPoints = 1 << 22;

// Parameters of the disk region R_circ(c) = {x : ‖x − c‖ ≤ r_s}.
// validate() throws spot::InvalidArgument naming the field.
struct DiskParams {
  double radius = 6.0;     // m: r_s, the sensing range; finite, in (0, 1e6]
  int contour_points = 0;  // N of (R2): 0 = max(ceil(2π·r_s/res), 16), else in [4, 2^22]
  void validate() const;
};

// The N that (R2) uses for `params` on a grid of resolution `resolution`.
int disk_contour_points(const DiskParams& params, double resolution);

// Bands per grid row m of (R1): max(1, ceil(32·res/r_s)) capped at 65536, so
// that r_s >= 32·res/m: a disk spans at least 64 bands (m = 1 for r_s >= 3.2 m
// at 0.1 m).
int disk_bands_per_row(const DiskParams& params, double resolution);

// Exact ∬_{‖x−c‖≤r} U dx of the piecewise-constant field (U = 0 outside the
// window): Σ_cells U(i,j)·area(cell ∩ disk), areas from the circle's
// antiderivative, in double. Cost O(cells in the disk's bounding box).
// Throws for an empty grid, non-finite centre, radius not finite > 0.
double disk_value_reference(ConstGridView urgency, double cx, double cy, double radius);

// (R2) in scalar double: (2π r/N)·Σ_k U_bl(c + r·e_k)·e_k, e_k = (cos θ_k,
// sin θ_k), θ_k = 2πk/N, U_bl the bilinear field described above. Cost O(N).
std::array<double, 2> contour_gradient_reference(ConstGridView urgency, double cx, double cy,
                                                 const DiskParams& params);

class DiskIntegrator;

namespace detail {
// DiskIntegrator::evaluate on the kernels' previous schedule: the tables read
// by hardware gathers on every SIMD target (evaluate() reads them by 128-bit
// loads on AVX2/AVX-512). The same values bit for bit; kept for the
// comparison in bench/urgency/region_bench.cpp (BM_DiskContour/simd_v1) and
// tests/urgency/region_test.cpp. Not part of the API.
void disk_evaluate_gathers(const DiskIntegrator& integrator,
                           std::span<const std::array<double, 2>> centres, std::span<double> values,
                           std::span<std::array<double, 2>> gradients);
}  // namespace detail

// The fast disk sums and contour gradients.
//
// (R1) value: the window's rows are cut into bands of height δ = res/m
// (m = disk_bands_per_row, 1 for r_s >= 3.2 m at 0.1 m); each band's part of
// the disk is replaced by the rectangle [cx − h̄, cx + h̄] × η of the same
// area A (η the band's height inside [cy − r, cy + r], h̄ = A/(2η), A exact
// from the circle's antiderivative), and the piecewise-constant field is
// integrated over it exactly (row prefix sums in double with fractional end
// cells). So a constant field gives π r² U to rounding, and the value is
// continuous in (cx, cy) (Lipschitz 4 r·max|U|). Against
// disk_value_reference it differs by at most max|U| × the rectangles'
// mismatch area (~ r·δ/2; measured <= 4.6e-4 of Σ|U|·res² on a rough field
// and <= 2.7e-5 on a smooth one, r_s = 6 m, 0.1 m).
// (R2) gradient: as contour_gradient_reference, in float32 SIMD (measured
// error <= 2e-7 of 2π r·max|U|). Its difference from central differences of
// (R1) is discretisation (piecewise-constant vs bilinear field): measured
// <= 7.1e-4 relative on a Gaussian of σ = 2 m with r_s = 6 m at 0.1 m.
//
// Queries are const and thread-safe; set_field / set_params are not.
class DiskIntegrator {
 public:
  DiskIntegrator() = default;

  // Copies `urgency` (with a one-cell border, as row pairs: 2 floats per
  // cell and row, so that a cell's 2×2 bilinear corners are 16 contiguous
  // bytes) and builds its row prefix sums in double, O(cells), OpenMP over
  // rows for large grids; stores `params` and
  // builds the contour table for urgency's resolution. Allocates only when
  // the grid (or N) is larger than any before. Throws InvalidArgument for an
  // empty grid, non-finite cell values, bad params, or
  // radius/res > kMaxDiskRadiusCells. ~60 µs for 400² on 2 threads.
  void set_field(ConstGridView urgency, const DiskParams& params = {});
  // Changes the disk parameters, keeping the field (rebuilds the contour
  // table only, O(N)). Requires set_field first.
  void set_params(const DiskParams& params);

  bool has_field() const { return has_field_; }
  const DiskParams& params() const { return params_; }
  const GridGeometry& geometry() const { return geometry_; }
  int contour_points() const { return contour_n_; }

  // (R1) at centre (cx, cy), in m²·[U]. Throws for a non-finite centre or
  // without a field. Cost O(2r/δ) (bands): per band two prefix-sum pairs,
  // read by 128-bit loads on AVX2/AVX-512 and by gathers elsewhere.
  double disk_value(double cx, double cy) const;
  // (R2) [∮U dy, −∮U dx] at centre (cx, cy). Cost O(N): per point one
  // 2×2 corner quad, read by a 128-bit load on AVX2/AVX-512 and by two
  // 64-bit gathers elsewhere.
  std::array<double, 2> contour_gradient(double cx, double cy) const;

  // values[k] = (R1) and gradients[k] = (R2) at centres[k]. Either output
  // may be empty (not computed); a non-empty one must have centres.size()
  // elements. OpenMP over centres when there are enough of them; results do
  // not depend on the thread count. Allocates nothing. 20 centres with
  // r_s = 6 m at 0.1 m: BM_DiskContour/simd/20 (docs/performance.md); it
  // took 0.51× the time of the gather schedule (BM_DiskContour/simd_v1, the
  // same values) in one run on an AMD EPYC (Zen 5), one thread.
  void evaluate(std::span<const std::array<double, 2>> centres, std::span<double> values,
                std::span<std::array<double, 2>> gradients) const;

 private:
  friend void detail::disk_evaluate_gathers(const DiskIntegrator&,
                                            std::span<const std::array<double, 2>>,
                                            std::span<double>, std::span<std::array<double, 2>>);
  void evaluate_on(bool gathers, std::span<const std::array<double, 2>> centres,
                   std::span<double> values, std::span<std::array<double, 2>> gradients) const;
  void require_field(const char* where) const;
  void build_tables();

  bool has_field_ = false;
  GridGeometry geometry_{};
  DiskParams params_{};
  std::ptrdiff_t prefix_stride_ = 0;   // doubles per prefix row (>= nx + 2)
  std::vector<double> prefix_;         // S_j[i] = Σ_{i'<i} U(i', j), i <= nx; S_j[nx+1] = S_j[nx]
  std::ptrdiff_t field_stride_ = 0;    // cells per row of the bordered copy of U (nx + 2)
  std::vector<float> quads_;           // that copy (one-cell border of edge values) as row
                                       // pairs: 2×2 corners of a cell in 4 adjacent floats
  int bands_per_row_ = 1;              // m of (R1)
  int contour_n_ = 0;                  // N of (R2)
  std::vector<float> contour_table_;   // 4 padded arrays: r/res·cos, r/res·sin, cos, sin
  std::ptrdiff_t contour_padded_ = 0;  // length of each array (N rounded up, zero tail)
};

// (R3) J_v's surrogate: a lattice of nodes, spacing h, over the integrator's
// window, each node holding the exact (R1) value and (R2) gradient of the
// disk sum at that point, filled lazily (a node is computed the first time a
// query needs it and kept until reset), and interpolated by bicubic Hermite
// with the cross derivative set to 0:
//   U^lat(x, y) = Σ_{a,b∈{0,1}} [f_ab·H_a(t)H_b(s) + h·∂x f_ab·G_a(t)H_b(s) + h·∂y
//   f_ab·H_a(t)G_b(s)]
// on the lattice cell containing (x, y), t, s ∈ [0, 1] its local coordinates,
// H_0 = 2t³ − 3t² + 1, H_1 = 3t² − 2t³, G_0 = t³ − 2t² + t, G_1 = t³ − t².
// U^lat is C¹, equals (R1) at the nodes and has (R2) as its gradient there,
// and query() returns the exact gradient of U^lat (so a line search sees a
// value and a gradient that agree). The disk sum changes slowly (it is U
// convolved with a disk of radius r_s), so a spacing of a few cells loses
// little; the optimizer's many evaluations per replan then cost a few
// multiply-adds each, and every solve of a replan shares the nodes computed.
// Outside the lattice (beyond the window) query() evaluates (R1)/(R2) directly.
// A node's value depends only on its position, never on the order of the
// queries, so results are deterministic. Queries may run on several threads
// at once (the planner's two solves share one lattice): a thread that needs a
// missing node computes it and stores it unless another thread is storing it
// at that moment, in which case it uses its own copy of the same values; no
// query waits for another thread. reset() must not run during queries.
class DiskLattice {
 public:
  DiskLattice() = default;

  // Binds to `integrator` (which must have a field and must outlive the
  // queries) and forgets every node, O(1). Nodes are at origin + (k·h, l·h),
  // k, l = 0..⌈extent/h⌉. Allocates only when the lattice has more nodes than
  // any before. Throws InvalidArgument for an integrator without a field or
  // h not finite in [res/4, r_s].
  void reset(const DiskIntegrator& integrator, double spacing);
  bool bound() const { return integrator_ != nullptr; }
  double spacing() const { return h_; }

  // U^lat at (x, y); its gradient into *gx, *gy when both are non-null.
  // Throws InvalidArgument for a non-finite point or before reset().
  double query(double x, double y, double* gx, double* gy) const;

  // Nodes stored since reset(): the distinct nodes the queries needed, each
  // one (R1) + (R2) evaluation; a deterministic count whatever the threads
  // (an evaluation a thread made while another stored the node is not in it).
  long nodes_computed() const;

 private:
  struct Node {
    double f = 0.0, gx = 0.0, gy = 0.0;
    // Valid iff == generation_ (read with acquire, stored with release after
    // f, gx, gy); kStoring while one thread writes them.
    std::uint32_t generation = 0;
  };
  static constexpr std::uint32_t kStoring = 0xFFFFFFFFu;  // never a generation
  Node node(int k, int l) const;

  const DiskIntegrator* integrator_ = nullptr;
  double h_ = 0.0, ox_ = 0.0, oy_ = 0.0;
  int kx_ = 0, ky_ = 0;  // nodes per axis
  std::uint32_t generation_ = 0;
  mutable std::vector<Node> nodes_;
  mutable long computed_ = 0;
};

}  // namespace SPOT_API
