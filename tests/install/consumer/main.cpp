// The install test's consumer: calls real kernels through the installed
// headers and library only, checks their results, prints the version.
// Exit status 0 when every check holds.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <vector>

#include <spot/belief.hpp>
#include <spot/error.hpp>
#include <spot/grid.hpp>
#include <spot/version.hpp>

namespace {

int failures = 0;

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "consumer: FAILED: %s\n", what);
    ++failures;
  }
}

}  // namespace

int main() {
  std::printf("spot %s (headers %s)\n", spot::version(), SPOT_VERSION_STRING);
  check(std::strcmp(spot::version(), SPOT_VERSION_STRING) == 0,
        "library and header versions agree");

  // M_p = prior everywhere but a 16 x 16 block seen empty (0) in the middle.
  const spot::GridGeometry g{
      .origin_x = -3.2, .origin_y = -3.2, .resolution = 0.1, .nx = 64, .ny = 64};
  spot::BeliefParams params;  // Table I defaults: prior 0.2
  spot::Grid potential(g, params.prior);
  for (int j = 24; j < 40; ++j)
    for (int i = 24; i < 40; ++i) potential(i, j) = 0.0f;
  spot::Grid reference(g);

  const double sigma = spot::diffusion_sigma_cells(params, params.dt, g.resolution);
  spot::diffuse_reference(potential.cview(), reference.view(), sigma, params.prior,
                          params.truncation_sigmas);
  spot::GaussianDiffusion diffusion(g.nx, g.ny);
  spot::predict_potential_belief(potential.view(), params, params.dt, diffusion);

  // Prediction spreads the prior back into the seen block, leaves far cells
  // at the prior, and the fast kernel matches the reference (1e-5, belief.hpp).
  double max_error = 0.0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      max_error = std::max(max_error, std::fabs(double(potential(i, j)) - reference(i, j)));
  std::printf(
      "sigma %.3f cells, M_p centre %.6f, corner %.6f, block edge %.6f, max |fast-ref| %.2e\n",
      sigma, potential(32, 32), potential(0, 0), potential(24, 32), max_error);
  check(max_error <= 1e-5, "predict_potential_belief matches diffuse_reference");
  check(std::fabs(potential(0, 0) - params.prior) < 1e-6f, "far cells stay at the prior");
  check(potential(24, 32) > 0.01f && potential(24, 32) < params.prior, "the block's edge fills in");
  check(potential(32, 32) >= 0.0f && potential(32, 32) < potential(24, 32),
        "the centre fills less");

  const std::vector<double> taps = spot::gaussian_taps(sigma, params.truncation_sigmas);
  check(std::fabs(std::accumulate(taps.begin(), taps.end(), 0.0) - 1.0) < 1e-12, "taps sum to 1");

  // spot::InvalidArgument crosses the library boundary and names the field.
  bool caught = false;
  try {
    spot::BeliefParams bad;
    bad.sigma_v = -1.0;
    bad.validate();
  } catch (const spot::InvalidArgument& e) {
    caught = std::strstr(e.what(), "sigma_v") != nullptr;
    std::printf("caught: %s\n", e.what());
  }
  check(caught, "validate() throws spot::InvalidArgument naming sigma_v");

  if (failures == 0) std::printf("consumer: ok\n");
  return failures == 0 ? 0 : 1;
}
