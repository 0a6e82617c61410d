#include "kernel/metrics.hpp"

#include "kernel/grid.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace clothsoc::kernel {

namespace {

bool finite_vertex(const State& s, Eigen::Index i) {
  return std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && std::isfinite(s.z[i]) && std::isfinite(s.vx[i]) &&
         std::isfinite(s.vy[i]) && std::isfinite(s.vz[i]);
}

// The nearest rank of the p99 among count values, 0-based: the smallest value
// with at least 99 % of the values at or below it.
std::size_t p99_rank(std::size_t count) {
  const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(count)));
  return std::max<std::size_t>(rank, 1) - 1;
}

void check_sizes(const Scene& scene, const State& state) {
  const int n = scene.n;
  if (n < 0 || state.n != n || state.size() != static_cast<std::size_t>(n) * static_cast<std::size_t>(n) ||
      state.y.size() != state.x.size() || state.z.size() != state.x.size() || state.vx.size() != state.x.size() ||
      state.vy.size() != state.x.size() || state.vz.size() != state.x.size()) {
    throw std::invalid_argument("compute_metrics: the state (n = " + std::to_string(state.n) + ", " +
                                std::to_string(state.size()) + " vertices) is not the scene's " + std::to_string(n) +
                                "x" + std::to_string(n) + " grid");
  }
}

// The relative stretch |l - l0| / l0 of the constraints a = a0 + j, b = b0 + j
// for j in [0, width) (one row of a pass), written to out; returns false, with
// out not to be used, when a length among them is not finite. Vectorised.
bool stretch_row(const State& s, Eigen::Index a0, Eigen::Index b0, Eigen::Index width, double l0, double* out) {
  const float* x = s.x.data();
  const float* y = s.y.data();
  const float* z = s.z.data();
  int bad = 0;
  for (Eigen::Index j = 0; j < width; ++j) {
    const double dx = static_cast<double>(x[a0 + j]) - static_cast<double>(x[b0 + j]);
    const double dy = static_cast<double>(y[a0 + j]) - static_cast<double>(y[b0 + j]);
    const double dz = static_cast<double>(z[a0 + j]) - static_cast<double>(z[b0 + j]);
    const double l = std::sqrt(dx * dx + dy * dy + dz * dz);
    bad |= static_cast<int>(!(l - l == 0.0)); // NaN for a NaN or an Inf
    out[j] = std::abs(l - l0) / l0;
  }
  return bad == 0;
}

// The same row one constraint at a time, leaving out those whose length is not
// finite; returns how many it wrote.
std::size_t stretch_row_finite(const State& s, Eigen::Index a0, Eigen::Index b0, Eigen::Index width, double l0,
                               double* out) {
  std::size_t k = 0;
  for (Eigen::Index j = 0; j < width; ++j) {
    const double dx = static_cast<double>(s.x[a0 + j]) - static_cast<double>(s.x[b0 + j]);
    const double dy = static_cast<double>(s.y[a0 + j]) - static_cast<double>(s.y[b0 + j]);
    const double dz = static_cast<double>(s.z[a0 + j]) - static_cast<double>(s.z[b0 + j]);
    const double l = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (std::isfinite(l)) {
      out[k++] = std::abs(l - l0) / l0;
    }
  }
  return k;
}

