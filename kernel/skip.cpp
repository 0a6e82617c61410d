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
    if (scene.sphere && sphere_contact(*scene.sphere, x[i], y[i], z[i]).inside) {
      return true;
    }
    if (scene.plane && plane_depth(*scene.plane, x[i], y[i], z[i]) > 0.0f) {
      return true;
    }
  }
  return false;
}

} // namespace clothsoc::kernel
