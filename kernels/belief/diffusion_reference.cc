// Gaussian diffusion (include/spot/belief.hpp, docs/model.md B2), the
// definition: the normalised taps in double and the exact truncated
// convolution with a constant border, in plain double-precision C++.
#include <cmath>
#include <cstddef>
#include <vector>

#include "kernels/belief/diffusion_internal.hpp"
#include "spot/belief.hpp"
#include "spot/error.hpp"

namespace spot {

using belief_detail::check_sigma;
using belief_detail::kernel_radius;

std::vector<double> gaussian_taps(double sigma_cells, double truncation_sigmas) {
  check_sigma("gaussian_taps", sigma_cells, truncation_sigmas, 0.0f);
  const int r = kernel_radius(sigma_cells, truncation_sigmas);
  std::vector<double> w(2 * r + 1, 0.0);
  if (r == 0) {
    w[0] = 1.0;
    return w;
  }
  double sum = 0.0;
  for (int m = -r; m <= r; ++m) {
    w[m + r] = std::exp(-0.5 * (m * m) / (sigma_cells * sigma_cells));
    sum += w[m + r];
  }
  for (double& x : w) x /= sum;
  return w;
}

void diffuse_reference(ConstGridView in, GridView out, double sigma_cells, float border,
                       double truncation_sigmas) {
  check_sigma("diffuse_reference", sigma_cells, truncation_sigmas, border);
  if (in.nx() != out.nx() || in.ny() != out.ny()) {
    throw InvalidArgument("diffuse_reference.out: size differs from the input");
  }
  const int nx = in.nx(), ny = in.ny();
  const std::vector<double> w = gaussian_taps(sigma_cells, truncation_sigmas);
  const int r = static_cast<int>(w.size() / 2);
  auto at = [&](int i, int j) -> double {
    return (i < 0 || j < 0 || i >= nx || j >= ny) ? double(border) : double(in(i, j));
  };
  // Horizontal pass into a double buffer covering rows −r..ny+r−1, so the
  // vertical pass sees the (already horizontally filtered) constant border.
  std::vector<double> tmp(static_cast<std::size_t>(nx) * (ny + 2 * r));
  for (int j = -r; j < ny + r; ++j) {
    for (int i = 0; i < nx; ++i) {
      double acc = 0.0;
      for (int m = -r; m <= r; ++m) acc += w[m + r] * at(i + m, j);
      tmp[static_cast<std::size_t>(j + r) * nx + i] = acc;
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      double acc = 0.0;
      for (int m = -r; m <= r; ++m)
        acc += w[m + r] * tmp[static_cast<std::size_t>(j + m + r) * nx + i];
      out(i, j) = static_cast<float>(acc);
    }
  }
}
}  // namespace spot