// Over v[0, count): the largest value and 0, as a loop of std::max from 0 gives
// it (a NaN is passed over), into `largest`; and the values at or above
// threshold appended in their order to out[kept...] (out has room for 8 more
// than it keeps); returns the new count. With AVX-512 eight values at a time
// (the largest of numbers does not depend on the order they are taken in, and
// few values pass the threshold: a group with none is one test).
#if defined(__AVX512F__)
#pragma GCC diagnostic push
// GCC 12's own _mm512_max_pd leaves a placeholder it then calls uninitialised.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
std::size_t scan_chunk(const double* v, std::size_t count, double threshold, double* out, std::size_t kept,
                       double& largest) {
  std::size_t i = 0;
  double m = largest;
#if defined(__AVX512F__)
  __m512d top = _mm512_set1_pd(m);
  const __m512d at_least = _mm512_set1_pd(threshold);
  for (; i + 8 <= count; i += 8) {
    const __m512d x = _mm512_loadu_pd(v + i);
    top = _mm512_max_pd(x, top); // a NaN in x: top is kept
    const __mmask8 keep = _mm512_cmp_pd_mask(x, at_least, _CMP_GE_OQ);
    if (keep != 0) {
      _mm512_storeu_pd(out + kept, _mm512_maskz_compress_pd(keep, x));
      kept += static_cast<std::size_t>(std::popcount(static_cast<unsigned>(keep)));
    }
  }
  alignas(64) std::array<double, 8> lanes{};
  _mm512_store_pd(lanes.data(), top);
  for (const double l : lanes) {
    m = std::max(m, l);
  }
#endif
  for (; i < count; ++i) {
    m = std::max(m, v[i]);
    out[kept] = v[i];
    kept += static_cast<std::size_t>(v[i] >= threshold);
  }
  largest = m;
  return kept;
}
#if defined(__AVX512F__)
#pragma GCC diagnostic pop
#endif

// One family's stretch values in their order (its passes in kPasses' order,
// rows outer, columns inner; constraints with a non-finite length left out),
// handed out a chunk at a time, so that they are summed while in cache rather
// than written to memory and read back. Resumes mid-row.
class FamilyCursor {
public:
  FamilyCursor(Family family, int n, double l0) : n_(n), l0_(l0) {
    for (const Pass& p : kPasses) {
      if (p.family == family && pass_count(p, n) > 0) {
        passes_[count_++] = &p;
      }
    }
    if (count_ > 0) {
      start_pass();
    }
  }

  // Writes up to room values to out; returns how many (0: none left).
  std::size_t fill(const State& s, double* out, std::size_t room) {
    std::size_t k = 0;
    while (k < room && pass_ < count_) {
      const Pass& p = *passes_[pass_];
      const auto width = std::min<Eigen::Index>(c_last_ + 1 - c_, static_cast<Eigen::Index>(room - k));
      const Eigen::Index a0 = static_cast<Eigen::Index>(r_) * n_ + c_;
      const Eigen::Index b0 = static_cast<Eigen::Index>(r_ + p.dr) * n_ + (c_ + p.dc);
      if (stretch_row(s, a0, b0, width, l0_, out + k)) {
        k += static_cast<std::size_t>(width);
      } else {
        k += stretch_row_finite(s, a0, b0, width, l0_, out + k);
      }
      c_ += static_cast<int>(width);
      if (c_ > c_last_) {
        c_ = passes_[pass_]->c_lo;
        if (++r_ > r_last_) {
          ++pass_;
          if (pass_ < count_) {
            start_pass();
          }
        }
      }
    }
    return k;
  }

private:
  void start_pass() {
    const Pass& p = *passes_[pass_];
    r_ = p.r_lo;
    r_last_ = n_ - 1 - p.r_hi;
    c_ = p.c_lo;
    c_last_ = n_ - 1 - p.c_hi;
  }

  int n_;
  double l0_;
  std::array<const Pass*, kPasses.size()> passes_{};
  int count_ = 0, pass_ = 0;
  int r_ = 0, r_last_ = 0, c_ = 0, c_last_ = 0;
};

