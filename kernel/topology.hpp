// The cloth's constraints: six passes over the grid in the reference's order,
// grouped into three families (edges, two-apart "bending" edges, diagonals).
#pragma once

#include <array>
#include <cstddef>

namespace clothsoc::kernel {

enum class Family { Edge = 0, Bend = 1, Diagonal = 2 };
inline constexpr int kFamilies = 3;

// Pass p pairs a = (r, c) with b = (r + dr, c + dc) for r in [r0, r1], c in [c0, c1]
// (bounds inclusive, in terms of N via the offsets below), rows outer, columns inner.
struct Pass {
  int dr, dc;
  Family family;
  // First and last row / column of a, relative to 0 and N-1: r in [r_lo, N-1-r_hi].
  int r_lo, r_hi, c_lo, c_hi;
};

// The reference-algorithm.md table, in order.
inline constexpr std::array<Pass, 6> kPasses{{
    {1, 0, Family::Edge, 0, 1, 0, 0},      // 1: (r,c)-(r+1,c)   rows 0..N-2, cols 0..N-1
    {0, 1, Family::Edge, 0, 0, 0, 1},      // 2: (r,c)-(r,c+1)   rows 0..N-1, cols 0..N-2
    {2, 0, Family::Bend, 0, 2, 0, 0},      // 3: (r,c)-(r+2,c)   rows 0..N-3, cols 0..N-1
    {0, 2, Family::Bend, 0, 0, 0, 2},      // 4: (r,c)-(r,c+2)   rows 0..N-1, cols 0..N-3
    {1, 1, Family::Diagonal, 0, 1, 0, 1},  // 5: (r,c)-(r+1,c+1) rows 0..N-2, cols 0..N-2
    {-1, 1, Family::Diagonal, 1, 0, 0, 1}, // 6: (r,c)-(r-1,c+1) rows 1..N-1, cols 0..N-2
}};

// Constraints in pass p for an N x N grid (0 when N is too small for it).
inline std::size_t pass_count(const Pass& p, int n) {
  const int rows = n - p.r_lo - p.r_hi;
  const int cols = n - p.c_lo - p.c_hi;
  return rows > 0 && cols > 0 ? static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) : 0;
}

// 6N^2 - 10N + 2 for N >= 3 (5826 at N = 32).
inline std::size_t constraint_count(int n) {
  std::size_t total = 0;
  for (const Pass& p : kPasses) {
    total += pass_count(p, n);
  }
  return total;
}

// Rest lengths of the three families for a grid whose spacing is c2, computed as
// the reference does: edges c2, two-apart 2*c2, diagonals sqrt(2*c2*c2) in float.
struct RestLengths {
  float edge, bend, diagonal;
  float of(Family f) const { return f == Family::Edge ? edge : f == Family::Bend ? bend : diagonal; }
};

} // namespace clothsoc::kernel
