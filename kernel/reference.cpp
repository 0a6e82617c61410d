#include "kernel/reference.hpp"

#include "kernel/skip.hpp"

#include "kernel/rsqrt.hpp"

#include <algorithm>
#include <barrier>
#include <climits>
#include <stdexcept>
#include <thread>

namespace clothsoc::kernel {

namespace {

// ------------------------------------------------------------------ scalar

void relax_scalar(const State& p, Array& bx, Array& by, Array& bz, Eigen::Index a, Eigen::Index b, float len,
                  float bias) {
  const float dx = p.x[a] - p.x[b];
  const float dy = p.y[a] - p.y[b];
  const float dz = p.z[a] - p.z[b];
  const float inv = rsqrt_quake((dx * dx + dy * dy) + dz * dz);
  const float f = (1.0f - len * inv) * bias;
  bx[a] = bx[a] - dx * f;
  by[a] = by[a] - dy * f;
  bz[a] = bz[a] - dz * f;
  bx[b] = bx[b] + dx * f;
  by[b] = by[b] + dy * f;
  bz[b] = bz[b] + dz * f;
}

// ------------------------------------------------------------------ fused

// Correction rows of one thread: for each of the six passes a ring of four
// constraint rows (enough for the rows r-2..r+1 that vertex row r needs), each
// holding the correction d*f of the constraint whose vertex a is (q, c), per
// component. tag[] remembers which constraint row a slot holds.
class Ring {
public:
  static constexpr int kSlots = 4;

  Ring(float* base, int n) : base_(base), n_(n) { reset(); }
  void reset() { std::fill(&tag_[0][0], &tag_[0][0] + 6 * kSlots, INT_MIN); }