// The family's stretch value of its constraint number idx (counted over its
// passes as if every length were finite), or NaN when that length is not finite.
double stretch_at(const State& s, Family family, int n, double l0, std::size_t idx) {
  for (const Pass& p : kPasses) {
    if (p.family != family) {
      continue;
    }
    const std::size_t count = pass_count(p, n);
    if (idx >= count) {
      idx -= count;
      continue;
    }
    const auto width = static_cast<std::size_t>(n - p.c_lo - p.c_hi);
    const int r = p.r_lo + static_cast<int>(idx / width);
    const int c = p.c_lo + static_cast<int>(idx % width);
    double v = 0.0;
    const Eigen::Index a = static_cast<Eigen::Index>(r) * n + c;
    const Eigen::Index b = static_cast<Eigen::Index>(r + p.dr) * n + (c + p.dc);
    return stretch_row_finite(s, a, b, 1, l0, &v) == 1 ? v : std::numeric_limits<double>::quiet_NaN();
  }
  return std::numeric_limits<double>::quiet_NaN();
}

} // namespace

// The per-vertex part of the metrics, a run of vertices at a time in vertex
// order: the non-finite vertices and the deepest one are found here (in that
// order, as a plain loop finds them), and each vertex's kinetic and potential
// terms are left in buffers for the energy's sums, which the caller makes in
// vertex order (beside the stretch sums, where their additions overlap).
class VertexTerms {
public:
  static constexpr Eigen::Index kRun = 2048; // the most vertices a next() gives

  VertexTerms(const Scene& scene, const State& state, FrameMetrics& m) : state_(state), m_(m) {
    const bool reference = scene.model == Model::Reference;
    gx_ = reference ? 0.0 : static_cast<double>(scene.gravity[0]);
    gy_ = reference ? 0.0 : static_cast<double>(scene.gravity[1]);
    gz_ = reference ? -1.0 : static_cast<double>(scene.gravity[2]);
    if (scene.sphere) {
      sphere_ = true;
      sx_ = static_cast<double>(scene.sphere->center[0]);
      sy_ = static_cast<double>(scene.sphere->center[1]);
      sz_ = static_cast<double>(scene.sphere->center[2]);
      radius_ = static_cast<double>(scene.sphere->radius);
    }
    if (scene.plane) {
      plane_ = true;
      nx_ = static_cast<double>(scene.plane->normal[0]);
      ny_ = static_cast<double>(scene.plane->normal[1]);
      nz_ = static_cast<double>(scene.plane->normal[2]);
      offset_ = static_cast<double>(scene.plane->offset);
    }
  }

  // The next run of vertices: returns how many (0: none left); their terms are
  // kinetic()[0, count) and potential()[0, count).
  Eigen::Index next() {
    const Eigen::Index lo = next_;
    const Eigen::Index len = std::min(kRun, state_.x.size() - lo);
    next_ += len;
    const float* x = state_.x.data() + lo;
    const float* y = state_.y.data() + lo;
    const float* z = state_.z.data() + lo;
    const float* vx = state_.vx.data() + lo;
    const float* vy = state_.vy.data() + lo;
    const float* vz = state_.vz.data() + lo;
    // The largest magnitude's bits: at or above an Inf's for an Inf or a NaN.
    std::uint32_t worst = 0;
    for (const float* a : {x, y, z, vx, vy, vz}) {
      for (Eigen::Index j = 0; j < len; ++j) {
        worst = std::max(worst, std::bit_cast<std::uint32_t>(a[j]) & 0x7fffffffu);
      }
    }
    if (worst >= 0x7f800000u) {
      for (Eigen::Index i = lo; i < lo + len; ++i) {
        if (!finite_vertex(state_, i)) {
          if (m_.non_finite == 0) {
            m_.first_non_finite = static_cast<std::int64_t>(i);
          }
          ++m_.non_finite;
        }
      }
    }
    const double gx = gx_, gy = gy_, gz = gz_; // locals: the loops vectorise only so
    for (Eigen::Index j = 0; j < len; ++j) {
      const double px = x[j], py = y[j], pz = z[j];
      const double ux = vx[j], uy = vy[j], uz = vz[j];
      kinetic_[j] = 0.5 * (ux * ux + uy * uy + uz * uz);
      potential_[j] = gx * px + gy * py + gz * pz;
    }
    // Depths below the colliders' surfaces; a run is scanned in order (sphere,
    // then plane, vertex by vertex, as a plain loop) only when one of its depths
    // is deeper than the deepest so far (a NaN never is).
    const double deepest = m_.penetration;
    int deeper = 0;
    if (sphere_) {
      const double sx = sx_, sy = sy_, sz = sz_, radius = radius_;
      for (Eigen::Index j = 0; j < len; ++j) {
        const double cx = static_cast<double>(x[j]) - sx;
        const double cy = static_cast<double>(y[j]) - sy;
        const double cz = static_cast<double>(z[j]) - sz;
        const double d = radius - std::sqrt(cx * cx + cy * cy + cz * cz);
        sphere_depth_[j] = d;
        deeper |= static_cast<int>(d > deepest);
      }
    }
    if (plane_) {
      const double nx = nx_, ny = ny_, nz = nz_, offset = offset_;
      for (Eigen::Index j = 0; j < len; ++j) {
        const double height =
            nx * static_cast<double>(x[j]) + ny * static_cast<double>(y[j]) + nz * static_cast<double>(z[j]);
        const double d = offset - height;
        plane_depth_[j] = d;
        deeper |= static_cast<int>(d > deepest);
      }
    }
    if (deeper != 0) {
      for (Eigen::Index j = 0; j < len; ++j) {
        if (sphere_ && sphere_depth_[j] > m_.penetration) {
          m_.penetration = sphere_depth_[j];
          m_.penetration_vertex = static_cast<std::int64_t>(lo + j);
        }
        if (plane_ && plane_depth_[j] > m_.penetration) {
          m_.penetration = plane_depth_[j];
          m_.penetration_vertex = static_cast<std::int64_t>(lo + j);
        }
      }
    }
    return len;
  }

