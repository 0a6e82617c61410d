#include "kernel/normals.hpp"

#include <array>

namespace clothsoc::kernel {

Normals compute_normals(const State& s, Rsqrt kind) {
  const int n = s.n;
  const Eigen::Index count = n > 0 ? static_cast<Eigen::Index>(n) * n : 0;
  Normals out;
  out.nx.setZero(count);
  out.ny.setZero(count);
  out.nz.setZero(count);
  constexpr std::array<std::array<int, 2>, 4> quadrants{{{-1, -1}, {-1, 1}, {1, -1}, {1, 1}}};
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const Eigen::Index i = static_cast<Eigen::Index>(r) * n + c;
      float nx = 0.0f, ny = 0.0f, nz = 0.0f;
      for (const auto& [dr, dc] : quadrants) {
        const int rv = r + dr, ch = c + dc;
        if (rv < 0 || rv >= n || ch < 0 || ch >= n) {
          continue;
        }
        const Eigen::Index v = static_cast<Eigen::Index>(rv) * n + c; // P(r+dr, c)
        const Eigen::Index h = static_cast<Eigen::Index>(r) * n + ch; // P(r, c+dc)
        const float svx = s.x[v] - s.x[i], svy = s.y[v] - s.y[i], svz = s.z[v] - s.z[i];
        const float shx = s.x[h] - s.x[i], shy = s.y[h] - s.y[i], shz = s.z[h] - s.z[i];
        const float sign = static_cast<float>(dr * dc);
        nx = nx + (svy * shz - shy * svz) * sign;
        ny = ny + (svz * shx - shz * svx) * sign;
        nz = nz + (svx * shy - shx * svy) * sign;
      }
      const float inv = rsqrt(kind, (nx * nx + ny * ny) + nz * nz);
      out.nx[i] = nx * inv;
      out.ny[i] = ny * inv;
      out.nz[i] = nz * inv;
    }
  }
  return out;
}

} // namespace clothsoc::kernel
