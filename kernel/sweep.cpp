#include "kernel/sweep.hpp"

#include "kernel/pbd.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>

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
};

// One constraint (T = float) or sixteen (T = V), as PbdKernel's scalar loops do it.
template <InPlaceSweep::Rule R, Rsqrt K, bool Xpbd, class T>
inline void project(T& xa, T& ya, T& za, T& xb, T& yb, T& zb, T wa, T wb, T& lam, const Lanes& l) {
  const T ddx = xa - xb;
  const T ddy = ya - yb;
  const T ddz = za - zb;
  const T n2 = (ddx * ddx + ddy * ddy) + ddz * ddz;
  if constexpr (R == InPlaceSweep::Rule::Reference) {
    // PbdKernel::reference_frame's relax.
    const T inv = rsq<K>(n2);
    T f = (1.0f - l.rest * inv) * l.scale;
    if (l.guard) {
      f = sel(land(lnot(n2 > 0.0f), is_inf(inv)), T{} + 0.0f, f);
    }
    xa = xa - ddx * f;
    ya = ya - ddy * f;
    za = za - ddz * f;
    xb = xb + ddx * f;
    yb = yb + ddy * f;
    zb = zb + ddz * f;
  } else {
    // correction() / correction_xpbd() of pbd.cpp, then project_in_place(_xpbd).
    const T wsum = wa + wb;
    auto zero = wsum == 0.0f;
    if (l.guard) {
      zero = lor(zero, lnot(n2 > 0.0f));
    }
    T f;
    if constexpr (Xpbd) {
      const T inv = rsq<K>(n2);
      const T length = sel(zero, T{} + 0.0f, n2 * inv);
      f = l.scale * sel(zero, T{} + 0.0f, (1.0f - (l.rest - l.at * lam) * inv) / (wsum + l.at));
      lam = lam - f * length;
    } else {
      f = l.scale * sel(zero, T{} + 0.0f, (1.0f - l.rest * rsq<K>(n2)) / wsum);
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

InPlaceSweep::InPlaceSweep(int n, Solver solver, const RestLengths& rest) : n_(n) {
  if (solver != Solver::GaussSeidel && solver != Solver::ColoredGaussSeidel) {
    throw std::invalid_argument("InPlaceSweep: an in-place order is needed");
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
    for (int pi = 0; pi < 6; ++pi) {
      const Pass& ps = kPasses[static_cast<std::size_t>(pi)];
      for (int q = ps.r_lo; q <= n - 1 - ps.r_hi; ++q) {
        if (ps.c_lo > n - 1 - ps.c_hi) {
          continue;
        }
        Segment s{};
        s.pass = static_cast<std::int16_t>(pi);
        s.scalar = ps.dr == 0 ? 1 : 0;
        s.q = q;
        s.c0 = ps.c_lo;
        s.c1 = n - ps.c_hi;
        s.mask = -1;
        keyed.push_back({q + 3 * pi, pi, s});
      }
    }
  } else {
    const std::vector<Constraint> cs = grid_constraints(n, rest);
    const std::vector<int> color = color_constraints(cs, n * n);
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

template <InPlaceSweep::Rule R, Rsqrt K, bool Xpbd>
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
    if (whole) {
      xa = vload(x + a), ya = vload(y + a), za = vload(z + a);
      xb = vload(x + b), yb = vload(y + b), zb = vload(z + b);
      if constexpr (R == InPlaceSweep::Rule::Pbd) {
        wa = vload(w + a), wb = vload(w + b);
      }
      if constexpr (Xpbd) {
        lm = vload(lam + c);
      }
    } else {
      xa = vload(x + a, m), ya = vload(y + a, m), za = vload(z + a, m);
      xb = vload(x + b, m), yb = vload(y + b, m), zb = vload(z + b, m);
      if constexpr (R == InPlaceSweep::Rule::Pbd) {
        wa = vload(w + a, m), wb = vload(w + b, m);
      }
      if constexpr (Xpbd) {
        lm = vload(lam + c, m);
      }
    }
    project<R, K, Xpbd>(xa, ya, za, xb, yb, zb, wa, wb, lm, l);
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

} // namespace

template <InPlaceSweep::Rule R, Rsqrt K, bool Xpbd>
void InPlaceSweep::run_segments(float* x, float* y, float* z, const Params& p) const {
  for (const Segment& s : segments_) {
    const Pass& ps = kPasses[static_cast<std::size_t>(s.pass)];
    const float at = Xpbd ? p.alpha[static_cast<std::size_t>(ps.family)] : 0.0f;
    const Lanes l{rest_[static_cast<std::size_t>(s.pass)], at, p.scale, p.guard};
    const std::ptrdiff_t ao = static_cast<std::ptrdiff_t>(s.q) * n_;
    const std::ptrdiff_t bo = static_cast<std::ptrdiff_t>(s.q + ps.dr) * n_ + ps.dc;
    float* lam = Xpbd ? p.lambda + grid_index(s.pass, s.q, ps.c_lo) - ps.c_lo : nullptr;
    const auto go = [&]<bool X>() {
      if (s.scalar != 0) {
        scalar_row<R, K, X>(x, y, z, p.w, lam, ao, bo, s.c0, s.c1, l);
      } else {
        vector_row<R, K, X>(x, y, z, p.w, lam, ao, bo, s.c0, s.c1,
                            s.mask < 0 ? nullptr : &masks_[static_cast<std::size_t>(s.mask)], ps.dr != 0, l);
      }
    };
    // A family whose alpha~ is 0 takes the PBD arithmetic, as in project_in_place_xpbd.
    if (Xpbd && at != 0.0f) {
      go.template operator()<Xpbd>();
    } else {
      go.template operator()<false>();
    }
  }
}

void InPlaceSweep::run(float* x, float* y, float* z, const Params& p) const {
  const bool xpbd = p.rule == Rule::Pbd && p.alpha != nullptr;
  const auto dispatch = [&]<Rule R, bool X>() {
    switch (p.rsqrt) {
    case Rsqrt::Exact:
      return run_segments<R, Rsqrt::Exact, X>(x, y, z, p);
    case Rsqrt::Quake0:
      return run_segments<R, Rsqrt::Quake0, X>(x, y, z, p);
    case Rsqrt::Quake1:
      return run_segments<R, Rsqrt::Quake1, X>(x, y, z, p);
    case Rsqrt::Quake2:
      return run_segments<R, Rsqrt::Quake2, X>(x, y, z, p);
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

} // namespace clothsoc::kernel