  const double* kinetic() const { return kinetic_.data(); }
  const double* potential() const { return potential_.data(); }

private:
  const State& state_;
  FrameMetrics& m_;
  Eigen::Index next_ = 0;
  double gx_ = 0.0, gy_ = 0.0, gz_ = 0.0;
  bool sphere_ = false, plane_ = false;
  double sx_ = 0.0, sy_ = 0.0, sz_ = 0.0, radius_ = 0.0, nx_ = 0.0, ny_ = 0.0, nz_ = 0.0, offset_ = 0.0;
  std::array<double, kRun> kinetic_{}, potential_{}, sphere_depth_{}, plane_depth_{};
};

double FrameMetrics::max_stretch() const {
  double m = 0.0;
  for (const StretchStats& s : stretch) {
    m = std::max(m, s.max);
  }
  return m;
}

FrameMetrics compute_metrics(const Scene& scene, const State& state) {
  check_sizes(scene, state);
  return FrameMeter(scene)(state);
}

FrameMeter::FrameMeter(const Scene& scene) : scene_(scene) {
  if (scene.n >= 2) {
    rest_ = rest_lengths(scene);
  }
}

FrameMetrics FrameMeter::operator()(const State& state) {
  const Scene& scene = scene_;
  check_sizes(scene, state);
  const int n = scene.n;
  FrameMetrics m;
  // Heap: its buffers are too large for the stack of a kernel's thread.
  const auto vertices = std::make_unique<VertexTerms>(scene, state, m);
  double kinetic = 0.0, potential = 0.0;
  if (n >= 2) {
    stretch(state, m, *vertices, kinetic, potential);
  }
  // What is left of the energy's sums (all of it without stretch values).
  while (const Eigen::Index len = vertices->next()) {
    const double* ke = vertices->kinetic();
    const double* pe = vertices->potential();
    for (Eigen::Index j = 0; j < len; ++j) {
      kinetic += ke[j];
      potential -= pe[j];
    }
  }
  m.energy.kinetic = kinetic;
  m.energy.potential = potential;
  m.energy.total = kinetic + potential;
  return m;
}

