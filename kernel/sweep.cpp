#include "kernel/sweep.hpp"

#include "kernel/pbd.hpp"

#include <algorithm>
#include <barrier>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace clothsoc::kernel {

namespace {

// Sixteen lanes: one AVX-512 register with -march=native on this machine; GCC's
// generic vectors lower to narrower units (or scalars) elsewhere, with the same
// IEEE operations per lane, so the bits do not depend on the target.
constexpr int kLanes = 16;
using V = float __attribute__((vector_size(64)));
using VI = std::int32_t __attribute__((vector_size(64)));
using Mask = unsigned; // member lanes, bit i for lane i
constexpr Mask kAll = 0xFFFFu;

inline V vload(const float* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void vstore(float* p, V v) {
  std::memcpy(p, &v, sizeof v);
}
// Loads only the lanes in m (the others 0): a chunk at a row's end may reach past the array.
inline V vload(const float* p, Mask m) {
#if defined(__AVX512F__)
  return reinterpret_cast<V>(_mm512_mask_loadu_ps(_mm512_setzero_ps(), static_cast<__mmask16>(m), p));
#else
  V v{};
  for (int i = 0; i < kLanes; ++i) {
    if ((m >> i) & 1u) {
      v[i] = p[i];
    }
  }
  return v;
#endif
}
inline void vstore(float* p, V v, Mask m) {
#if defined(__AVX512F__)
  _mm512_mask_storeu_ps(p, static_cast<__mmask16>(m), reinterpret_cast<__m512>(v));
#else
  for (int i = 0; i < kLanes; ++i) {
    if ((m >> i) & 1u) {
      p[i] = v[i];
    }
  }
#endif
}

inline V vsqrt(V n) {
#if defined(__AVX512F__)
  const __m512 v = reinterpret_cast<__m512>(n); // IEEE, as std::sqrt (the masked form: GCC 12 warns on the plain one)
  return reinterpret_cast<V>(_mm512_mask_sqrt_ps(v, static_cast<__mmask16>(kAll), v));
#else
  V r;
  for (int i = 0; i < kLanes; ++i) {
    r[i] = std::sqrt(n[i]);
  }
  return r;
#endif
}

// The same operations for one lane (float, bool) and sixteen (V, VI).
inline bool lor(bool a, bool b) {
  return a || b;
}
inline VI lor(VI a, VI b) {
  return a | b;
}
inline bool land(bool a, bool b) {
  return a && b;
}
inline VI land(VI a, VI b) {
  return a & b;
}
inline bool lnot(bool a) {
  return !a;
}
inline VI lnot(VI a) {
  return ~a;
}
inline float sel(bool m, float a, float b) {
  return m ? a : b;
}
inline V sel(VI m, V a, V b) {
  return m ? a : b;
}
inline bool is_inf(float v) {
  return std::isinf(v);
}
inline VI is_inf(V v) {
  return (std::bit_cast<VI>(v) & 0x7fffffff) == 0x7f800000;
}
inline float sqrt_of(float v) {
  return std::sqrt(v);
}
inline V sqrt_of(V v) {
  return vsqrt(v);
}
inline std::int32_t bits_of(float v) {
  return std::bit_cast<std::int32_t>(v);
}
inline VI bits_of(V v) {
  return std::bit_cast<VI>(v);
}
inline float from_bits(std::int32_t v) {
  return std::bit_cast<float>(v);
}
inline V from_bits(VI v) {
  return std::bit_cast<V>(v);
}

// rsqrt(kind, n) of kernel/rsqrt.hpp, the kind fixed at compile time.
template <Rsqrt K, class T> inline T rsq(T n) {
  if constexpr (K == Rsqrt::Exact) {
    return 1.0f / sqrt_of(n);
  } else {
    constexpr int steps = K == Rsqrt::Quake0 ? 0 : K == Rsqrt::Quake1 ? 1 : 2;
    const T x2 = n * 0.5f;
    T y = from_bits(0x5f3759df - (bits_of(n) >> 1));
    for (int s = 0; s < steps; ++s) {
      y = y * (1.5f - ((x2 * y) * y));
    }
    return y;
  }
}

struct Lanes {
  float rest;
  float at; // XPBD alpha~ of the pass's family (Xpbd only)
  float scale;
  bool guard;
  bool unit; // every inverse mass 0 or 1 (Params::unit_masses)
};

// The paper's relax factor of PbdKernel::reference_frame: the move is d f.
template <Rsqrt K, class T> inline T reference_factor(T n2, const Lanes& l) {
  const T inv = rsq<K>(n2);
  T f = (1.0f - l.rest * inv) * l.scale;
  if (l.guard) {
    f = sel(land(lnot(n2 > 0.0f), is_inf(inv)), T{} + 0.0f, f);
  }
  return f;
}

// correction() / correction_xpbd() of pbd.cpp, before any relaxation: vertex a
// moves by -(w_a f) d, b by (w_b f) d. Xpbd sets `length`, |d| (0 where f is 0).
template <Rsqrt K, bool Xpbd, class T> inline T pbd_factor(T n2, T wsum, T lam, const Lanes& l, T& length) {
  auto zero = wsum == 0.0f;
  if (l.guard) {
    zero = lor(zero, lnot(n2 > 0.0f));
  }
  if constexpr (Xpbd) {
    const T inv = rsq<K>(n2);
    length = sel(zero, T{} + 0.0f, n2 * inv);
    return sel(zero, T{} + 0.0f, (1.0f - (l.rest - l.at * lam) * inv) / (wsum + l.at));
  } else {
    const T num = 1.0f - l.rest * rsq<K>(n2);
    if (l.unit) {
      // w_a + w_b is 1 or 2 (0 is masked): / 1 and / 2 are * 1 and * 0.5, the
      // same real quotient rounded once, so the same bits, without a division.
      return sel(zero, T{} + 0.0f, num * sel(wsum == 2.0f, T{} + 0.5f, T{} + 1.0f));
    }
    return sel(zero, T{} + 0.0f, num / wsum);
  }
}

// One constraint (T = float) or sixteen (T = V), as PbdKernel's scalar loops do it.
// Ones (PBD only): both ends' inverse masses are 1 and the scale is 1, so wa and
// wb are not read: w_a + w_b = 2 (never 0), / 2 is * 0.5, and the products by
// the scale and by w_a, w_b are products by 1, which change no bits.
template <InPlaceSweep::Rule R, Rsqrt K, bool Xpbd, class T, bool Ones = false>
inline void project(T& xa, T& ya, T& za, T& xb, T& yb, T& zb, T wa, T wb, T& lam, const Lanes& l) {
  const T ddx = xa - xb;
  const T ddy = ya - yb;
  const T ddz = za - zb;
  const T n2 = (ddx * ddx + ddy * ddy) + ddz * ddz;
  if constexpr (Ones) {
    static_assert(R == InPlaceSweep::Rule::Pbd && !Xpbd);
    const T num = (1.0f - l.rest * rsq<K>(n2)) * 0.5f;
    const T f = l.guard ? sel(lnot(n2 > 0.0f), T{} + 0.0f, num) : num;
    xa = xa - f * ddx;
    ya = ya - f * ddy;
    za = za - f * ddz;
    xb = xb + f * ddx;
    yb = yb + f * ddy;
    zb = zb + f * ddz;
  } else if constexpr (R == InPlaceSweep::Rule::Reference) {
    const T f = reference_factor<K>(n2, l);
    xa = xa - ddx * f;
    ya = ya - ddy * f;
    za = za - ddz * f;
    xb = xb + ddx * f;
    yb = yb + ddy * f;
    zb = zb + ddz * f;
  } else {
    // project_in_place: the relaxation scales f, and with it the multiplier's step.
    T length{};
    const T f = l.scale * pbd_factor<K, Xpbd>(n2, wa + wb, lam, l, length);
    if constexpr (Xpbd) {
      lam = lam - f * length;
    }
    xa = xa - wa * f * ddx;
    ya = ya - wa * f * ddy;
    za = za - wa * f * ddz;
    xb = xb + wb * f * ddx;
    yb = yb + wb * f * ddy;
    zb = zb + wb * f * ddz;
  }
}

} // namespace

InPlaceSweep::InPlaceSweep(int n, Solver solver, const RestLengths& rest, int threads) : n_(n) {
  if (solver != Solver::GaussSeidel && solver != Solver::ColoredGaussSeidel) {
    throw std::invalid_argument("InPlaceSweep: an in-place order is needed");
  }
  if (threads < 1) {
    throw std::invalid_argument("InPlaceSweep: threads must be >= 1, got " + std::to_string(threads));
  }
  if (solver == Solver::ColoredGaussSeidel) {
    threads_ = std::max(1, std::min(threads, n));
  }
  std::size_t offset = 0;
  for (std::size_t pi = 0; pi < kPasses.size(); ++pi) {
    rest_[pi] = rest.of(kPasses[pi].family);
    pass_offset_[pi] = offset;
    offset += pass_count(kPasses[pi], n);
  }
  struct Keyed {
    int step, group;
    Segment seg;
  };
  std::vector<Keyed> keyed;
  if (solver == Solver::GaussSeidel) {
    // Blocks of 16 rows, pass pi's block b at step b + 2 pi: two constraints that
    // share a vertex are at most 3 rows apart, so their blocks at most 1 apart,
    // and the earlier pass's block comes at a strictly earlier step.
    for (int pi = 0; pi < 6; ++pi) {
      const Pass& ps = kPasses[static_cast<std::size_t>(pi)];
      if (ps.c_lo > n - 1 - ps.c_hi) {
        continue;
      }
      for (int q = ps.r_lo; q <= n - 1 - ps.r_hi; ++q) {
        Segment s{};
        s.pass = static_cast<std::int16_t>(pi);
        s.q = q;
        s.c0 = ps.c_lo;
        s.c1 = n - ps.c_hi;
        s.mask = -1;
        if (ps.dr == 0) {
          // Passes 2 and 4 chain along the row, but rows are independent: two
          // blocks' rows run as the lanes of two chains (chain_rows), at the first
          // block's step. The second block is one step early, which the lag of 2
          // allows: the block of the pass before that shares its vertices, b + 2,
          // comes at the same step and runs first; those of the passes after come
          // at least 2 steps later.
          const int first_block = q / kLanes / 2 * 2;
          const int last = std::min(n - 1 - ps.r_hi, (first_block + 2) * kLanes - 1);
          s.chain = static_cast<std::uint8_t>(last - q + 1);
          keyed.push_back({first_block + 2 * pi, pi, s});
          q = last;
          continue;
        }
        keyed.push_back({q / kLanes + 2 * pi, pi, s});
      }
    }
  } else {
    const std::vector<Constraint> cs = grid_constraints(n, rest);
    const std::vector<int> color = color_constraints(cs, n * n, &colors_);
    std::size_t k = 0;
    for (int pi = 0; pi < 6; ++pi) {
      const Pass& ps = kPasses[static_cast<std::size_t>(pi)];
      const int cols = n - ps.c_lo - ps.c_hi;
      for (int q = ps.r_lo; q <= n - 1 - ps.r_hi && cols > 0; ++q, k += static_cast<std::size_t>(cols)) {
        int lo = color[k], hi = color[k];
        for (int c = 0; c < cols; ++c) {
          lo = std::min(lo, color[k + static_cast<std::size_t>(c)]);
          hi = std::max(hi, color[k + static_cast<std::size_t>(c)]);
        }
        for (int g = lo; g <= hi; ++g) {
          int first = -1, last = -1, members = 0;
          for (int c = 0; c < cols; ++c) {
            if (color[k + static_cast<std::size_t>(c)] == g) {
              first = first < 0 ? c : first;
              last = c;
              ++members;
            }
          }
          if (members == 0) {
            continue;
          }
          if (ps.dr == 0) {
            // Passes 2 and 4: the colours alternate along the row (every other
            // constraint, or two in four). Where 16 members' a and b ends tile 32
            // columns, they run as one pair segment (pair_row), the rest as below.
            const int dc = ps.dc;
            int c = first;
            const auto tiles = [&](int cb) {
              for (int j = 0; j < 2 * kLanes; ++j) {
                if (j % (2 * dc) < dc && color[k + static_cast<std::size_t>(cb + j)] != g) {
                  return false;
                }
              }
              return true;
            };
            while (c + 2 * kLanes - dc <= cols && tiles(c)) {
              c += 2 * kLanes;
            }
            if (c > first) {
              Segment s{};
              s.pass = static_cast<std::int16_t>(pi);
              s.pair = 1;
              s.q = q;
              s.c0 = ps.c_lo + first;
              s.c1 = ps.c_lo + c;
              keyed.push_back({q + 3 * g, g, s});
              first = -1;
              members = 0;
              for (int cc = c; cc <= last; ++cc) {
                if (color[k + static_cast<std::size_t>(cc)] == g) {
                  first = first < 0 ? cc : first;
                  ++members;
                }
              }
              if (members == 0) {
                continue;
              }
            }
          }
          Segment s{};
          s.pass = static_cast<std::int16_t>(pi);
          s.scalar = 0;
          s.q = q;
          s.c0 = ps.c_lo + first;
          s.c1 = ps.c_lo + last + 1;
          if (members == last - first + 1 && ps.dr != 0) {
            s.mask = -1;
          } else {
            s.mask = static_cast<std::int32_t>(masks_.size());
            for (int c = first; c <= last; c += kLanes) {
              std::uint16_t m = 0;
              for (int i = 0; i < kLanes && c + i <= last; ++i) {
                if (color[k + static_cast<std::size_t>(c + i)] == g) {
                  m = static_cast<std::uint16_t>(m | (1u << i));
                }
              }
              masks_.push_back(m);
            }
          }
          // 3 rows a colour, as for the passes: with 2 the pass-6 constraint of row
          // v+1 may run before the pass-3 constraint of row v-2 of the next colour
          // (both end on row v); the greedy colouring does that at n = 6 and 10.
          keyed.push_back({q + 3 * g, g, s});
        }
      }
    }
  }
  std::stable_sort(keyed.begin(), keyed.end(), [](const Keyed& l, const Keyed& r) {
    return l.step != r.step ? l.step < r.step : l.group < r.group;
  });
  segments_.reserve(keyed.size());
  for (const Keyed& kd : keyed) {
    segments_.push_back(kd.seg);
  }
  if (threads_ > 1) {
    std::stable_sort(keyed.begin(), keyed.end(), [](const Keyed& l, const Keyed& r) {
      return l.group != r.group ? l.group < r.group : l.seg.q < r.seg.q;
    });
    by_color_.reserve(keyed.size());
    for (const Keyed& kd : keyed) {
      by_color_.push_back(kd.seg);
    }
    // Bands of whole rows of vertex a, as ReferenceKernel splits them.
    band_.push_back(0);
    std::size_t k = 0;
    for (int g = 0; g < colors_; ++g) {
      for (int w = 0; w < threads_; ++w) {
        const int r1 = static_cast<int>(static_cast<long long>(n) * (w + 1) / threads_);
        while (k < keyed.size() && keyed[k].group == g && keyed[k].seg.q < r1) {
          ++k;
        }
        band_.push_back(k);
      }
    }
    if (k != keyed.size()) {
      throw std::logic_error("InPlaceSweep: a segment outside the colours' bands");
    }
  }
}

std::size_t InPlaceSweep::grid_index(int pass, int q, int c) const {
  const Pass& ps = kPasses[static_cast<std::size_t>(pass)];
  const auto cols = static_cast<std::size_t>(n_ - ps.c_lo - ps.c_hi);
  return pass_offset_[static_cast<std::size_t>(pass)] + static_cast<std::size_t>(q - ps.r_lo) * cols +
         static_cast<std::size_t>(c - ps.c_lo);
}

namespace {

template <InPlaceSweep::Rule R, Rsqrt K, bool Xpbd>
void scalar_row(float* x, float* y, float* z, const float* w, float* lam, std::ptrdiff_t ao, std::ptrdiff_t bo, int c0,
                int c1, const Lanes& l) {
  for (int c = c0; c < c1; ++c) {
    const std::ptrdiff_t a = ao + c;
    const std::ptrdiff_t b = bo + c;
    float dummy = 0.0f;
    float& lm = Xpbd ? lam[c] : dummy;
    const float wa = R == InPlaceSweep::Rule::Pbd ? w[a] : 0.0f;
    const float wb = R == InPlaceSweep::Rule::Pbd ? w[b] : 0.0f;
    project<R, K, Xpbd>(x[a], y[a], z[a], x[b], y[b], z[b], wa, wb, lm, l);
  }
}

template <InPlaceSweep::Rule R, Rsqrt K, bool Xpbd, bool Ones = false>
void vector_row(float* x, float* y, float* z, const float* w, float* lam, std::ptrdiff_t ao, std::ptrdiff_t bo, int c0,
                int c1, const std::uint16_t* masks, bool full_stores, const Lanes& l) {
  for (int c = c0, chunk = 0; c < c1; c += kLanes, ++chunk) {
    Mask m = masks != nullptr ? masks[chunk] : kAll;
    const bool whole = c1 - c >= kLanes;
    if (!whole) {
      m &= (1u << (c1 - c)) - 1u;
    }
    if (m == 0) {
      continue;
    }
    const std::ptrdiff_t a = ao + c;
    const std::ptrdiff_t b = bo + c;
    V xa, ya, za, xb, yb, zb, wa{}, wb{}, lm{};
    // Only member lanes are read unless all are members: with threads another
    // band may be writing a vertex in a lane this colour does not touch.
    if (m == kAll) {
      xa = vload(x + a), ya = vload(y + a), za = vload(z + a);
      xb = vload(x + b), yb = vload(y + b), zb = vload(z + b);
      if constexpr (R == InPlaceSweep::Rule::Pbd && !Ones) {
        wa = vload(w + a), wb = vload(w + b);
      }
      if constexpr (Xpbd) {
        lm = vload(lam + c);
      }
    } else {
      xa = vload(x + a, m), ya = vload(y + a, m), za = vload(z + a, m);
      xb = vload(x + b, m), yb = vload(y + b, m), zb = vload(z + b, m);
      if constexpr (R == InPlaceSweep::Rule::Pbd && !Ones) {
        wa = vload(w + a, m), wb = vload(w + b, m);
      }
      if constexpr (Xpbd) {
        lm = vload(lam + c, m);
      }
    }
    project<R, K, Xpbd, V, Ones>(xa, ya, za, xb, yb, zb, wa, wb, lm, l);
    // Vertex a's lanes first, then b's: in passes 2 and 4 they share the row (the
    // masks keep them apart: a colour never holds both ends of a pair's neighbour).
    if (full_stores && m == kAll) {
      vstore(x + a, xa), vstore(y + a, ya), vstore(z + a, za);
      vstore(x + b, xb), vstore(y + b, yb), vstore(z + b, zb);
      if constexpr (Xpbd) {
        vstore(lam + c, lm);
      }
    } else {
      vstore(x + a, xa, m), vstore(y + a, ya, m), vstore(z + a, za, m);
      vstore(x + b, xb, m), vstore(y + b, yb, m), vstore(z + b, zb, m);
      if constexpr (Xpbd) {
        vstore(lam + c, lm, m);
      }
    }
  }
}

// The lanes of a pair segment of pass 2 (Dc = 1) or 4 (Dc = 2): 16 constraints
// whose vertices a and b = a + Dc tile the 32 columns [c, c + 32); constraint j
// has a at column c + kA[j] (the columns whose offset mod 2 Dc is below Dc).
template <int Dc> struct PairLanes {
  VI a, b;           // the window's lanes of the constraints' a and b ends
  VI back_lo;        // for each lane of the window's first half: its a (0..15) or b (16..31) lane
  VI back_hi;        // the same for the second half
  Mask a_lo, a_hi;   // the a lanes in each half (the multipliers' columns)
  VI lam_lo, lam_hi; // constraint j's multiplier back to its lane in each half
  PairLanes() : a{}, b{}, back_lo{}, back_hi{}, a_lo(0), a_hi(0), lam_lo{}, lam_hi{} {
    int k = 0;
    for (int w = 0; w < 2 * kLanes; ++w) {
      if (w % (2 * Dc) < Dc) {
        a[k] = w;
        b[k] = w + Dc;
        ++k;
      }
    }
    // The inverse maps, lane by lane.
    for (int j = 0; j < kLanes; ++j) {
      const int wa = a[j], wb = b[j];
      (wa < kLanes ? back_lo[wa] : back_hi[wa - kLanes]) = j;
      (wb < kLanes ? back_lo[wb] : back_hi[wb - kLanes]) = kLanes + j;
      if (wa < kLanes) {
        a_lo |= 1u << wa;
        lam_lo[wa] = j;
      } else {
        a_hi |= 1u << (wa - kLanes);
        lam_hi[wa - kLanes] = j;
      }
    }
  }
};

inline V perm2(V lo, V hi, VI idx) {
  return __builtin_shuffle(lo, hi, idx);
}

template <InPlaceSweep::Rule R, Rsqrt K, bool Xpbd, int Dc, bool Ones = false>
void pair_row(float* x, float* y, float* z, const float* w, float* lam, std::ptrdiff_t ao, int c0, int c1,
              const Lanes& l) {
  static const PairLanes<Dc> pl;
  float* pos[3] = {x, y, z};
  for (int c = c0; c < c1; c += 2 * kLanes) {
    float* base[3] = {pos[0] + ao + c, pos[1] + ao + c, pos[2] + ao + c};
    V va[3], vb[3];
    for (int d = 0; d < 3; ++d) {
      const V lo = vload(base[d]);
      const V hi = vload(base[d] + kLanes);
      va[d] = perm2(lo, hi, pl.a);
      vb[d] = perm2(lo, hi, pl.b);
    }
    V wa{}, wb{}, lm{};
    if constexpr (R == InPlaceSweep::Rule::Pbd && !Ones) {
      const V lo = vload(w + ao + c);
      const V hi = vload(w + ao + c + kLanes);
      wa = perm2(lo, hi, pl.a);
      wb = perm2(lo, hi, pl.b);
    }
    if constexpr (Xpbd) {
      lm = perm2(vload(lam + c, pl.a_lo), vload(lam + c + kLanes, pl.a_hi), pl.a);
    }
    project<R, K, Xpbd, V, Ones>(va[0], va[1], va[2], vb[0], vb[1], vb[2], wa, wb, lm, l);
    for (int d = 0; d < 3; ++d) {
      vstore(base[d], perm2(va[d], vb[d], pl.back_lo));
      vstore(base[d] + kLanes, perm2(va[d], vb[d], pl.back_hi));
    }
    if constexpr (Xpbd) {
      vstore(lam + c, perm2(lm, lm, pl.lam_lo), pl.a_lo);
      vstore(lam + c + kLanes, perm2(lm, lm, pl.lam_hi), pl.a_hi);
    }
  }
}

// A 16 x 16 transpose in registers: four rounds of swapping the off-diagonal
// blocks of 8, 4, 2 and 1 lanes between vectors i and i + b (bit b of the row
// index trades places with bit b of the column index).
constexpr VI kSwapA8 = {0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23};
constexpr VI kSwapB8 = {8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31};
constexpr VI kSwapA4 = {0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27};
constexpr VI kSwapB4 = {4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31};
constexpr VI kSwapA2 = {0, 1, 16, 17, 4, 5, 20, 21, 8, 9, 24, 25, 12, 13, 28, 29};
constexpr VI kSwapB2 = {2, 3, 18, 19, 6, 7, 22, 23, 10, 11, 26, 27, 14, 15, 30, 31};
constexpr VI kSwapA1 = {0, 16, 2, 18, 4, 20, 6, 22, 8, 24, 10, 26, 12, 28, 14, 30};
constexpr VI kSwapB1 = {1, 17, 3, 19, 5, 21, 7, 23, 9, 25, 11, 27, 13, 29, 15, 31};

template <int B> inline void swap_blocks(V* r, VI ma, VI mb) {
  for (int i = 0; i < kLanes; ++i) {
    if ((i & B) == 0) {
      const V a = r[i];
      const V b = r[i | B];
      r[i] = __builtin_shuffle(a, b, ma);
      r[i | B] = __builtin_shuffle(a, b, mb);
    }
  }
}
inline void transpose16(V* r) {
  swap_blocks<8>(r, kSwapA8, kSwapB8);
  swap_blocks<4>(r, kSwapA4, kSwapB4);
  swap_blocks<2>(r, kSwapA2, kSwapB2);
  swap_blocks<1>(r, kSwapA1, kSwapB1);
}

// Columns c0 .. c0 + 15 (those in cm) of rows 0 .. 15 (those in rm) of an array
// whose rows are `stride` apart, as 16 vectors a column each (lane = row).
inline void load_tile(const float* base, std::ptrdiff_t stride, int c0, Mask cm, Mask rm, V* out) {
  for (int i = 0; i < kLanes; ++i) {
    out[i] = (rm >> i) & 1u ? vload(base + i * stride + c0, cm) : V{};
  }
  transpose16(out);
}
inline void store_tile(float* base, std::ptrdiff_t stride, int c0, Mask cm, Mask rm, const V* in) {
  V r[kLanes];
  for (int i = 0; i < kLanes; ++i) {
    r[i] = in[i];
  }
  transpose16(r);
  for (int i = 0; i < kLanes; ++i) {
    if ((rm >> i) & 1u) {
      vstore(base + i * stride + c0, r[i], cm);
    }
  }
}

// Gauss-Seidel's pass 2 (Dc = 1) or 4 (Dc = 2) on `rows` consecutive rows from
// q0 at once, a lane a row: constraint c of every row, then c + 1, as each row's
// own order. The rows are read and written 16 columns at a time, transposed in
// registers, so that each step works on whole columns; vertex c is final once
// constraint c has run (c - Dc moved it before, as b).
template <InPlaceSweep::Rule R, Rsqrt K, bool Xpbd, int Dc, bool Ones = false>
void chain_rows(float* x, float* y, float* z, const float* w, float* lam, int n, std::ptrdiff_t stride, int q0,
                int rows, int cols, const Lanes& l) {
  // Two sets of 16 rows, two chains independent of each other in flight.
  constexpr int kSets = 2;
  Mask rm[kSets];
  float* pos[kSets][3];
  const float* wr[kSets];
  float* lr[kSets];
  for (int k = 0; k < kSets; ++k) {
    const int r = rows - k * kLanes;
    rm[k] = r >= kLanes ? kAll : r <= 0 ? 0u : (1u << r) - 1u;
    const std::ptrdiff_t ro = static_cast<std::ptrdiff_t>(q0 + k * kLanes) * stride;
    pos[k][0] = x + ro;
    pos[k][1] = y + ro;
    pos[k][2] = z + ro;
    wr[k] = w != nullptr ? w + ro : nullptr;
    lr[k] = lam != nullptr ? lam + static_cast<std::ptrdiff_t>(k * kLanes) * cols : nullptr;
  }
  const int sets = rm[1] != 0 ? 2 : 1;
  const auto cols_in = [](int c0, int end) {
    return end - c0 >= kLanes ? kAll : end <= c0 ? 0u : (1u << (end - c0)) - 1u;
  };
  // Per set, columns [16t, 16t + 32): this tile and the next.
  V v[kSets][3][2 * kLanes] = {}, vw[kSets][2 * kLanes] = {}, vl[kSets][2 * kLanes] = {};
  const auto fetch = [&](int t, int half) {
    const int c0 = t * kLanes;
    const Mask cm = cols_in(c0, n);
    for (int k = 0; k < sets; ++k) {
      for (int d = 0; d < 3; ++d) {
        load_tile(pos[k][d], stride, c0, cm, rm[k], v[k][d] + half * kLanes);
      }
      if constexpr (R == InPlaceSweep::Rule::Pbd && !Ones) {
        load_tile(wr[k], stride, c0, cm, rm[k], vw[k] + half * kLanes);
      }
      if constexpr (Xpbd) {
        load_tile(lr[k], cols, c0, cols_in(c0, cols), rm[k], vl[k] + half * kLanes);
      }
    }
  };
  const int tiles = (n + kLanes - 1) / kLanes;
  fetch(0, 0);
  if (tiles > 1) {
    fetch(1, 1);
  }
  for (int t = 0; t < tiles; ++t) {
    const int c0 = t * kLanes;
#pragma GCC unroll 16
    for (int j = 0; j < kLanes; ++j) {
      if (c0 + j < cols) {
        for (int k = 0; k < sets; ++k) {
          V dummy{};
          V& lm = Xpbd ? vl[k][j] : dummy;
          const V wa = R == InPlaceSweep::Rule::Pbd ? vw[k][j] : V{};
          const V wb = R == InPlaceSweep::Rule::Pbd ? vw[k][j + Dc] : V{};
          project<R, K, Xpbd, V, Ones>(v[k][0][j], v[k][1][j], v[k][2][j], v[k][0][j + Dc], v[k][1][j + Dc],
                                       v[k][2][j + Dc], wa, wb, lm, l);
        }
      }
    }
    const Mask cm = cols_in(c0, n);
    for (int k = 0; k < sets; ++k) {
      for (int d = 0; d < 3; ++d) {
        store_tile(pos[k][d], stride, c0, cm, rm[k], v[k][d]);
      }
      if constexpr (Xpbd) {
        store_tile(lr[k], cols, c0, cols_in(c0, cols), rm[k], vl[k]);
      }
      // The next tile moves down; the one after it is read.
      for (int j = 0; j < kLanes; ++j) {
        for (int d = 0; d < 3; ++d) {
          v[k][d][j] = v[k][d][j + kLanes];
        }
        if constexpr (!Ones) {
          vw[k][j] = vw[k][j + kLanes];
        }
        if constexpr (Xpbd) {
          vl[k][j] = vl[k][j + kLanes];
        }
      }
    }
    if (t + 2 < tiles) {
      fetch(t + 2, 1);
    }
  }
}

} // namespace

template <InPlaceSweep::Rule R, Rsqrt K, bool Xpbd>
void InPlaceSweep::run_segments(float* x, float* y, float* z, const Params& p, const Segment* begin,
                                const Segment* end) const {
  for (const Segment* it = begin; it != end; ++it) {
    const Segment& s = *it;
    const Pass& ps = kPasses[static_cast<std::size_t>(s.pass)];
    const float at = Xpbd ? p.alpha[static_cast<std::size_t>(ps.family)] : 0.0f;
    const Lanes l{rest_[static_cast<std::size_t>(s.pass)], at, p.scale, p.guard, p.unit_masses};
    const std::ptrdiff_t stride = p.stride > 0 ? p.stride : n_;
    const std::ptrdiff_t ao = static_cast<std::ptrdiff_t>(s.q) * stride;
    const std::ptrdiff_t bo = static_cast<std::ptrdiff_t>(s.q + ps.dr) * stride + ps.dc;
    float* lam = Xpbd ? p.lambda + grid_index(s.pass, s.q, ps.c_lo) - ps.c_lo : nullptr;
    // Whether every vertex the segment touches has inverse mass 1 (Params::ones).
    const auto ones_rows = [this](const Params& pp, const Segment& sg) {
      if (pp.ones == nullptr) {
        return false;
      }
      const int dr = kPasses[static_cast<std::size_t>(sg.pass)].dr;
      const int r0 = std::min(sg.q, sg.q + dr);
      const int r1 = std::max(sg.chain != 0 ? sg.q + sg.chain - 1 : sg.q, sg.q + dr);
      for (int r = std::max(r0, 0); r <= std::min(r1, n_ - 1); ++r) {
        if (pp.ones[r] == 0) {
          return false;
        }
      }
      return true;
    };
    const auto go = [&]<bool X, bool O>() {
      if (s.chain != 0) {
        const int cols = s.c1 - s.c0;
        if (ps.dc == 1) {
          chain_rows<R, K, X, 1, O>(x, y, z, p.w, lam, n_, stride, s.q, s.chain, cols, l);
        } else {
          chain_rows<R, K, X, 2, O>(x, y, z, p.w, lam, n_, stride, s.q, s.chain, cols, l);
        }
      } else if (s.pair != 0) {
        if (ps.dc == 1) {
          pair_row<R, K, X, 1, O>(x, y, z, p.w, lam, ao, s.c0, s.c1, l);
        } else {
          pair_row<R, K, X, 2, O>(x, y, z, p.w, lam, ao, s.c0, s.c1, l);
        }
      } else if (s.scalar != 0) {
        scalar_row<R, K, X>(x, y, z, p.w, lam, ao, bo, s.c0, s.c1, l);
      } else {
        vector_row<R, K, X, O>(x, y, z, p.w, lam, ao, bo, s.c0, s.c1,
                               s.mask < 0 ? nullptr : &masks_[static_cast<std::size_t>(s.mask)], ps.dr != 0, l);
      }
    };
    // A family whose alpha~ is 0 takes the PBD arithmetic, as in project_in_place with xpbd.
    if (Xpbd && at != 0.0f) {
      go.template operator()<Xpbd, false>();
    } else if (R == Rule::Pbd && p.scale == 1.0f && ones_rows(p, s)) {
      go.template operator()<false, R == Rule::Pbd>();
    } else {
      go.template operator()<false, false>();
    }
  }
}

void InPlaceSweep::run(float* x, float* y, float* z, const Params& p) const {
  if (threads_ == 1) {
    run_range(x, y, z, p, segments_.data(), segments_.data() + segments_.size());
    return;
  }
  std::barrier sync(threads_);
  const auto work = [&](int w) {
    for (int g = 0; g < colors_; ++g) {
      const std::size_t k = static_cast<std::size_t>(g * threads_ + w);
      run_range(x, y, z, p, by_color_.data() + band_[k], by_color_.data() + band_[k + 1]);
      sync.arrive_and_wait(); // the colour is done everywhere before the next one reads its vertices
    }
  };
  std::vector<std::jthread> pool;
  pool.reserve(static_cast<std::size_t>(threads_ - 1));
  for (int w = 1; w < threads_; ++w) {
    pool.emplace_back(work, w);
  }
  work(0);
}

void InPlaceSweep::run_range(float* x, float* y, float* z, const Params& p, const Segment* begin,
                             const Segment* end) const {
  const bool xpbd = p.rule == Rule::Pbd && p.alpha != nullptr;
  const auto dispatch = [&]<Rule R, bool X>() {
    switch (p.rsqrt) {
    case Rsqrt::Exact:
      return run_segments<R, Rsqrt::Exact, X>(x, y, z, p, begin, end);
    case Rsqrt::Quake0:
      return run_segments<R, Rsqrt::Quake0, X>(x, y, z, p, begin, end);
    case Rsqrt::Quake1:
      return run_segments<R, Rsqrt::Quake1, X>(x, y, z, p, begin, end);
    case Rsqrt::Quake2:
      return run_segments<R, Rsqrt::Quake2, X>(x, y, z, p, begin, end);
    }
  };
  if (p.rule == Rule::Reference) {
    dispatch.template operator()<Rule::Reference, false>();
  } else if (xpbd) {
    dispatch.template operator()<Rule::Pbd, true>();
  } else {
    dispatch.template operator()<Rule::Pbd, false>();
  }
}

// ------------------------------------------------------------------ Jacobi

namespace {
constexpr std::size_t kRingRows = 11; // constraint rows in a ring: the sum over the passes of 1 + |dr|
} // namespace

JacobiSweep::JacobiSweep(int n, const RestLengths& rest, int threads)
    : n_(n), threads_(std::max(1, std::min(threads, std::max(n, 1)))),
      // Whole vectors and one more: rows 4 KiB apart (n = 1024) would all fall
      // into the same cache sets, and a vertex row reads 48 of them at once.
      stride_((static_cast<std::size_t>(std::max(n, 1)) + kLanes - 1) / kLanes * kLanes + kLanes) {
  if (threads < 1) {
    throw std::invalid_argument("JacobiSweep: threads must be >= 1, got " + std::to_string(threads));
  }
  std::size_t offset = 0;
  for (std::size_t pi = 0; pi < kPasses.size(); ++pi) {
    // The ring's rows are indexed by vertex a's column: every pass starts at column 0.
    if (kPasses[pi].c_lo != 0) {
      throw std::logic_error("JacobiSweep: a pass starting past column 0");
    }
    rest_[pi] = rest.of(kPasses[pi].family);
    pass_offset_[pi] = offset;
    offset += pass_count(kPasses[pi], n);
  }
  rings_.assign(kRingRows * 4 * stride_ * static_cast<std::size_t>(threads_), 0.0f);
}

namespace {

// The ring: for pass pi, constraint rows q (vertex a's row) q mod (1 + |dr|):
// vertex row r needs rows r - dr and r of a pass whose b lies below (and keeps
// r - 1 of pass 3 for the next row), rows r and r + 1 of pass 6. Per column of
// vertex a, per row: Rule::Reference d*f (x, y, z); Rule::Pbd d (x, y, z) and f.
struct JacobiRing {
  float* base;
  std::size_t stride;
  int comps; // 3 or 4
  int tag[6][3];

