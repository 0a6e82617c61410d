#include "kernel/grid.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace clothsoc::kernel {

namespace {

// make_grid's x of row r.
float grid_x(const Scene& scene, int r) {
  const float half = scene.size * 0.5f;
  const float span = static_cast<float>(scene.n - 1);
  return (static_cast<float>(r) * scene.size) / span - half;
}

} // namespace

State make_grid(const Scene& scene) {
  State s;
  s.resize(scene.n);
  const int n = scene.n;
  const float half = scene.size * 0.5f;
  const float span = static_cast<float>(n - 1);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const Eigen::Index i = static_cast<Eigen::Index>(r) * n + c;
      s.x[i] = grid_x(scene, r);
      s.y[i] = (static_cast<float>(c) * scene.size) / span - half;
      s.z[i] = scene.height;
    }
  }
  return s;
}

RestLengths rest_lengths(const State& initial) {
  if (initial.n < 2) {
    // x[n] is the second row's first vertex: a 1x1 grid has none (take the scene's).
    throw std::invalid_argument("rest_lengths: a " + std::to_string(initial.n) + "x" + std::to_string(initial.n) +
                                " grid has no edge to measure; use rest_lengths(scene)");
  }
  const float c2 = initial.x[initial.n] - initial.x[0];
  return RestLengths{c2, 2.0f * c2, std::sqrt(2.0f * c2 * c2)};
}

} // namespace clothsoc::kernel

namespace clothsoc::kernel {

RestLengths rest_lengths(const Scene& scene) {
  const float c2 = grid_x(scene, 1) - grid_x(scene, 0); // x[n] - x[0] of make_grid(scene)
  return RestLengths{c2, 2.0f * c2, std::sqrt(2.0f * c2 * c2)};
}

} // namespace clothsoc::kernel