void FrameMeter::stretch(const State& state, FrameMetrics& m, VertexTerms& vertices, double& kinetic,
                         double& potential) {
  const int n = scene_.n;
  std::array<double, kFamilies> l0{};
  std::array<std::size_t, kFamilies> total{};
  for (std::size_t f = 0; f < static_cast<std::size_t>(kFamilies); ++f) {
    const auto family = static_cast<Family>(f);
    l0[f] = static_cast<double>(rest_.of(family));
    for (const Pass& p : kPasses) {
      total[f] += p.family == family ? pass_count(p, n) : 0;
    }
  }
  // A threshold just below the p99, from a sample of the constraints: the p99
  // is then found among the values at or above it (about 1.5 % of them),
  // collected as they are summed. Any threshold gives the same p99 (when it
  // lies above the p99 every value is measured again and the p99 taken among
  // all of them); a good one saves that. Few values: all of them are kept.
  constexpr std::size_t kSample = 4096;
  constexpr std::size_t kLeast = 8 * kSample;
  std::array<double, kFamilies> threshold{};
  for (std::size_t f = 0; f < static_cast<std::size_t>(kFamilies); ++f) {
    threshold[f] = -std::numeric_limits<double>::infinity();
    if (total[f] < kLeast) {
      continue;
    }
    const std::size_t stride = total[f] / kSample;
    sample_.clear();
    for (std::size_t j = 0; j < kSample; ++j) {
      // Jittered: no column aliasing.
      const double v = stretch_at(state, static_cast<Family>(f), n, l0[f], j * stride + (j * 7919) % stride);
      if (!std::isnan(v)) {
        sample_.push_back(v);
      }
    }
    if (sample_.size() >= kSample / 2) {
      const auto at = sample_.begin() + static_cast<std::ptrdiff_t>(sample_.size() * 985 / 1000);
      std::nth_element(sample_.begin(), at, sample_.end());
      threshold[f] = *at;
    }
  }
  // The values of the three families a chunk at a time, each family's summed in
  // its own order (so the mean is the one a plain loop gives), the three sums
  // interleaved so that their additions overlap; the chunks stay in cache.
  constexpr std::size_t kChunk = 2048;
  std::array<FamilyCursor, kFamilies> cursor{FamilyCursor(Family::Edge, n, l0[0]), FamilyCursor(Family::Bend, n, l0[1]),
                                             FamilyCursor(Family::Diagonal, n, l0[2])};
  std::array<double*, kFamilies> chunk{}, tail{};
  for (std::size_t f = 0; f < static_cast<std::size_t>(kFamilies); ++f) {
    chunks_[f].resize(kChunk);
    chunk[f] = chunks_[f].data();
    if (tails_[f].size() < total[f] + 8) {
      tails_[f].resize(total[f] + 8); // room for every value: written without a test of the room
    }
    tail[f] = tails_[f].data();
  }
  std::array<double, kFamilies> sum{}, largest{};
  std::array<std::size_t, kFamilies> count{}, tails{};
  for (;;) {
    std::array<std::size_t, kFamilies> got{};
    for (std::size_t f = 0; f < static_cast<std::size_t>(kFamilies); ++f) {
      got[f] = cursor[f].fill(state, chunk[f], kChunk);
      count[f] += got[f];
    }
    if (got[0] + got[1] + got[2] == 0) {
      break;
    }
    // The next vertices too, while their rows are in cache (the first passes
    // of each family walk the rows at the rate the vertices are taken here).
    const auto runs = static_cast<std::size_t>(vertices.next());
    // The sums: nothing but the chains of additions in these loops, which bound
    // them (five together: the three families' and the energy's two); the
    // maxima and the tails below, vectorised.
    const double* v0 = chunk[0];
    const double* v1 = chunk[1];
    const double* v2 = chunk[2];
    const double* ke = vertices.kinetic();
    const double* pe = vertices.potential();
    const std::size_t common = std::min({got[0], got[1], got[2]});
    const std::size_t both = std::min(common, runs);
    double s0 = sum[0], s1 = sum[1], s2 = sum[2], k = kinetic, p = potential;
    for (std::size_t i = 0; i < both; ++i) {
      s0 += v0[i];
      s1 += v1[i];
      s2 += v2[i];
      k += ke[i];
      p -= pe[i];
    }
    for (std::size_t i = both; i < common; ++i) {
      s0 += v0[i];
      s1 += v1[i];
      s2 += v2[i];
    }
    for (std::size_t i = both; i < runs; ++i) {
      k += ke[i];
      p -= pe[i];
    }
    sum = {s0, s1, s2};
    kinetic = k;
    potential = p;
    for (std::size_t f = 0; f < static_cast<std::size_t>(kFamilies); ++f) {
      const double* v = chunk[f];
      double sf = sum[f];
      for (std::size_t i = common; i < got[f]; ++i) {
        sf += v[i];
      }
      sum[f] = sf;
      tails[f] = scan_chunk(v, got[f], threshold[f], tail[f], tails[f], largest[f]);
    }
  }
  for (std::size_t f = 0; f < static_cast<std::size_t>(kFamilies); ++f) {
    StretchStats& st = m.stretch[f];
    st.count = count[f];
    if (count[f] == 0) {
      continue;
    }
    st.mean = sum[f] / static_cast<double>(count[f]);
    st.max = largest[f];
    const std::size_t k = p99_rank(count[f]);
    const std::size_t below = count[f] - tails[f];
    if (k >= below) {
      const auto at = tails_[f].begin() + static_cast<std::ptrdiff_t>(k - below);
      std::nth_element(tails_[f].begin(), at, tails_[f].begin() + static_cast<std::ptrdiff_t>(tails[f]));
      st.p99 = *at;
      continue;
    }
    // The threshold missed (or a value is NaN): every value again, the p99 among all.
    std::vector<double>& values = values_[f];
    if (values.size() < count[f]) {
      values.resize(count[f]);
    }
    FamilyCursor again(static_cast<Family>(f), n, l0[f]);
    std::size_t k_all = 0;
    while (const std::size_t got = again.fill(state, values.data() + k_all, count[f] - k_all)) {
      k_all += got;
    }
    const auto at = values.begin() + static_cast<std::ptrdiff_t>(k);
    std::nth_element(values.begin(), at, values.begin() + static_cast<std::ptrdiff_t>(count[f]));
    st.p99 = *at;
  }
}