  static int slots(int pi) { return 1 + std::abs(kPasses[static_cast<std::size_t>(pi)].dr); }
  static int first(int pi) {
    int k = 0;
    for (int i = 0; i < pi; ++i) {
      k += slots(i);
    }
    return k;
  }
  int& tag_of(int pi, int q) { return tag[pi][q % slots(pi)]; }
  float* row(int pi, int q, int comp) const {
    return base + static_cast<std::size_t>((first(pi) + q % slots(pi)) * comps + comp) * stride;
  }
};

// Per vertex, the corrections in the scalar loop's order: {pass, row offset,
// column offset, +1 as vertex b / -1 as vertex a}.
struct Term {
  int pi, dq, dc, sign;
};
constexpr std::array<Term, 12> kTerms{{
    {0, -1, 0, +1},
    {0, 0, 0, -1},
    {1, 0, -1, +1},
    {1, 0, 0, -1},
    {2, -2, 0, +1},
    {2, 0, 0, -1},
    {3, 0, -2, +1},
    {3, 0, 0, -1},
    {4, -1, -1, +1},
    {4, 0, 0, -1},
    {5, 0, 0, -1},
    {5, 1, -1, +1},
}};

// Whether vertex (r, c) has term t's constraint.
inline bool has_term(const Term& t, int n, int r, int c) {
  const Pass& ps = kPasses[static_cast<std::size_t>(t.pi)];
  const int q = r + t.dq;
  const int col = c + t.dc;
  return q >= ps.r_lo && q <= n - 1 - ps.r_hi && col >= ps.c_lo && col <= n - 1 - ps.c_hi;
}

// Projects constraint row q of pass pi into the ring (XPBD: moves its multipliers once).
// lam: the row's multipliers (nullptr: PBD); lam_out: where the moved ones go
// (nullptr: not this thread's row, they are left to its owner).
template <InPlaceSweep::Rule R, Rsqrt K>
void jacobi_row(JacobiRing& ring, const float* x, const float* y, const float* z, int n, int pi, int q,
                const InPlaceSweep::Params& p, float rest, const float* lam, float* lam_out) {
  const Pass& ps = kPasses[static_cast<std::size_t>(pi)];
  const int cols = n - ps.c_lo - ps.c_hi;
  const std::ptrdiff_t ao = static_cast<std::ptrdiff_t>(q) * n;
  const std::ptrdiff_t bo = static_cast<std::ptrdiff_t>(q + ps.dr) * n + ps.dc;
  const float at = lam != nullptr ? p.alpha[static_cast<std::size_t>(ps.family)] : 0.0f;
  const Lanes l{rest, at, p.scale, p.guard, p.unit_masses};
  float* t0 = ring.row(pi, q, 0);
  float* t1 = ring.row(pi, q, 1);
  float* t2 = ring.row(pi, q, 2);
  float* t3 = R == InPlaceSweep::Rule::Pbd ? ring.row(pi, q, 3) : nullptr;
  for (int c = 0; c < cols; c += kLanes) {
    const Mask m = cols - c >= kLanes ? kAll : (1u << (cols - c)) - 1u;
    const auto ld = [&](const float* base) { return m == kAll ? vload(base + c) : vload(base + c, m); };
    const auto st = [&](float* base, V v) { m == kAll ? vstore(base + c, v) : vstore(base + c, v, m); };
    const V ddx = ld(x + ao) - ld(x + bo);
    const V ddy = ld(y + ao) - ld(y + bo);
    const V ddz = ld(z + ao) - ld(z + bo);
    const V n2 = (ddx * ddx + ddy * ddy) + ddz * ddz;
    if constexpr (R == InPlaceSweep::Rule::Reference) {
      const V f = reference_factor<K>(n2, l);
      st(t0, ddx * f);
      st(t1, ddy * f);
      st(t2, ddz * f);
    } else {
      const V wsum = ld(p.w + ao) + ld(p.w + bo);
      V length{};
      V f;
      // A family whose alpha~ is 0 takes the PBD arithmetic, as project_jacobi with xpbd does.
      if (at != 0.0f) {
        const V lm = ld(lam);
        f = pbd_factor<K, true>(n2, wsum, lm, l, length);
        if (lam_out != nullptr) {
          st(lam_out, lm - f * length);
        }
      } else {
        f = pbd_factor<K, false>(n2, wsum, V{}, l, length);
      }
      st(t0, ddx);
      st(t1, ddy);
      st(t2, ddz);
      st(t3, f);
    }
  }
}

} // namespace

template <InPlaceSweep::Rule R, Rsqrt K>
void JacobiSweep::run_rows(const float* x, const float* y, const float* z, float* ox, float* oy, float* oz,
                           const Params& p, float* lambda_out, int r0, int r1, float* ring_base,
                           const std::function<void(int r)>& after_row,
                           const std::function<void(int r)>& before_row) const {
  constexpr bool kPbd = R == Rule::Pbd;
  const int n = n_;
  JacobiRing ring{ring_base, stride_, kPbd ? 4 : 3, {}};
  for (auto& t : ring.tag) {
    std::fill(std::begin(t), std::end(t), -1);
  }
  const bool xpbd = kPbd && p.alpha != nullptr && p.lambda != nullptr;
  const auto need = [&](int pi, int q) {
    const Pass& ps = kPasses[static_cast<std::size_t>(pi)];
    if (q < ps.r_lo || q > n - 1 - ps.r_hi || ring.tag_of(pi, q) == q) {
      return;
    }
    const auto cols = static_cast<std::size_t>(n - ps.c_lo - ps.c_hi);
    const std::size_t at = pass_offset_[static_cast<std::size_t>(pi)] + static_cast<std::size_t>(q - ps.r_lo) * cols;
    const float* lam = xpbd ? p.lambda + at : nullptr;
    float* lam_out = xpbd && q >= r0 && q < r1 ? lambda_out + at : nullptr;
    jacobi_row<R, K>(ring, x, y, z, n, pi, q, p, rest_[static_cast<std::size_t>(pi)], lam, lam_out);
    ring.tag_of(pi, q) = q;
  };
  const float* in[3] = {x, y, z};
  float* out[3] = {ox, oy, oz};
  // Per term, the ring rows of vertex row r's constraints, offset by the term's
  // column offset: term k of vertex (r, c), component d, is rows[k][d][c].
  const float* rows[12][4] = {};
  // One vertex with every check (the grid's two outer rows and columns).
  const auto vertex = [&](int r, int c) {
    const std::ptrdiff_t i = static_cast<std::ptrdiff_t>(r) * n + c;
    float acc[3] = {0.0f, 0.0f, 0.0f};
    float v[3] = {x[i], y[i], z[i]};
    int k = 0;
    for (std::size_t j = 0; j < kTerms.size(); ++j) {
      const Term& t = kTerms[j];
      if (!has_term(t, n, r, c)) {
        continue;
      }
      ++k;
      if constexpr (kPbd) {
        const float wf = p.w[i] * rows[j][3][c];
        for (int d = 0; d < 3; ++d) {
          const float m = wf * rows[j][d][c];
          acc[d] = t.sign > 0 ? acc[d] + m : acc[d] - m;
        }
      } else {
        for (int d = 0; d < 3; ++d) {
          const float m = rows[j][d][c];
          v[d] = t.sign > 0 ? v[d] + m : v[d] - m;
        }
      }
    }
    if constexpr (kPbd) {
      if (k > 0) {
        const float scale = p.scale / static_cast<float>(k);
        for (int d = 0; d < 3; ++d) {
          v[d] = v[d] + scale * acc[d];
        }
      }
    }
    for (int d = 0; d < 3; ++d) {
      out[d][i] = v[d];
    }
  };
  // Sixteen interior vertices (2 <= r, c <= n-3): all twelve terms, in the same order.
  const auto interior = [&](int r, int c0, int c1) {
    const std::ptrdiff_t ro = static_cast<std::ptrdiff_t>(r) * n;
    const float scale = p.scale / 12.0f; // omega / k with k = 12, as the scalar loop computes it
    for (int c = c0; c < c1; c += kLanes) {
      const Mask m = c1 - c >= kLanes ? kAll : (1u << (c1 - c)) - 1u;
      const auto ld = [&](const float* base) { return m == kAll ? vload(base + c) : vload(base + c, m); };
      V v[3] = {ld(in[0] + ro), ld(in[1] + ro), ld(in[2] + ro)};
      if constexpr (kPbd) {
        const V w = ld(p.w + ro);
        V acc[3] = {V{} + 0.0f, V{} + 0.0f, V{} + 0.0f};
#pragma GCC unroll 12
        for (std::size_t k = 0; k < kTerms.size(); ++k) {
          const V wf = w * ld(rows[k][3]);
          for (int d = 0; d < 3; ++d) {
            const V t = wf * ld(rows[k][d]);
            acc[d] = kTerms[k].sign > 0 ? acc[d] + t : acc[d] - t;
          }
        }
        for (int d = 0; d < 3; ++d) {
          v[d] = v[d] + scale * acc[d];
        }
      } else {
#pragma GCC unroll 12
        for (std::size_t k = 0; k < kTerms.size(); ++k) {
          for (int d = 0; d < 3; ++d) {
            const V t = ld(rows[k][d]);
            v[d] = kTerms[k].sign > 0 ? v[d] + t : v[d] - t;
          }
        }
      }
      for (int d = 0; d < 3; ++d) {
        m == kAll ? vstore(out[d] + ro + c, v[d]) : vstore(out[d] + ro + c, v[d], m);
      }
    }
  };
  for (int r = r0; r < r1; ++r) {
    if (before_row) {
      before_row(r);
    }
    // The constraint rows vertex row r needs (r - dr for a pass whose b lies
    // below: those were computed for an earlier row and are kept).
    for (int pi = 0; pi < 6; ++pi) {
      const int dr = kPasses[static_cast<std::size_t>(pi)].dr;
      if (dr > 0) {
        need(pi, r - dr);
      }
      need(pi, r);
      if (dr < 0) {
        need(pi, r - dr);
      }
    }
    for (std::size_t k = 0; k < kTerms.size(); ++k) {
      const Term& t = kTerms[k];
      const Pass& ps = kPasses[static_cast<std::size_t>(t.pi)];
      const int q = r + t.dq;
      if (q < ps.r_lo || q > n - 1 - ps.r_hi) {
        continue; // no vertex of this row has the term
      }
      for (int d = 0; d < (kPbd ? 4 : 3); ++d) {
        rows[k][d] = ring.row(t.pi, q, d) + t.dc;
      }
    }
    if (r >= 2 && r <= n - 3) {
      interior(r, 2, n - 2);
      for (int c : {0, 1, n - 2, n - 1}) {
        vertex(r, c);
      }
    } else {
      for (int c = 0; c < n; ++c) {
        vertex(r, c);
      }
    }
    if (after_row) {
      after_row(r);
    }
  }
}

void JacobiSweep::run(const float* x, const float* y, const float* z, float* ox, float* oy, float* oz, const Params& p,
                      float* lambda_out, const std::function<void(int r)>& after_row,
                      const std::function<void(int r)>& before_row) {
  if (threads_ > 1 && lambda_out != nullptr && lambda_out == p.lambda) {
    throw std::invalid_argument("JacobiSweep: with threads the multipliers need a second buffer");
  }
  if (threads_ > 1 && before_row) {
    throw std::invalid_argument("JacobiSweep: before_row needs one thread");
  }
  const std::size_t ring_floats = rings_.size() / static_cast<std::size_t>(threads_);
  const auto band = [&](int w) {
    // Bands of whole rows, as ReferenceKernel splits them.
    const int r0 = static_cast<int>(static_cast<long long>(n_) * w / threads_);
    const int r1 = static_cast<int>(static_cast<long long>(n_) * (w + 1) / threads_);
    float* ring = rings_.data() + ring_floats * static_cast<std::size_t>(w);
    const auto dispatch = [&]<Rule R>() {
      switch (p.rsqrt) {
      case Rsqrt::Exact:
        return run_rows<R, Rsqrt::Exact>(x, y, z, ox, oy, oz, p, lambda_out, r0, r1, ring, after_row, before_row);
      case Rsqrt::Quake0:
        return run_rows<R, Rsqrt::Quake0>(x, y, z, ox, oy, oz, p, lambda_out, r0, r1, ring, after_row, before_row);
      case Rsqrt::Quake1:
        return run_rows<R, Rsqrt::Quake1>(x, y, z, ox, oy, oz, p, lambda_out, r0, r1, ring, after_row, before_row);
      case Rsqrt::Quake2:
        return run_rows<R, Rsqrt::Quake2>(x, y, z, ox, oy, oz, p, lambda_out, r0, r1, ring, after_row, before_row);
      }
    };
    if (p.rule == Rule::Reference) {
      dispatch.template operator()<Rule::Reference>();
    } else {
      dispatch.template operator()<Rule::Pbd>();
    }
  };
  if (threads_ == 1) {
    band(0);
    return;
  }
  std::vector<std::jthread> pool;
  pool.reserve(static_cast<std::size_t>(threads_ - 1));
  for (int w = 1; w < threads_; ++w) {
    pool.emplace_back(band, w);
  }
  band(0);
}

// ------------------------------------------------------------------ per-vertex loops

namespace {

// f(i, m) over the vertices [0, count) sixteen at a time, m the lanes in range.
template <class F> inline void chunks(std::ptrdiff_t count, F&& f) {
  for (std::ptrdiff_t i = 0; i < count; i += kLanes) {
    f(i, count - i >= kLanes ? kAll : (1u << (count - i)) - 1u);
  }
}
inline V ld(const float* p, Mask m) {
  return m == kAll ? vload(p) : vload(p, m);
}
inline void st(float* p, V v, Mask m) {
  m == kAll ? vstore(p, v) : vstore(p, v, m);
}

} // namespace

void integrate_vertices(const float* x, const float* y, const float* z, const float* vx, const float* vy,
                        const float* vz, float* px, float* py, float* pz, const float* w, std::ptrdiff_t count,
                        const std::array<float, 3>& hg, float h, float keep) {
  const float* in[3] = {x, y, z};
  const float* vel[3] = {vx, vy, vz};
  float* out[3] = {px, py, pz};
  const auto run = [&]<bool Pins>() {
    chunks(count, [&](std::ptrdiff_t i, Mask m) {
      for (int d = 0; d < 3; ++d) {
        const V p = ld(in[d] + i, m);
        const V nv = (ld(vel[d] + i, m) + hg[static_cast<std::size_t>(d)]) * keep;
        if constexpr (Pins) {
          st(out[d] + i, sel(ld(w + i, m) == 0.0f, p, p + h * nv), m);
        } else {
          st(out[d] + i, p + h * nv, m);
        }
      }
    });
  };
  if (w != nullptr) {
    run.template operator()<true>();
  } else {
    run.template operator()<false>();
  }
}

void finish_vertices(float* x, float* y, float* z, float* vx, float* vy, float* vz, const float* px, const float* py,
                     const float* pz, std::ptrdiff_t count, float inv_h) {
  float* pos[3] = {x, y, z};
  float* vel[3] = {vx, vy, vz};
  const float* p[3] = {px, py, pz};
  chunks(count, [&](std::ptrdiff_t i, Mask m) {
    for (int d = 0; d < 3; ++d) {
      const V np = ld(p[d] + i, m);
      st(vel[d] + i, (np - ld(pos[d] + i, m)) * inv_h, m);
      st(pos[d] + i, np, m);
    }
  });
}

void collide_vertices(float* x, float* y, float* z, const float* w, std::ptrdiff_t count, const SphereCollider* sphere,
                      const PlaneCollider* plane, const StepEnd* end) {
  const auto run = [&]<bool Sphere, bool Plane>() {
    const SphereCollider sp = sphere != nullptr ? *sphere : SphereCollider{};
    const PlaneCollider pl = plane != nullptr ? *plane : PlaneCollider{};
    const float r2 = sp.radius * sp.radius;
    chunks(count, [&](std::ptrdiff_t i, Mask m) {
      const VI movable = w != nullptr ? ld(w + i, m) != 0.0f : VI{} - 1;
      V px = ld(x + i, m), py = ld(y + i, m), pz = ld(z + i, m);
      if constexpr (Sphere) {
        const V ex = px - sp.center[0];
        const V ey = py - sp.center[1];
        const V ez = pz - sp.center[2];
        const V d2 = (ex * ex + ey * ey) + ez * ez;
        const VI near = d2 < r2;
        const VI away = d2 > 0.0f;
        const VI inside = land(movable, land(near, away));
        const V k = sp.radius / vsqrt(d2);
        px = sel(inside, sp.center[0] + ex * k, px);
        py = sel(inside, sp.center[1] + ey * k, py);
        pz = sel(inside, sp.center[2] + ez * k, pz);
      }
      if constexpr (Plane) {
        const V depth = pl.offset - ((pl.normal[0] * px + pl.normal[1] * py) + pl.normal[2] * pz);
        const VI push = land(movable, depth > 0.0f);
        px = sel(push, px + depth * pl.normal[0], px);
        py = sel(push, py + depth * pl.normal[1], py);
        pz = sel(push, pz + depth * pl.normal[2], pz);
      }
      if (end != nullptr) {
        // finish_vertices on the collided positions (p itself is not needed after).
        const V p[3] = {px, py, pz};
        float* pos[3] = {end->x, end->y, end->z};
        float* vel[3] = {end->vx, end->vy, end->vz};
        for (int d = 0; d < 3; ++d) {
          st(vel[d] + i, (p[d] - ld(pos[d] + i, m)) * end->inv_h, m);
          st(pos[d] + i, p[d], m);
        }
        return;
      }
      st(x + i, px, m);
      st(y + i, py, m);
      st(z + i, pz, m);
    });
  };
  if (sphere != nullptr && plane != nullptr) {
    run.template operator()<true, true>();
  } else if (sphere != nullptr) {
    run.template operator()<true, false>();
  } else if (plane != nullptr) {
    run.template operator()<false, true>();
  }
}

void reference_update_vertices(float* x, float* y, float* z, const float* vx, const float* vy, float* vz,
                               std::ptrdiff_t count, float dt) {
  chunks(count, [&](std::ptrdiff_t i, Mask m) {
    const V px = ld(x + i, m), py = ld(y + i, m), pz = ld(z + i, m);
    const V v = ld(vz + i, m);
    const V nvz = sel((px * px + py * py) + pz * pz > 1.0f, v - dt, v);
    st(vz + i, nvz, m);
    st(x + i, px + dt * ld(vx + i, m), m);
    st(y + i, py + dt * ld(vy + i, m), m);
    st(z + i, pz + dt * nvz, m);
  });
}

namespace {

template <Rsqrt K> void unit_sphere(float* x, float* y, float* z, std::ptrdiff_t count) {
  chunks(count, [&](std::ptrdiff_t i, Mask m) {
    const V px = ld(x + i, m), py = ld(y + i, m), pz = ld(z + i, m);
    const V sc = rsq<K>((px * px + py * py) + pz * pz);
    const VI project = lnot(sc < 1.0f);
    st(x + i, sel(project, px * sc, px), m);
    st(y + i, sel(project, py * sc, py), m);
    st(z + i, sel(project, pz * sc, pz), m);
  });
}

} // namespace

void reference_collide_vertices(float* x, float* y, float* z, std::ptrdiff_t count, Rsqrt kind) {
  switch (kind) {
  case Rsqrt::Exact:
    return unit_sphere<Rsqrt::Exact>(x, y, z, count);
  case Rsqrt::Quake0:
    return unit_sphere<Rsqrt::Quake0>(x, y, z, count);
  case Rsqrt::Quake1:
    return unit_sphere<Rsqrt::Quake1>(x, y, z, count);
  case Rsqrt::Quake2:
    return unit_sphere<Rsqrt::Quake2>(x, y, z, count);
  }
}

} // namespace clothsoc::kernel
