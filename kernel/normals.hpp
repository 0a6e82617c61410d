// Vertex normals for drawing only (reference-algorithm.md, "Normals (drawing
// only)"): they never feed back into positions. Computed in float exactly as the
// reference writes them, left to right, without contraction.
#pragma once

#include "kernel/rsqrt.hpp"
#include "kernel/state.hpp"

#include <Eigen/Core>

namespace clothsoc::kernel {

struct Normals {
  Eigen::ArrayXf nx, ny, nz; // one per vertex, row-major like State
};

// For each vertex (r, c), n = 0; for each quadrant (dr, dc) in the order (-1,-1),
// (-1,+1), (+1,-1), (+1,+1) whose two neighbours exist, sv = P(r+dr, c) - P(r, c),
// sh = P(r, c+dc) - P(r, c) and n += cross(sv, sh) * (dr*dc) with
// cross = (sv.y*sh.z - sh.y*sv.z, sv.z*sh.x - sh.z*sv.x, sv.x*sh.y - sh.x*sv.y);
// then n = n * rsqrt((n.x*n.x + n.y*n.y) + n.z*n.z). The reference's rsqrt is
// Quake1 (so normals come out up to 0.175 % short); a zero n stays 0 with the
// Quake variants and becomes NaN with Exact (0 * Inf).
Normals compute_normals(const State& s, Rsqrt kind = Rsqrt::Quake1);

} // namespace clothsoc::kernel