  float* row(int pass, int q, int comp) const {
    return base_ + (static_cast<std::ptrdiff_t>((pass * kSlots + (q & (kSlots - 1))) * 3 + comp) * n_);
  }
  bool holds(int pass, int q) const { return tag_[pass][q & (kSlots - 1)] == q; }
  void mark(int pass, int q) { tag_[pass][q & (kSlots - 1)] = q; }

private:
  float* base_;
  int n_;
  int tag_[6][kSlots];
};

struct Positions {
  const float* x;
  const float* y;
  const float* z;
};

struct Outputs {
  float* x;
  float* y;
  float* z;
};

// The corrections d*f of one row of constraints a - b. Restrict-qualified
// parameters (GCC ignores restrict on locals) let it vectorise without alias checks.
void project_row(const float* __restrict ax, const float* __restrict ay, const float* __restrict az,
                 const float* __restrict bx, const float* __restrict by, const float* __restrict bz,
                 float* __restrict tx, float* __restrict ty, float* __restrict tz, int cols, float len, float bias) {
  for (int c = 0; c < cols; ++c) {
    const float dx = ax[c] - bx[c];
    const float dy = ay[c] - by[c];
    const float dz = az[c] - bz[c];
    const float inv = rsqrt_quake((dx * dx + dy * dy) + dz * dz);
    const float f = (1.0f - len * inv) * bias;
    tx[c] = dx * f;
    ty[c] = dy * f;
    tz[c] = dz * f;
  }
}

// Fills the correction row of constraint row q of pass `pi` (if q is a row of that pass).
void compute_row(Ring& ring, const Positions& p, int n, int pi, int q, float len, float bias) {
  const Pass& ps = kPasses[static_cast<std::size_t>(pi)];
  if (q < ps.r_lo || q > n - 1 - ps.r_hi || ring.holds(pi, q)) {
    return;
  }
  const int cols = n - ps.c_lo - ps.c_hi;
  const std::ptrdiff_t ao = static_cast<std::ptrdiff_t>(q) * n;
  const std::ptrdiff_t bo = static_cast<std::ptrdiff_t>(q + ps.dr) * n + ps.dc;
  project_row(p.x + ao, p.y + ao, p.z + ao, p.x + bo, p.y + bo, p.z + bo, ring.row(pi, q, 0), ring.row(pi, q, 1),
              ring.row(pi, q, 2), cols, len, bias);
  ring.mark(pi, q);
}

// The unit-sphere projection of one vertex of B.
inline void collide_vertex(float& x, float& y, float& z) {
  const float s = rsqrt_quake((x * x + y * y) + z * z);
  const bool project = !(s < 1.0f);
  x = project ? x * s : x;
  y = project ? y * s : y;
  z = project ? z * s : z;
}

// B of vertex (r, c) with every boundary check: the corrections in the spec's
// order (per pass: as vertex b of an earlier constraint, then as vertex a; pass 6
// the other way round, since its b lies on the next row).
float apply_generic(const Ring& ring, float v, int n, int r, int c, int comp) {
  const auto t = [&](int pi, int q, int col) { return ring.row(pi, q, comp)[col]; };
  // pass 1 (r,c)-(r+1,c)
  if (r >= 1)
    v = v + t(0, r - 1, c);
  if (r <= n - 2)
    v = v - t(0, r, c);
  // pass 2 (r,c)-(r,c+1)
  if (c >= 1)
    v = v + t(1, r, c - 1);
  if (c <= n - 2)
    v = v - t(1, r, c);
  // pass 3 (r,c)-(r+2,c)
  if (r >= 2)
    v = v + t(2, r - 2, c);
  if (r <= n - 3)
    v = v - t(2, r, c);
  // pass 4 (r,c)-(r,c+2)
  if (c >= 2)
    v = v + t(3, r, c - 2);
  if (c <= n - 3)
    v = v - t(3, r, c);
  // pass 5 (r,c)-(r+1,c+1)
  if (r >= 1 && c >= 1)
    v = v + t(4, r - 1, c - 1);
  if (r <= n - 2 && c <= n - 2)
    v = v - t(4, r, c);
  // pass 6 (r,c)-(r-1,c+1): first as a (this row), then as b of (r+1, c-1)
  if (r >= 1 && c <= n - 2)
    v = v - t(5, r, c);
  if (r <= n - 2 && c >= 1)
    v = v + t(5, r + 1, c - 1);
  return v;
}

void finish_vertex_generic(const Ring& ring, const Positions& p, const Outputs& out, int n, int r, int c, bool collide,
                           std::uint8_t* hit) {
  const std::ptrdiff_t i = static_cast<std::ptrdiff_t>(r) * n + c;
  float x = apply_generic(ring, p.x[i], n, r, c, 0);
  float y = apply_generic(ring, p.y[i], n, r, c, 1);
  float z = apply_generic(ring, p.z[i], n, r, c, 2);
  if (collide) {
    if (hit != nullptr && reference_collision_needed(&x, &y, &z, 1)) {
      *hit = 1;
    }
    collide_vertex(x, y, z);
  }
  out.x[i] = x;
  out.y[i] = y;
  out.z[i] = z;
}

// Interior vertices (2 <= r <= n-3, 2 <= c <= n-3): every correction exists,
// so the same sequence runs without checks and vectorises across columns.
void apply_interior_component(const Ring& ring, const float* __restrict pv, float* __restrict out, int r, int c0,
                              int c1, int comp) {
  const float* __restrict p1b = ring.row(0, r - 1, comp);
  const float* __restrict p1a = ring.row(0, r, comp);
  const float* __restrict p2 = ring.row(1, r, comp);
  const float* __restrict p3b = ring.row(2, r - 2, comp);
  const float* __restrict p3a = ring.row(2, r, comp);
  const float* __restrict p4 = ring.row(3, r, comp);
  const float* __restrict p5b = ring.row(4, r - 1, comp);
  const float* __restrict p5a = ring.row(4, r, comp);
  const float* __restrict p6a = ring.row(5, r, comp);
  const float* __restrict p6b = ring.row(5, r + 1, comp);
  for (int c = c0; c < c1; ++c) {
    float v = pv[c];
    v = v + p1b[c];
    v = v - p1a[c];
    v = v + p2[c - 1];
    v = v - p2[c];
    v = v + p3b[c];
    v = v - p3a[c];
    v = v + p4[c - 2];
    v = v - p4[c];
    v = v + p5b[c - 1];
    v = v - p5a[c];
    v = v - p6a[c];
    v = v + p6b[c - 1];
    out[c] = v;
  }
}

void collide_row(float* __restrict x, float* __restrict y, float* __restrict z, int c0, int c1) {
  for (int c = c0; c < c1; ++c) {
    float vx = x[c];
    float vy = y[c];
    float vz = z[c];
    collide_vertex(vx, vy, vz);
    x[c] = vx;
    y[c] = vy;
    z[c] = vz;
  }
}

// One validation iteration for vertex rows [r0, r1): B = P plus corrections, then
// collision. With rp.cull, rows that all lie outside the sphere skip it (the
// same result: no vertex of theirs would move) and *hit says whether any did not.
void iterate_rows(Ring& ring, const Positions& p, const Outputs& out, int n, int r0, int r1, const ReferenceParams& rp,
                  std::uint8_t* hit) {
  ring.reset();
  const float lens[6] = {rp.rest.edge, rp.rest.edge, rp.rest.bend, rp.rest.bend, rp.rest.diagonal, rp.rest.diagonal};
  for (int r = r0; r < r1; ++r) {
    // The constraint rows vertex row r needs; rows computed for r-1 are reused.
    for (int pi = 0; pi < 6; ++pi) {
      const Pass& ps = kPasses[static_cast<std::size_t>(pi)];
      if (ps.dr > 0) {
        compute_row(ring, p, n, pi, r - ps.dr, lens[pi], rp.bias);
      }
      compute_row(ring, p, n, pi, r, lens[pi], rp.bias);
      if (ps.dr < 0) {
        compute_row(ring, p, n, pi, r - ps.dr, lens[pi], rp.bias);
      }
    }
    const std::ptrdiff_t ro = static_cast<std::ptrdiff_t>(r) * n;
    if (r >= 2 && r <= n - 3) {
      const int c0 = 2;
      const int c1 = n - 2;
      apply_interior_component(ring, p.x + ro, out.x + ro, r, c0, c1, 0);
      apply_interior_component(ring, p.y + ro, out.y + ro, r, c0, c1, 1);
      apply_interior_component(ring, p.z + ro, out.z + ro, r, c0, c1, 2);
      if (rp.collide) {
        const bool needed =
            !rp.cull || reference_collision_needed(out.x + ro + c0, out.y + ro + c0, out.z + ro + c0, c1 - c0);
        if (needed) {
          collide_row(out.x + ro, out.y + ro, out.z + ro, c0, c1);
          if (rp.cull) {
            *hit = 1;
          }
        }
      }
      for (int c : {0, 1, n - 2, n - 1}) {
        finish_vertex_generic(ring, p, out, n, r, c, rp.collide, rp.cull ? hit : nullptr);
      }
    } else {
      for (int c = 0; c < n; ++c) {
        finish_vertex_generic(ring, p, out, n, r, c, rp.collide, rp.cull ? hit : nullptr);
      }
    }
  }
}

// update_positions over vertices [0, count) of the given arrays.
void update_vertices(float* __restrict x, float* __restrict y, float* __restrict z, const float* __restrict vx,
                     const float* __restrict vy, float* __restrict vz, std::ptrdiff_t count, float dt) {
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    const float px = x[i];
    const float py = y[i];
    const float pz = z[i];
    const bool outside = ((px * px + py * py) + pz * pz) > 1.0f;
    const float nvz = outside ? vz[i] - dt : vz[i];
    vz[i] = nvz;
    x[i] = px + dt * vx[i];
    y[i] = py + dt * vy[i];
    z[i] = pz + dt * nvz;
  }
}

void update_range(State& s, float dt, Eigen::Index i0, Eigen::Index i1) {
  update_vertices(s.x.data() + i0, s.y.data() + i0, s.z.data() + i0, s.vx.data() + i0, s.vy.data() + i0,
                  s.vz.data() + i0, i1 - i0, dt);
}

} // namespace

