#include "kernel/metrics.hpp"

#include "kernel/grid.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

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

// Writes the relative stretch |l - l0| / l0 of pass p's constraints with a
// finite length to out from index k on, row by row in the order of the passes'
// loops; returns the new end. A row is computed whole (vectorised) and redone
// one by one only when a length in it is not finite.
std::size_t stretch_values(const State& s, const Pass& p, int n, double l0, double* out, std::size_t k) {
  const int c_first = p.c_lo;
  const int c_last = n - 1 - p.c_hi;
  if (c_last < c_first) {
    return k;
  }
  const auto width = static_cast<Eigen::Index>(c_last - c_first + 1);
  const float* x = s.x.data();
  const float* y = s.y.data();
  const float* z = s.z.data();
  for (int r = p.r_lo; r <= n - 1 - p.r_hi; ++r) {
    const Eigen::Index a0 = static_cast<Eigen::Index>(r) * n + c_first;
    const Eigen::Index b0 = static_cast<Eigen::Index>(r + p.dr) * n + (c_first + p.dc);
    const auto length = [&](Eigen::Index j) {
      const double dx = static_cast<double>(x[a0 + j]) - static_cast<double>(x[b0 + j]);
      const double dy = static_cast<double>(y[a0 + j]) - static_cast<double>(y[b0 + j]);
      const double dz = static_cast<double>(z[a0 + j]) - static_cast<double>(z[b0 + j]);
      return std::sqrt(dx * dx + dy * dy + dz * dz);
    };
    double* o = out + k;
    int bad = 0;
    for (Eigen::Index j = 0; j < width; ++j) {
      const double l = length(j);
      bad |= static_cast<int>(!(l - l == 0.0)); // NaN for a NaN or an Inf
      o[j] = std::abs(l - l0) / l0;
    }
    if (bad == 0) {
      k += static_cast<std::size_t>(width);
      continue;
    }
    for (Eigen::Index j = 0; j < width; ++j) {
      const double l = length(j);
      if (std::isfinite(l)) {
        out[k++] = std::abs(l - l0) / l0;
      }
    }
  }
  return k;
}