std::int64_t first_non_finite(const State& state) {
  const Eigen::Index count = state.x.size();
  const std::array<const float*, 6> arrays{state.x.data(),  state.y.data(),  state.z.data(),
                                           state.vx.data(), state.vy.data(), state.vz.data()};
  constexpr Eigen::Index kBlock = 4096;
  for (Eigen::Index lo = 0; lo < count; lo += kBlock) {
    const Eigen::Index hi = std::min(count, lo + kBlock);
    // The largest magnitude's bits: at or above an Inf's for an Inf or a NaN.
    std::uint32_t worst = 0;
    for (const float* a : arrays) {
      for (Eigen::Index i = lo; i < hi; ++i) {
        worst = std::max(worst, std::bit_cast<std::uint32_t>(a[i]) & 0x7fffffffu);
      }
    }
    if (worst >= 0x7f800000u) {
      for (Eigen::Index i = lo; i < hi; ++i) {
        if (!finite_vertex(state, i)) {
          return static_cast<std::int64_t>(i);
        }
      }
    }
  }
  return -1;
}

double clearance(const Scene& scene, const State& state) {
  double least = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < state.x.size(); ++i) {
    const double px = state.x[i], py = state.y[i], pz = state.z[i];
    if (scene.sphere) {
      const double dx = px - static_cast<double>(scene.sphere->center[0]);
      const double dy = py - static_cast<double>(scene.sphere->center[1]);
      const double dz = pz - static_cast<double>(scene.sphere->center[2]);
      least = std::min(least, std::sqrt(dx * dx + dy * dy + dz * dz) - static_cast<double>(scene.sphere->radius));
    }
    if (scene.plane) {
      const auto& nrm = scene.plane->normal;
      least = std::min(least, static_cast<double>(nrm[0]) * px + static_cast<double>(nrm[1]) * py +
                                  static_cast<double>(nrm[2]) * pz - static_cast<double>(scene.plane->offset));
    }
  }
  return least;
}

