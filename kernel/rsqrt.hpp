// Reciprocal square roots used by the cloth kernels. The paper's reference uses
// the Quake approximation with one Newton step; textbook scenes may pick the
// exact 1/sqrt or the approximation with 0, 1 or 2 Newton steps.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace clothsoc::kernel {

enum class Rsqrt { Exact, Quake0, Quake1, Quake2 };

// The reference's rsqrt, bit for bit: 32-bit integer reinterpretation (the
// original used `long`, 64 bits on LP64: undefined behaviour), arithmetic
// shift, and one Newton step evaluated as y * (1.5f - ((x2 * y) * y)).
inline float rsqrt_quake_estimate(float n) {
  return std::bit_cast<float>(0x5f3759df - (std::bit_cast<std::int32_t>(n) >> 1));
}

// The spec's rsqrt (one Newton step); loop-free so that it vectorises.
inline float rsqrt_quake(float n) {
  const float x2 = n * 0.5f;
  const float y = rsqrt_quake_estimate(n);
  return y * (1.5f - ((x2 * y) * y));
}

inline float rsqrt_quake(float n, int newton_steps) {
  const float x2 = n * 0.5f;
  float y = rsqrt_quake_estimate(n);
  for (int s = 0; s < newton_steps; ++s) {
    y = y * (1.5f - ((x2 * y) * y));
  }
  return y;
}

inline float rsqrt_exact(float n) {
  return 1.0f / std::sqrt(n);
}

inline float rsqrt(Rsqrt kind, float n) {
  switch (kind) {
  case Rsqrt::Exact:
    return rsqrt_exact(n);
  case Rsqrt::Quake0:
    return rsqrt_quake(n, 0);
  case Rsqrt::Quake1:
    return rsqrt_quake(n, 1);
  case Rsqrt::Quake2:
    return rsqrt_quake(n, 2);
  }
  return rsqrt_exact(n);
}

} // namespace clothsoc::kernel
