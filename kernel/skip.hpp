// Exact tests for skipping a collision stage: they say a stage has no effect,
// so skipping it leaves the result bit-identical (tested).
//
// The paper's collision projects a vertex when !(rsqrt_quake(|p|^2) < 1). For
// every |p|^2 >= 1 the Quake estimate with one Newton step is below 1 (it
// approaches 1/sqrt from below; a test checks every float in [1, 16), and the
// estimate's relative error repeats every two octaves), so a vertex with
// |p|^2 >= 1 is never projected, and a cloth whose smallest |p|^2 is >= 1
// needs no collision stage. The textbook colliders' own predicates are used
// as they are (a sphere projects d^2 < r^2 with d^2 > 0, a plane depth > 0).
// In hardware the test is a min-reduction over the positions, one compare a
// vertex at II=1; on the CPU it costs about what the collision test itself
// does, so culling saves hardware cycles, not CPU time.
#pragma once

#include "kernel/rsqrt.hpp"
#include "kernel/scene.hpp"

#include <cstddef>

namespace clothsoc::kernel {

// The smallest |p|^2 over count vertices.
inline float min_norm2(const float* __restrict x, const float* __restrict y, const float* __restrict z,
                       std::ptrdiff_t count) {
  float m = 3.4e38f;
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    const float n2 = (x[i] * x[i] + y[i] * y[i]) + z[i] * z[i];
    m = (n2 < m || n2 != n2) ? n2 : m; // a NaN sticks: its collision is not a no-op
  }
  return m;
}

// Whether the paper's unit-sphere collision can move any of these vertices.
inline bool reference_collision_needed(const float* x, const float* y, const float* z, std::ptrdiff_t count) {
  return count > 0 && !(min_norm2(x, y, z, count) >= 1.0f);
}

// The textbook colliders' contact tests, as PbdKernel::collide projects them:
// a sphere pushes a point out when 0 < d^2 < r^2, a plane when depth > 0.
struct SphereContact {
  float ex, ey, ez, d2; // the point relative to the centre, and its squared distance
  bool inside;
};
inline SphereContact sphere_contact(const SphereCollider& sp, float x, float y, float z) {
  SphereContact c;
  c.ex = x - sp.center[0];
  c.ey = y - sp.center[1];
  c.ez = z - sp.center[2];
  c.d2 = (c.ex * c.ex + c.ey * c.ey) + c.ez * c.ez;
  c.inside = c.d2 < sp.radius * sp.radius && c.d2 > 0.0f;
  return c;
}
inline float plane_depth(const PlaneCollider& pl, float x, float y, float z) {
  return pl.offset - ((pl.normal[0] * x + pl.normal[1] * y) + pl.normal[2] * z);
}

// Whether a textbook scene's colliders can move any vertex with inverse mass > 0.
bool textbook_collision_needed(const Scene& scene, const float* x, const float* y, const float* z,
                               const float* inv_mass, std::ptrdiff_t count);

} // namespace clothsoc::kernel
