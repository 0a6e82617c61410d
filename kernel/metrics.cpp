#include "kernel/metrics.hpp"

#include "kernel/grid.hpp"

#include <algorithm>
#include <cmath>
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

// Mean, nearest-rank p99 and max of the values; reorders them.
StretchStats summarize(std::vector<double>& values) {
  StretchStats st;
  st.count = values.size();
  if (values.empty()) {
    return st;
  }
  double sum = 0.0;
  double largest = 0.0;
  for (const double v : values) {
    sum += v;
    largest = std::max(largest, v);
  }
  st.mean = sum / static_cast<double>(values.size());
  st.max = largest;
  // Nearest rank: the smallest value with at least 99 % of the values at or below it.
  const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(values.size())));
  const auto k = static_cast<std::ptrdiff_t>(std::max<std::size_t>(rank, 1) - 1);
  std::nth_element(values.begin(), values.begin() + k, values.end());
  st.p99 = values[static_cast<std::size_t>(k)];
  return st;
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
  const int n = scene.n;
  if (n < 0 || state.n != n || state.size() != static_cast<std::size_t>(n) * static_cast<std::size_t>(n) ||
      state.y.size() != state.x.size() || state.z.size() != state.x.size() || state.vx.size() != state.x.size() ||
      state.vy.size() != state.x.size() || state.vz.size() != state.x.size()) {
    throw std::invalid_argument("compute_metrics: the state (n = " + std::to_string(state.n) + ", " +
                                std::to_string(state.size()) + " vertices) is not the scene's " + std::to_string(n) +
                                "x" + std::to_string(n) + " grid");
  }
  FrameMetrics m;
  const Eigen::Index count = state.x.size();

  // Stretch, family by family, over the passes of that family.
  if (n >= 2) {
    const RestLengths rest = rest_lengths(make_grid(scene));
    std::vector<double> values;
    for (int f = 0; f < kFamilies; ++f) {
      const auto family = static_cast<Family>(f);
      const double l0 = static_cast<double>(rest.of(family));
      values.clear();
      for (const Pass& p : kPasses) {
        if (p.family != family) {
          continue;
        }
        for (int r = p.r_lo; r <= n - 1 - p.r_hi; ++r) {
          for (int c = p.c_lo; c <= n - 1 - p.c_hi; ++c) {
            const Eigen::Index a = static_cast<Eigen::Index>(r) * n + c;
            const Eigen::Index b = static_cast<Eigen::Index>(r + p.dr) * n + (c + p.dc);
            const double dx = static_cast<double>(state.x[a]) - static_cast<double>(state.x[b]);
            const double dy = static_cast<double>(state.y[a]) - static_cast<double>(state.y[b]);
            const double dz = static_cast<double>(state.z[a]) - static_cast<double>(state.z[b]);
            const double l = std::sqrt(dx * dx + dy * dy + dz * dz);
            if (std::isfinite(l)) {
              values.push_back(std::abs(l - l0) / l0);
            }
          }
        }
      }
      m.stretch[static_cast<std::size_t>(f)] = summarize(values);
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
