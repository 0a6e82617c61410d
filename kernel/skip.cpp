#include "kernel/skip.hpp"

namespace clothsoc::kernel {

bool textbook_collision_needed(const Scene& scene, const float* x, const float* y, const float* z,
                               const float* inv_mass, std::ptrdiff_t count) {
  // The predicates of PbdKernel::collide, vertex by vertex (pinned vertices are
  // never projected). A NaN makes neither predicate true, as in collide().
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    if (inv_mass[i] == 0.0f) {
      continue;
    }
    if (scene.sphere) {
      const auto& sp = *scene.sphere;
      const float ex = x[i] - sp.center[0];
      const float ey = y[i] - sp.center[1];
      const float ez = z[i] - sp.center[2];
      const float d2 = (ex * ex + ey * ey) + ez * ez;
      if (d2 < sp.radius * sp.radius && d2 > 0.0f) {
        return true;
      }
    }
    if (scene.plane) {
      const auto& pl = *scene.plane;
      const float depth = pl.offset - ((pl.normal[0] * x[i] + pl.normal[1] * y[i]) + pl.normal[2] * z[i]);
      if (depth > 0.0f) {
        return true;
      }
    }
  }
  return false;
}

} // namespace clothsoc::kernel