// The nearest-rank p99 of values[0, count) given the values at or above a
// threshold (tail, in any order): the exact value when the threshold is at or
// below it, else nth_element over all the values (reordering them).
double p99_of(std::vector<double>& values, std::size_t count, std::vector<double>& tail, bool has_tail) {
  const std::size_t k = p99_rank(count);
  const std::size_t below = count - tail.size();
  if (has_tail && k >= below) {
    const auto at = tail.begin() + static_cast<std::ptrdiff_t>(k - below);
    std::nth_element(tail.begin(), at, tail.end());
    return *at;
  }
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(k);
  std::nth_element(values.begin(), at, values.begin() + static_cast<std::ptrdiff_t>(count));
  return *at;
}

} // namespace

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
  const Eigen::Index count = state.x.size();

  // Stretch, family by family, over the passes of that family, in the passes'
  // order: the values of each family are summed in that order, so the mean is
  // the one a plain loop gives.
  if (n >= 2) {
    std::array<std::size_t, kFamilies> counts{};
    for (int f = 0; f < kFamilies; ++f) {
      const auto family = static_cast<Family>(f);
      std::size_t total = 0;
      for (const Pass& p : kPasses) {
        total += p.family == family ? pass_count(p, n) : 0;
      }
      std::vector<double>& values = values_[static_cast<std::size_t>(f)];
      if (values.size() < total) {
        values.resize(total);
      }
      const double l0 = static_cast<double>(rest_.of(family));
      std::size_t k = 0;
      for (const Pass& p : kPasses) {
        if (p.family == family) {
          k = stretch_values(state, p, n, l0, values.data(), k);
        }
      }
      counts[static_cast<std::size_t>(f)] = k;
    }
    // A threshold just below the p99 from a sample of the values: the p99 is
    // then found among the values at or above it (about 1.5 % of them).
    constexpr std::size_t kSample = 4096;
    constexpr std::size_t kLeast = 8 * kSample; // fewer values: nth_element over all of them
    std::array<double, kFamilies> threshold{};
    std::array<bool, kFamilies> has_tail{};
    for (std::size_t f = 0; f < static_cast<std::size_t>(kFamilies); ++f) {
      tails_[f].clear();
      if (counts[f] < kLeast) {
        continue;
      }
      const std::size_t stride = counts[f] / kSample;
      sample_.clear();
      for (std::size_t j = 0; j < kSample; ++j) {
        sample_.push_back(values_[f][j * stride + (j * 7919) % stride]); // jittered: no column aliasing
      }
      const auto at = sample_.begin() + static_cast<std::ptrdiff_t>(kSample * 985 / 1000);
      std::nth_element(sample_.begin(), at, sample_.end());
      threshold[f] = *at;
      has_tail[f] = true;
    }
    // Sums (in order), maxima and tails, the three families together so that
    // their sums' additions overlap.
    std::array<double, kFamilies> sum{}, largest{};
    const double* v0 = values_[0].data();
    const double* v1 = values_[1].data();
    const double* v2 = values_[2].data();
    const std::size_t common = std::min({counts[0], counts[1], counts[2]});
    for (std::size_t i = 0; i < common; ++i) {
      const double a = v0[i], b = v1[i], c = v2[i];
      sum[0] += a;
      sum[1] += b;
      sum[2] += c;
      largest[0] = std::max(largest[0], a);
      largest[1] = std::max(largest[1], b);
      largest[2] = std::max(largest[2], c);
      if (has_tail[0] && a >= threshold[0]) {
        tails_[0].push_back(a);
      }
      if (has_tail[1] && b >= threshold[1]) {
        tails_[1].push_back(b);
      }
      if (has_tail[2] && c >= threshold[2]) {
        tails_[2].push_back(c);
      }
    }
    for (std::size_t f = 0; f < static_cast<std::size_t>(kFamilies); ++f) {
      const double* v = values_[f].data();
      for (std::size_t i = common; i < counts[f]; ++i) {
        sum[f] += v[i];
        largest[f] = std::max(largest[f], v[i]);
        if (has_tail[f] && v[i] >= threshold[f]) {
          tails_[f].push_back(v[i]);
        }
      }
      StretchStats& st = m.stretch[f];
      st.count = counts[f];
      if (counts[f] == 0) {
        continue;
      }
      st.mean = sum[f] / static_cast<double>(counts[f]);
      st.max = largest[f];
      st.p99 = p99_of(values_[f], counts[f], tails_[f], has_tail[f]);
    }
  }

  // Penetration, energy and non-finite vertices, in one sweep.
  const bool reference = scene.model == Model::Reference;
  const double gx = reference ? 0.0 : static_cast<double>(scene.gravity[0]);
  const double gy = reference ? 0.0 : static_cast<double>(scene.gravity[1]);
  const double gz = reference ? -1.0 : static_cast<double>(scene.gravity[2]);
  const auto deeper = [&m](double depth, Eigen::Index i) {
    if (depth > m.penetration) {
      m.penetration = depth;
      m.penetration_vertex = static_cast<std::int64_t>(i);
    }
  };
  for (Eigen::Index i = 0; i < count; ++i) {
    const double px = state.x[i], py = state.y[i], pz = state.z[i];
    const double vx = state.vx[i], vy = state.vy[i], vz = state.vz[i];
    if (!finite_vertex(state, i)) {
      if (m.non_finite == 0) {
        m.first_non_finite = static_cast<std::int64_t>(i);
      }
      ++m.non_finite;
    }
    if (scene.sphere) {
      const double cx = px - static_cast<double>(scene.sphere->center[0]);
      const double cy = py - static_cast<double>(scene.sphere->center[1]);
      const double cz = pz - static_cast<double>(scene.sphere->center[2]);
      deeper(static_cast<double>(scene.sphere->radius) - std::sqrt(cx * cx + cy * cy + cz * cz), i);
    }
    if (scene.plane) {
      const auto& nrm = scene.plane->normal;
      const double height =
          static_cast<double>(nrm[0]) * px + static_cast<double>(nrm[1]) * py + static_cast<double>(nrm[2]) * pz;
      deeper(static_cast<double>(scene.plane->offset) - height, i);
    }
    m.energy.kinetic += 0.5 * (vx * vx + vy * vy + vz * vz);
    m.energy.potential -= gx * px + gy * py + gz * pz;
  }
  m.energy.total = m.energy.kinetic + m.energy.potential;
  return m;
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