void reference_frame_scalar(State& s, const ReferenceParams& p) {
  const int n = s.n;
  // update_positions
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(s.size()); ++i) {
    if ((s.x[i] * s.x[i] + s.y[i] * s.y[i]) + s.z[i] * s.z[i] > 1.0f) {
      s.vz[i] = s.vz[i] - p.dt;
    }
    s.x[i] = s.x[i] + p.dt * s.vx[i];
    s.y[i] = s.y[i] + p.dt * s.vy[i];
    s.z[i] = s.z[i] + p.dt * s.vz[i];
  }
  // validate_positions
  const auto at = [n](int r, int c) { return static_cast<Eigen::Index>(r) * n + c; };
  for (int it = 0; it < p.iterations; ++it) {
    Array bx = s.x;
    Array by = s.y;
    Array bz = s.z;
    for (const Pass& ps : kPasses) {
      const float len = p.rest.of(ps.family);
      for (int r = ps.r_lo; r <= n - 1 - ps.r_hi; ++r) {
        for (int c = ps.c_lo; c <= n - 1 - ps.c_hi; ++c) {
          relax_scalar(s, bx, by, bz, at(r, c), at(r + ps.dr, c + ps.dc), len, p.bias);
        }
      }
    }
    if (p.collide) {
      for (Eigen::Index i = 0; i < bx.size(); ++i) {
        const float sc = rsqrt_quake((bx[i] * bx[i] + by[i] * by[i]) + bz[i] * bz[i]);
        if (!(sc < 1.0f)) {
          bx[i] = bx[i] * sc;
          by[i] = by[i] * sc;
          bz[i] = bz[i] * sc;
        }
      }
    }
    s.x = bx;
    s.y = by;
    s.z = bz;
  }
}