Distance distance(const State& a, const State& b) {
  if (a.n != b.n || a.size() != b.size() || a.y.size() != a.x.size() || a.z.size() != a.x.size() ||
      b.y.size() != b.x.size() || b.z.size() != b.x.size()) {
    throw std::invalid_argument("distance: states of different sizes (n = " + std::to_string(a.n) + " with " +
                                std::to_string(a.size()) + " vertices, n = " + std::to_string(b.n) + " with " +
                                std::to_string(b.size()) + ")");
  }
  Distance d;
  if (a.size() == 0) {
    return d;
  }
  double sum_sq = 0.0;
  for (Eigen::Index i = 0; i < a.x.size(); ++i) {
    const double dx = static_cast<double>(a.x[i]) - static_cast<double>(b.x[i]);
    const double dy = static_cast<double>(a.y[i]) - static_cast<double>(b.y[i]);
    const double dz = static_cast<double>(a.z[i]) - static_cast<double>(b.z[i]);
    const double sq = dx * dx + dy * dy + dz * dz;
    sum_sq += sq;
    const double dist = std::sqrt(sq);
    if (!(dist <= d.max)) { // also takes a NaN, so it is not hidden
      d.max = dist;
    }
  }
  d.rms = std::sqrt(sum_sq / static_cast<double>(a.size()));
  return d;
}

void RunMetrics::add(const FrameMetrics& frame) {
  for (std::size_t f = 0; f < static_cast<std::size_t>(kFamilies); ++f) {
    max_stretch_[f] = std::max(max_stretch_[f], frame.stretch[f].max);
    sum_max_stretch_[f] += frame.stretch[f].max;
    sum_mean_stretch_[f] += frame.stretch[f].mean;
  }
  max_penetration_ = std::max(max_penetration_, frame.penetration);
  double weighted = 0.0;
  std::size_t count = 0;
  for (const StretchStats& st : frame.stretch) {
    weighted += st.mean * static_cast<double>(st.count);
    count += st.count;
  }
  sum_pooled_mean_ += count > 0 ? weighted / static_cast<double>(count) : 0.0;
  sum_frame_max_ += frame.max_stretch();

  const double e = frame.energy.total;
  if (!has_reference_energy_ && std::isfinite(e)) {
    reference_energy_ = e; // the initial state's energy, or the first finite one
    has_reference_energy_ = true;
  }
  if (frames_ > 0 && std::isfinite(e) && std::isfinite(last_energy_)) {
    // Scaled by the larger of |E_{k-1}| and |E_ref|: the potential's zero (z = 0)
    // is arbitrary, so |E_{k-1}| alone can be near 0 while nothing gains energy.
    const double scale = std::max(std::abs(last_energy_), std::abs(reference_energy_));
    double growth = 0.0;
    if (scale != 0.0) {
      growth = (e - last_energy_) / scale;
    } else if (e > 0.0) {
      growth = std::numeric_limits<double>::infinity();
    }
    max_energy_growth_ = std::max(max_energy_growth_, growth);
  }
  last_energy_ = e;

  if (frame.non_finite > 0 && first_non_finite_frame_ < 0) {
    first_non_finite_frame_ = static_cast<std::int64_t>(frames_);
    first_non_finite_vertex_ = frame.first_non_finite;
  }
  non_finite_total_ += frame.non_finite;
  ++frames_;
}

double RunMetrics::max_stretch() const {
  double m = 0.0;
  for (const double v : max_stretch_) {
    m = std::max(m, v);
  }
  return m;
}

} // namespace clothsoc::kernel
