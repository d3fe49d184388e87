// The lazily filled Hermite lattice of disk sums (docs/model.md R3): J_v's
// surrogate in the optimizer. The exact values and gradients at the nodes
// come from DiskIntegrator (R1, R2); this file is the cache and the bicubic
// Hermite interpolation.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "spot/error.hpp"
#include "spot/region.hpp"

namespace spot {

void DiskLattice::reset(const DiskIntegrator& integrator, double spacing) {
  if (!integrator.has_field()) {
    throw InvalidArgument("DiskLattice::reset: the integrator has no field (call set_field first)");
  }
  const GridGeometry& g = integrator.geometry();
  const double r = integrator.params().radius;
  if (!std::isfinite(spacing) || spacing < 0.25 * g.resolution || spacing > r) {
    throw InvalidArgument(
        "DiskLattice::reset.spacing: must be finite in [resolution/4, radius] = [" +
        std::to_string(0.25 * g.resolution) + ", " + std::to_string(r) + "] m (got " +
        std::to_string(spacing) + ")");
  }
  integrator_ = &integrator;
  h_ = spacing;
  ox_ = g.origin_x;
  oy_ = g.origin_y;
  kx_ = std::max(2, static_cast<int>(std::ceil(g.nx * g.resolution / h_ - 1e-9)) + 1);
  ky_ = std::max(2, static_cast<int>(std::ceil(g.ny * g.resolution / h_ - 1e-9)) + 1);
  const std::size_t count = static_cast<std::size_t>(kx_) * static_cast<std::size_t>(ky_);
  if (nodes_.size() < count) nodes_.resize(count);
  if (++generation_ == kStoring) {  // wrapped: invalidate every node explicitly
    for (Node& n : nodes_) n.generation = 0;
    generation_ = 1;
  }
  computed_ = 0;
}

long DiskLattice::nodes_computed() const {
  return std::atomic_ref<long>(computed_).load(std::memory_order_relaxed);
}

// Lock-free lazy fill: a ready node is read after an acquire load of its
// generation; a missing one is computed here, then stored by the thread
// that moves its generation to kStoring first (the others keep their copy).
DiskLattice::Node DiskLattice::node(int k, int l) const {
  Node& n = nodes_[static_cast<std::size_t>(l) * static_cast<std::size_t>(kx_) +
                   static_cast<std::size_t>(k)];
  std::atomic_ref<std::uint32_t> generation(n.generation);
  std::uint32_t seen = generation.load(std::memory_order_acquire);
  if (seen == generation_) return n;
  Node fresh;
  const std::array<double, 2> c{ox_ + k * h_, oy_ + l * h_};
  std::array<double, 2> gradient{0.0, 0.0};
  integrator_->evaluate({&c, 1}, {&fresh.f, 1}, {&gradient, 1});
  fresh.gx = gradient[0];
  fresh.gy = gradient[1];
  fresh.generation = generation_;
  if (seen != kStoring &&
      generation.compare_exchange_strong(seen, kStoring, std::memory_order_acquire)) {
    n.f = fresh.f;
    n.gx = fresh.gx;
    n.gy = fresh.gy;
    generation.store(generation_, std::memory_order_release);
    std::atomic_ref<long>(computed_).fetch_add(1, std::memory_order_relaxed);
  }
  return fresh;
}

double DiskLattice::query(double x, double y, double* gx, double* gy) const {
  if (integrator_ == nullptr) throw InvalidArgument("DiskLattice::query: call reset first");
  detail::require_finite("DiskLattice::query", "x", x);
  detail::require_finite("DiskLattice::query", "y", y);
  const bool want_gradient = gx != nullptr && gy != nullptr;
  const double u = (x - ox_) / h_, v = (y - oy_) / h_;
  if (!(u >= 0.0 && u <= kx_ - 1 && v >= 0.0 && v <= ky_ - 1)) {
    // Beyond the window: the exact (R1) and (R2).
    const std::array<double, 2> c{x, y};
    double f = 0.0;
    std::array<double, 2> gradient{0.0, 0.0};
    integrator_->evaluate({&c, 1}, {&f, 1},
                          want_gradient ? std::span<std::array<double, 2>>(&gradient, 1)
                                        : std::span<std::array<double, 2>>());
    if (want_gradient) {
      *gx = gradient[0];
      *gy = gradient[1];
    }
    return f;
  }
  const int i = std::min(static_cast<int>(u), kx_ - 2), j = std::min(static_cast<int>(v), ky_ - 2);
  const double t = u - i, s = v - j;
  // Hermite basis and derivatives in t (a = 0, 1) and s (b = 0, 1).
  const double t2 = t * t, t3 = t2 * t, s2 = s * s, s3 = s2 * s;
  const double Ht[2] = {1.0 - 3.0 * t2 + 2.0 * t3, 3.0 * t2 - 2.0 * t3};
  const double Gt[2] = {t - 2.0 * t2 + t3, t3 - t2};
  const double Hs[2] = {1.0 - 3.0 * s2 + 2.0 * s3, 3.0 * s2 - 2.0 * s3};
  const double Gs[2] = {s - 2.0 * s2 + s3, s3 - s2};
  const double dHt[2] = {6.0 * (t2 - t), 6.0 * (t - t2)};
  const double dGt[2] = {1.0 - 4.0 * t + 3.0 * t2, 3.0 * t2 - 2.0 * t};
  const double dHs[2] = {6.0 * (s2 - s), 6.0 * (s - s2)};
  const double dGs[2] = {1.0 - 4.0 * s + 3.0 * s2, 3.0 * s2 - 2.0 * s};
  double f = 0.0, fu = 0.0, fv = 0.0;  // fu, fv: derivatives in t and s
  for (int b = 0; b < 2; ++b) {
    for (int a = 0; a < 2; ++a) {
      const Node n = node(i + a, j + b);
      const double nx = h_ * n.gx, ny = h_ * n.gy;
      f += n.f * Ht[a] * Hs[b] + nx * Gt[a] * Hs[b] + ny * Ht[a] * Gs[b];
      fu += n.f * dHt[a] * Hs[b] + nx * dGt[a] * Hs[b] + ny * dHt[a] * Gs[b];
      fv += n.f * Ht[a] * dHs[b] + nx * Gt[a] * dHs[b] + ny * Ht[a] * dGs[b];
    }
  }
  if (want_gradient) {
    *gx = fu / h_;
    *gy = fv / h_;
  }
  return f;
}

}  // namespace spot