ReferenceKernel::ReferenceKernel(int threads) : threads_(threads) {
  if (threads < 1) {
    throw std::invalid_argument("ReferenceKernel: threads must be >= 1, got " + std::to_string(threads));
  }
}

void ReferenceKernel::frame(State& s, const ReferenceParams& p) {
  const int n = s.n;
  if (n < 2) {
    throw std::invalid_argument("ReferenceKernel: the grid needs n >= 2");
  }
  const Eigen::Index count = static_cast<Eigen::Index>(s.size());
  if (bx_.size() != count) {
    bx_.resize(count);
    by_.resize(count);
    bz_.resize(count);
  }
  // No more threads than rows; each thread owns a band of whole rows.
  const int workers = std::max(1, std::min(threads_, n));
  const std::size_t ring_floats = static_cast<std::size_t>(6 * Ring::kSlots * 3) * static_cast<std::size_t>(n);
  rings_.resize(ring_floats * static_cast<std::size_t>(workers));

  const auto iters = static_cast<std::size_t>(std::max(p.iterations, 0));
  hits_.assign(iters * static_cast<std::size_t>(workers), 0);
  std::barrier sync(workers);
  const auto work = [&](int w) {
    const int r0 = static_cast<int>(static_cast<long long>(n) * w / workers);
    const int r1 = static_cast<int>(static_cast<long long>(n) * (w + 1) / workers);
    update_range(s, p.dt, static_cast<Eigen::Index>(r0) * n, static_cast<Eigen::Index>(r1) * n);
    Ring ring(rings_.data() + ring_floats * static_cast<std::size_t>(w), n);
    Positions src{s.x.data(), s.y.data(), s.z.data()};
    Outputs dst{bx_.data(), by_.data(), bz_.data()};
    Positions other{bx_.data(), by_.data(), bz_.data()};
    Outputs back{s.x.data(), s.y.data(), s.z.data()};
    for (int it = 0; it < p.iterations; ++it) {
      if (workers > 1) {
        sync.arrive_and_wait(); // every row of P is final before any thread reads its neighbours
      }
      iterate_rows(ring, src, dst, n, r0, r1, p,
                   &hits_[static_cast<std::size_t>(w) * iters + static_cast<std::size_t>(it)]);
      std::swap(src, other);
      std::swap(dst, back);
    }
  };
  if (workers == 1) {
    work(0);
  } else {
    std::vector<std::jthread> pool;
    pool.reserve(static_cast<std::size_t>(workers - 1));
    for (int w = 1; w < workers; ++w) {
      pool.emplace_back(work, w);
    }
    work(0);
  }
  collided_.assign(iters, p.collide && !p.cull ? 1 : 0);
  if (p.collide && p.cull) {
    for (std::size_t w = 0; w < static_cast<std::size_t>(workers); ++w) {
      for (std::size_t it = 0; it < iters; ++it) {
        collided_[it] = static_cast<std::uint8_t>(collided_[it] | hits_[w * iters + it]);
      }
    }
  }
  // After an odd number of iterations the result sits in B: swap it into the state.
  if (p.iterations % 2 == 1) {
    s.x.swap(bx_);
    s.y.swap(by_);
    s.z.swap(bz_);
  }
}

} // namespace clothsoc::kernel
