// Per-frame error metrics (kernel/metrics.hpp) and the drawing-only vertex
// normals (kernel/normals.hpp).
#include "kernel/metrics.hpp"

#include "kernel/grid.hpp"
#include "kernel/normals.hpp"
#include "kernel/rsqrt.hpp"
#include "kernel/topology.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {

using clothsoc::kernel::clearance;
using clothsoc::kernel::compute_metrics;
using clothsoc::kernel::compute_normals;
using clothsoc::kernel::distance;
using clothsoc::kernel::Family;
using clothsoc::kernel::FrameMetrics;
using clothsoc::kernel::kPasses;
using clothsoc::kernel::make_grid;
using clothsoc::kernel::Model;
using clothsoc::kernel::Normals;
using clothsoc::kernel::RunMetrics;
using clothsoc::kernel::Scene;
using clothsoc::kernel::State;

constexpr Family kAllFamilies[] = {Family::Edge, Family::Bend, Family::Diagonal};

// The standard scene: n = 32, a 4 x 4 cloth at height 2 over the unit sphere.
Scene standard_scene() {
  Scene s;
  s.sphere = clothsoc::kernel::SphereCollider{};
  return s;
}

std::size_t family_count(Family f, int n) {
  std::size_t total = 0;
  for (const auto& p : kPasses) {
    if (p.family == f) {
      total += clothsoc::kernel::pass_count(p, n);
    }
  }
  return total;
}

Eigen::Index at(int n, int r, int c) {
  return static_cast<Eigen::Index>(r) * n + c;
}

// The metrics by their definition, in plain loops: each family's values in the
// passes' order, summed in that order, the p99 from a full sort; the energy,
// penetration and non-finite vertices in one sweep in vertex order. What
// FrameMeter's faster paths must give bit for bit.
FrameMetrics plain_metrics(const Scene& scene, const State& s) {
  FrameMetrics m;
  const int n = scene.n;
  const auto rest = clothsoc::kernel::rest_lengths(scene);
  for (const Family f : kAllFamilies) {
    std::vector<double> v;
    const double l0 = static_cast<double>(rest.of(f));
    for (const auto& p : kPasses) {
      if (p.family != f) {
        continue;
      }
      for (int r = p.r_lo; r <= n - 1 - p.r_hi; ++r) {
        for (int c = p.c_lo; c <= n - 1 - p.c_hi; ++c) {
          const Eigen::Index a = at(n, r, c), b = at(n, r + p.dr, c + p.dc);
          const double dx = static_cast<double>(s.x[a]) - static_cast<double>(s.x[b]);
          const double dy = static_cast<double>(s.y[a]) - static_cast<double>(s.y[b]);
          const double dz = static_cast<double>(s.z[a]) - static_cast<double>(s.z[b]);
          const double l = std::sqrt(dx * dx + dy * dy + dz * dz);
          if (std::isfinite(l)) {
            v.push_back(std::abs(l - l0) / l0);
          }
        }
      }
    }
    auto& st = m.stretch[static_cast<std::size_t>(f)];
    st.count = v.size();
    if (v.empty()) {
      continue;
    }
    double sum = 0.0;
    for (const double x : v) {
      sum += x;
      st.max = std::max(st.max, x);
    }
    st.mean = sum / static_cast<double>(v.size());
    std::sort(v.begin(), v.end());
    const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(v.size())));
    st.p99 = v[std::max<std::size_t>(rank, 1) - 1];
  }
  const bool reference = scene.model == Model::Reference;
  const double gx = reference ? 0.0 : static_cast<double>(scene.gravity[0]);
  const double gy = reference ? 0.0 : static_cast<double>(scene.gravity[1]);
  const double gz = reference ? -1.0 : static_cast<double>(scene.gravity[2]);
  for (Eigen::Index i = 0; i < s.x.size(); ++i) {
    const double px = s.x[i], py = s.y[i], pz = s.z[i], vx = s.vx[i], vy = s.vy[i], vz = s.vz[i];
    if (!(std::isfinite(px) && std::isfinite(py) && std::isfinite(pz) && std::isfinite(vx) && std::isfinite(vy) &&
          std::isfinite(vz))) {
      m.first_non_finite = m.non_finite == 0 ? i : m.first_non_finite;
      ++m.non_finite;
    }
    const auto deeper = [&](double depth) {
      if (depth > m.penetration) {
        m.penetration = depth;
        m.penetration_vertex = i;
      }
    };
    if (scene.sphere) {
      const double cx = px - static_cast<double>(scene.sphere->center[0]);
      const double cy = py - static_cast<double>(scene.sphere->center[1]);
      const double cz = pz - static_cast<double>(scene.sphere->center[2]);
      deeper(static_cast<double>(scene.sphere->radius) - std::sqrt(cx * cx + cy * cy + cz * cz));
    }
    if (scene.plane) {
      const auto& nrm = scene.plane->normal;
      deeper(static_cast<double>(scene.plane->offset) -
             (static_cast<double>(nrm[0]) * px + static_cast<double>(nrm[1]) * py + static_cast<double>(nrm[2]) * pz));
    }
    m.energy.kinetic += 0.5 * (vx * vx + vy * vy + vz * vz);
    m.energy.potential -= gx * px + gy * py + gz * pz;
  }
  m.energy.total = m.energy.kinetic + m.energy.potential;
  return m;
}

void expect_same_bits(const FrameMetrics& got, const FrameMetrics& want, const std::string& what) {
  for (const Family f : kAllFamilies) {
    const auto& g = got.of(f);
    const auto& w = want.of(f);
    EXPECT_EQ(g.count, w.count) << what;
    // Bits, not values: -0 and NaN would pass a value comparison they should not.
    EXPECT_EQ(std::bit_cast<std::uint64_t>(g.mean), std::bit_cast<std::uint64_t>(w.mean)) << what << " mean";
    EXPECT_EQ(std::bit_cast<std::uint64_t>(g.p99), std::bit_cast<std::uint64_t>(w.p99)) << what << " p99";
    EXPECT_EQ(std::bit_cast<std::uint64_t>(g.max), std::bit_cast<std::uint64_t>(w.max)) << what << " max";
  }
  EXPECT_EQ(std::bit_cast<std::uint64_t>(got.penetration), std::bit_cast<std::uint64_t>(want.penetration)) << what;
  EXPECT_EQ(got.penetration_vertex, want.penetration_vertex) << what;
  for (const auto& [g, w] :
       {std::pair{got.energy.kinetic, want.energy.kinetic}, std::pair{got.energy.potential, want.energy.potential},
        std::pair{got.energy.total, want.energy.total}}) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(g), std::bit_cast<std::uint64_t>(w)) << what << " energy";
  }
  EXPECT_EQ(got.non_finite, want.non_finite) << what;
  EXPECT_EQ(got.first_non_finite, want.first_non_finite) << what;
}

// A grid moved by deterministic noise of the given amplitude (relative to its
// spacing), so that the stretch values spread and the p99 is not a tie.
State noisy_grid(const Scene& scene, float amplitude, std::uint32_t seed) {
  State s = make_grid(scene);
  const float h = scene.size / static_cast<float>(scene.n - 1);
  std::uint32_t x = seed;
  const auto noise = [&] {
    x = x * 1664525u + 1013904223u;
    return (static_cast<float>(x >> 8) / 16777216.0f - 0.5f) * amplitude * h;
  };
  for (Eigen::Index i = 0; i < s.x.size(); ++i) {
    s.x[i] += noise();
    s.y[i] += noise();
    s.z[i] += noise() - 1.2f;
    s.vx[i] = noise();
    s.vy[i] = noise();
    s.vz[i] = noise();
  }
  return s;
}

TEST(KernelMetrics, FrameMeterGivesThePlainDefinitionBitForBit) {
  for (const int n : {2, 3, 17, 130, 300}) {
    for (const bool textbook : {false, true}) {
      Scene scene = standard_scene();
      scene.n = n;
      if (textbook) {
        scene.model = Model::Textbook;
        scene.gravity = {0.1f, -0.3f, -9.8f};
        scene.plane = clothsoc::kernel::PlaneCollider{{0.0f, 0.6f, 0.8f}, 0.4f};
      }
      clothsoc::kernel::FrameMeter meter(scene);
      // Several frames through one meter (its buffers kept): the grid, noise of
      // growing amplitude (the p99's threshold moves), non-finite values, then
      // the noise again (buffers emptied and refilled).
      for (int frame = 0; frame < 6; ++frame) {
        State s = frame == 0 ? make_grid(scene)
                             : noisy_grid(scene, 0.02f * static_cast<float>(frame * frame),
                                          7u + static_cast<std::uint32_t>(frame));
        if (frame == 3 && n > 2) {
          s.z[s.x.size() / 2] = std::numeric_limits<float>::infinity();
          s.vx[1] = std::numeric_limits<float>::quiet_NaN();
          s.x[s.x.size() - 1] = std::numeric_limits<float>::quiet_NaN();
        }
        if (frame == 4) {
          s.y[0] = std::numeric_limits<float>::quiet_NaN(); // every constraint of vertex 0 left out
        }
        const std::string what =
            "n " + std::to_string(n) + (textbook ? " textbook" : " reference") + " frame " + std::to_string(frame);
        const FrameMetrics want = plain_metrics(scene, s);
        expect_same_bits(meter(s), want, what);
        expect_same_bits(compute_metrics(scene, s), want, what + " (compute_metrics)");
      }
    }
  }
}

TEST(KernelMetrics, InitialGridHasNoStretch) {
  const Scene scene = standard_scene();
  const FrameMetrics m = compute_metrics(scene, make_grid(scene));
  EXPECT_EQ(m.of(Family::Edge).count, 1984u);
  EXPECT_EQ(m.of(Family::Bend).count, 1920u);
  EXPECT_EQ(m.of(Family::Diagonal).count, 1922u);
  // Zero up to the grid's own float rounding: two ulps at |x| = 2 over one spacing.
  const double floor = 2.0 * std::ldexp(1.0, -22) / 0.129032254;
  for (const Family f : kAllFamilies) {
    EXPECT_LT(m.of(f).max, floor) << static_cast<int>(f);
    EXPECT_LE(m.of(f).mean, m.of(f).max);
    EXPECT_LE(m.of(f).p99, m.of(f).max);
  }
  EXPECT_LT(m.max_stretch(), floor);
}

TEST(KernelMetrics, UniformScaleGivesOnePercentStretch) {
  const Scene scene = standard_scene();
  State s = make_grid(scene);
  for (Eigen::Index i = 0; i < s.x.size(); ++i) {
    s.x[i] = static_cast<float>(1.01 * static_cast<double>(s.x[i]));
    s.y[i] = static_cast<float>(1.01 * static_cast<double>(s.y[i]));
    s.z[i] = static_cast<float>(1.01 * static_cast<double>(s.z[i]));
  }
  const FrameMetrics m = compute_metrics(scene, s);
  for (const Family f : kAllFamilies) {
    EXPECT_EQ(m.of(f).count, family_count(f, scene.n));
    EXPECT_NEAR(m.of(f).mean, 0.01, 1e-5) << static_cast<int>(f);
    EXPECT_NEAR(m.of(f).p99, 0.01, 1e-5) << static_cast<int>(f);
    EXPECT_NEAR(m.of(f).max, 0.01, 1e-5) << static_cast<int>(f);
  }
}

TEST(KernelMetrics, P99IsTheNearestRank) {
  // A 2 x 2 grid has 2 edges per edge pass; stretch one edge of the four by 10 %.
  Scene scene;
  scene.n = 2;
  State s = make_grid(scene);
  s.x[at(2, 1, 0)] = s.x[at(2, 0, 0)] + 1.1f * (s.x[at(2, 1, 0)] - s.x[at(2, 0, 0)]);
  const FrameMetrics m = compute_metrics(scene, s);
  const auto& e = m.of(Family::Edge);
  ASSERT_EQ(e.count, 4u);
  EXPECT_EQ(m.of(Family::Bend).count, 0u);
  EXPECT_EQ(m.of(Family::Bend).max, 0.0);
  EXPECT_NEAR(e.max, 0.1, 1e-6);
  EXPECT_EQ(e.p99, e.max); // ceil(0.99 * 4) = 4th smallest
  EXPECT_GT(e.mean, 0.0);
  EXPECT_LT(e.mean, e.max);
}

TEST(KernelMetrics, PenetrationIsTheDeepestVertex) {
  Scene scene = standard_scene();
  State s = make_grid(scene);
  FrameMetrics m = compute_metrics(scene, s);
  EXPECT_EQ(m.penetration, 0.0);
  EXPECT_EQ(m.penetration_vertex, -1);

  const Eigen::Index v = at(scene.n, 10, 12);
  s.x[v] = 0.0f;
  s.y[v] = 0.0f;
  s.z[v] = 0.5f;
  m = compute_metrics(scene, s);
  EXPECT_EQ(m.penetration, 0.5);
  EXPECT_EQ(m.penetration_vertex, v);

  // A ground plane at z = 2.25: every other vertex is 0.25 below it, v 1.75.
  scene.plane = clothsoc::kernel::PlaneCollider{{0.0f, 0.0f, 1.0f}, 2.25f};
  m = compute_metrics(scene, s);
  EXPECT_EQ(m.penetration, 1.75);
  EXPECT_EQ(m.penetration_vertex, v);

  // Colliders the scene does not have are not measured.
  scene.sphere.reset();
  scene.plane.reset();
  EXPECT_EQ(compute_metrics(scene, s).penetration, 0.0);
}

TEST(KernelMetrics, ClearanceIsTheNearestSignedDistanceToAColliderSurface) {
  Scene scene = standard_scene(); // the unit sphere at the origin
  State s = make_grid(scene);
  s.x.setZero();
  s.y.setZero();
  s.z.setConstant(3.0f); // every vertex 2 above the sphere
  EXPECT_EQ(clearance(scene, s), 2.0);

  const Eigen::Index v = at(scene.n, 10, 12);
  s.z[v] = 1.5f;
  EXPECT_EQ(clearance(scene, s), 0.5);

  // Inside the sphere: negative, the penetration with its sign flipped.
  s.z[v] = 0.25f;
  EXPECT_EQ(clearance(scene, s), -0.75);
  EXPECT_EQ(compute_metrics(scene, s).penetration, 0.75);

  // A plane at z = -1 is further away than the sphere's surface; one at z = 2.5
  // is nearer (v is 2.25 below it), and the nearest surface counts.
  scene.plane = clothsoc::kernel::PlaneCollider{{0.0f, 0.0f, 1.0f}, -1.0f};
  EXPECT_EQ(clearance(scene, s), -0.75);
  scene.plane->offset = 2.5f;
  EXPECT_EQ(clearance(scene, s), -2.25);
  scene.sphere.reset();
  EXPECT_EQ(clearance(scene, s), -2.25);
  s.z[v] = 3.0f;
  EXPECT_EQ(clearance(scene, s), 0.5); // the plane alone, above it

  // A vertex with a NaN coordinate is passed over, not reported.
  s.z[v] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(clearance(scene, s), 0.5);

  // No collider: nothing to approach.
  scene.plane.reset();
  EXPECT_EQ(clearance(scene, s), std::numeric_limits<double>::infinity());
}

TEST(KernelMetrics, EnergyOfAKnownState) {
  Scene scene;
  scene.n = 2;
  State s;
  s.resize(2);
  s.z << 1.0f, 2.0f, -0.5f, 0.0f;
  s.y << 0.0f, 1.0f, 0.0f, 3.0f;
  s.vx << 1.0f, 0.0f, 0.0f, 0.0f;
  s.vy << 0.0f, 2.0f, 0.0f, 0.0f;
  s.vz << 0.0f, 0.0f, -3.0f, 0.5f;
  // kinetic = 0.5 * (1 + 4 + 9 + 0.25)
  FrameMetrics m = compute_metrics(scene, s);
  EXPECT_EQ(m.energy.kinetic, 7.125);
  EXPECT_EQ(m.energy.potential, 2.5); // reference: the sum of z
  EXPECT_EQ(m.energy.total, 9.625);

  scene.model = Model::Textbook;
  scene.gravity = {0.0f, -2.0f, 0.0f}; // potential = 2 * y
  m = compute_metrics(scene, s);
  EXPECT_EQ(m.energy.kinetic, 7.125);
  EXPECT_EQ(m.energy.potential, 8.0);
  EXPECT_EQ(m.energy.total, 15.125);
}

TEST(KernelMetrics, CountsNonFiniteVertices) {
  const Scene scene = standard_scene();
  State s = make_grid(scene);
  FrameMetrics m = compute_metrics(scene, s);
  EXPECT_EQ(m.non_finite, 0u);
  EXPECT_EQ(m.first_non_finite, -1);

  const Eigen::Index inf_vertex = at(scene.n, 15, 20); // interior: 4 constraints of each family
  s.z[inf_vertex] = std::numeric_limits<float>::infinity();
  s.vy[37] = std::numeric_limits<float>::quiet_NaN();
  s.vz[37] = std::numeric_limits<float>::quiet_NaN(); // still one vertex
  m = compute_metrics(scene, s);
  EXPECT_EQ(m.non_finite, 2u);
  EXPECT_EQ(m.first_non_finite, 37);
  // Constraints with a non-finite length are left out of the stretch statistics.
  for (const Family f : kAllFamilies) {
    EXPECT_EQ(m.of(f).count, family_count(f, scene.n) - 4);
    EXPECT_TRUE(std::isfinite(m.of(f).max));
  }
}

TEST(KernelMetrics, RefusesAStateOfAnotherSize) {
  const Scene scene = standard_scene();
  Scene other = scene;
  other.n = 8;
  EXPECT_THROW(compute_metrics(scene, make_grid(other)), std::invalid_argument);
}

TEST(KernelMetrics, DistanceOfAKnownDisplacement) {
  State a;
  a.resize(2);
  State b = a;
  b.x[0] = 3.0f;
  b.y[0] = 4.0f;
  b.z[1] = -1.0f;
  b.vx[2] = 100.0f; // velocities do not count
  const auto d = distance(a, b);
  EXPECT_EQ(d.max, 5.0);
  EXPECT_DOUBLE_EQ(d.rms, std::sqrt(26.0 / 4.0));
  EXPECT_EQ(distance(b, b).max, 0.0);
  EXPECT_EQ(distance(b, b).rms, 0.0);

  State c;
  c.resize(3);
  EXPECT_THROW(distance(a, c), std::invalid_argument);
}

TEST(KernelMetrics, RunMetricsAggregatesFrames) {
  RunMetrics run;
  EXPECT_EQ(run.frames(), 0u);
  EXPECT_EQ(run.max_stretch(), 0.0);
  EXPECT_EQ(run.mean_max_stretch(Family::Edge), 0.0);

  FrameMetrics f1;
  f1.stretch[0] = {10, 0.01, 0.02, 0.04};
  f1.stretch[2] = {10, 0.001, 0.002, 0.003};
  f1.penetration = 0.1;
  f1.energy.total = 100.0;
  FrameMetrics f2;
  f2.stretch[0] = {10, 0.03, 0.04, 0.02};
  f2.stretch[2] = {10, 0.003, 0.004, 0.005};
  f2.penetration = 0.3;
  f2.energy.total = 102.0; // +2 %
  f2.non_finite = 3;
  f2.first_non_finite = 17;
  FrameMetrics f3;
  f3.energy.total = 102.51; // +0.5 % of max(|102|, |E0| = 100)
  f3.non_finite = 1;
  f3.first_non_finite = 4;
  run.add(f1);
  EXPECT_EQ(run.max_energy_growth(), 0.0); // one frame: no growth yet
  run.add(f2);
  run.add(f3);

  EXPECT_EQ(run.frames(), 3u);
  EXPECT_DOUBLE_EQ(run.max_stretch(Family::Edge), 0.04);
  EXPECT_DOUBLE_EQ(run.mean_max_stretch(Family::Edge), (0.04 + 0.02 + 0.0) / 3.0);
  EXPECT_DOUBLE_EQ(run.mean_mean_stretch(Family::Edge), (0.01 + 0.03 + 0.0) / 3.0);
  EXPECT_DOUBLE_EQ(run.max_stretch(Family::Diagonal), 0.005);
  EXPECT_EQ(run.max_stretch(Family::Bend), 0.0);
  EXPECT_DOUBLE_EQ(run.max_stretch(), 0.04);
  EXPECT_DOUBLE_EQ(run.max_penetration(), 0.3);
  EXPECT_NEAR(run.max_energy_growth(), 0.02, 1e-12);
  EXPECT_EQ(run.non_finite_total(), 4u);
  EXPECT_EQ(run.first_non_finite_frame(), 1);
  EXPECT_EQ(run.first_non_finite_vertex(), 17);

  // A falling energy is no growth; a non-finite energy is skipped.
  RunMetrics falling;
  FrameMetrics e;
  for (const double total : {5.0, 4.0, std::numeric_limits<double>::quiet_NaN(), 1.0}) {
    e.energy.total = total;
    falling.add(e);
  }
  EXPECT_EQ(falling.max_energy_growth(), 0.0);
  EXPECT_EQ(falling.non_finite_total(), 0u);
  EXPECT_EQ(falling.first_non_finite_frame(), -1);
}

// The energy growth of the frames' totals, one RunMetrics over them in order.
double energy_growth(std::initializer_list<double> totals) {
  RunMetrics run;
  FrameMetrics f;
  for (const double total : totals) {
    f.energy.total = total;
    run.add(f);
  }
  return run.max_energy_growth();
}

// The growth is scaled by max(|E_k-1|, |E0|): the potential is measured from
// z = 0, so a total energy that passes near 0 (a cloth hanging around z = 0) is
// no reason for a huge ratio, and a real gain is still reported.
TEST(KernelMetrics, EnergyGrowthIsScaledByThePreviousOrTheInitialEnergy) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Through zero: 0.5 -> 2 would be 300 % of |E_k-1|; it is 1.5 / 64 of E0.
  EXPECT_EQ(energy_growth({64.0, 32.0, 1.0, -1.0, 0.5, 2.0}), 1.5 / 64.0);
  EXPECT_EQ(energy_growth({64.0, 1e-9, 2e-9}), 1e-9 / 64.0);
  // A real gain: above E0 the previous energy scales it, as a plain ratio would.
  EXPECT_EQ(energy_growth({64.0, 128.0, 160.0}), 1.0);
  EXPECT_EQ(energy_growth({64.0, 96.0, 168.0}), 0.75); // 96 -> 168: +75 % of 96 (64 -> 96: 50 %)
  // A gain that crosses zero counts against E0: -64 -> 64 is +200 %.
  EXPECT_EQ(energy_growth({-64.0, 64.0}), 2.0);
  // A cloth below z = 0 (E0 < 0) whose energy rises towards 0: 10 of |E0| = 100.
  EXPECT_DOUBLE_EQ(energy_growth({-100.0, -90.0}), 0.1);
  EXPECT_DOUBLE_EQ(energy_growth({-100.0, -20.0, -10.0}), 0.8); // -20 -> -10 is only 0.1
  // Falling energies, also through zero, are no growth.
  EXPECT_EQ(energy_growth({64.0, 1.0, -1.0, -64.0}), 0.0);
  // Fewer than two frames: no growth.
  EXPECT_EQ(energy_growth({}), 0.0);
  EXPECT_EQ(energy_growth({64.0}), 0.0);
  // A zero scale (E_k-1 = E0 = 0): a gain counts +Inf, a loss or no change 0.
  EXPECT_EQ(energy_growth({0.0, 1.0}), kInf);
  EXPECT_EQ(energy_growth({0.0, 0.0, -1.0}), 0.0);
  // E0 = 0 (a paper cloth started at height 0): scaled by |E_k-1| alone.
  EXPECT_EQ(energy_growth({0.0, -2.0, 4.0, 5.0}), 3.0); // -2 -> 4: +300 % of 2; 4 -> 5: 25 %
  // Pairs with a non-finite energy are skipped; the reference stays the first
  // finite energy: the initial state's, or the first finite one after it.
  EXPECT_DOUBLE_EQ(energy_growth({100.0, kNaN, 10.0, 20.0}), 0.1);
  EXPECT_DOUBLE_EQ(energy_growth({kNaN, 50.0, 40.0, 45.0}), 0.1);
  EXPECT_DOUBLE_EQ(energy_growth({kInf, -kInf, 50.0, 1.0, 6.0}), 0.1);
  EXPECT_EQ(energy_growth({kNaN, kNaN}), 0.0);
}

// The reference's cross product, written out as the spec states it.
struct V3 {
  float x, y, z;
};
V3 cross(V3 sv, V3 sh) {
  return {sv.y * sh.z - sh.y * sv.z, sv.z * sh.x - sh.z * sv.x, sv.x * sh.y - sh.x * sv.y};
}
V3 position(const State& s, int r, int c) {
  const Eigen::Index i = at(s.n, r, c);
  return {s.x[i], s.y[i], s.z[i]};
}
V3 sub(V3 a, V3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}

TEST(KernelMetrics, NormalsOfTheFlatGridPointUp) {
  const Scene scene = standard_scene();
  const State s = make_grid(scene);
  const Normals nrm = compute_normals(s);
  ASSERT_EQ(nrm.nz.size(), s.x.size());

  // By hand for the interior vertex (5, 7): rows set x, columns set y, z is flat,
  // so every quadrant's cross product is (0, 0, dx*dy) and (dr*dc) makes it positive:
  // (-1,-1): (-hx)*(-hy) * +1, (-1,+1): (-hx)*(+hy) * -1, and so on.
  const int r = 5, c = 7;
  const V3 p = position(s, r, c);
  float nz = 0.0f;
  for (const auto& [dr, dc] : {std::pair{-1, -1}, std::pair{-1, 1}, std::pair{1, -1}, std::pair{1, 1}}) {
    const float sv_x = position(s, r + dr, c).x - p.x;
    const float sh_y = position(s, r, c + dc).y - p.y;
    const float q = (sv_x * sh_y - 0.0f * 0.0f) * static_cast<float>(dr * dc);
    EXPECT_GT(q, 0.0f);
    nz = nz + q;
  }
  nz = nz * clothsoc::kernel::rsqrt_quake((0.0f * 0.0f + 0.0f * 0.0f) + nz * nz);
  const Eigen::Index i = at(s.n, r, c);
  EXPECT_EQ(nrm.nz[i], nz);
  EXPECT_GT(nrm.nz[i], 0.0f);

  for (Eigen::Index k = 0; k < nrm.nz.size(); ++k) {
    ASSERT_EQ(nrm.nx[k], 0.0f) << k;
    ASSERT_EQ(nrm.ny[k], 0.0f) << k;
    // Unit length within the Quake rsqrt's bias (always low, up to 0.175 %).
    ASSERT_LE(nrm.nz[k], 1.0f) << k;
    ASSERT_GT(nrm.nz[k], 0.998f) << k;
  }
}

TEST(KernelMetrics, NormalsWithExactRsqrtAreUnitLength) {
  const Scene scene = standard_scene();
  State s = make_grid(scene);
  for (Eigen::Index k = 0; k < s.z.size(); ++k) {
    s.z[k] = 2.0f + 0.3f * std::sin(0.7f * s.x[k]) * std::cos(1.3f * s.y[k]);
  }
  const Normals nrm = compute_normals(s, clothsoc::kernel::Rsqrt::Exact);
  for (Eigen::Index k = 0; k < nrm.nz.size(); ++k) {
    const double len =
        std::sqrt(double(nrm.nx[k]) * nrm.nx[k] + double(nrm.ny[k]) * nrm.ny[k] + double(nrm.nz[k]) * nrm.nz[k]);
    ASSERT_NEAR(len, 1.0, 1e-6) << k;
    ASSERT_GT(nrm.nz[k], 0.0f) << k;
  }
}

TEST(KernelMetrics, CornerNormalUsesItsOneQuadrant) {
  Scene scene = standard_scene();
  scene.n = 6;
  State s = make_grid(scene);
  const int n = scene.n;
  // Tilt the corner's quadrant: lift (1, 0).
  s.z[at(n, 1, 0)] += 0.05f;
  const Normals before = compute_normals(s);

  // The corner (0, 0) has only the (+1, +1) quadrant.
  const V3 p = position(s, 0, 0);
  const V3 q = cross(sub(position(s, 1, 0), p), sub(position(s, 0, 1), p));
  const float qx = 0.0f + q.x * 1.0f, qy = 0.0f + q.y * 1.0f, qz = 0.0f + q.z * 1.0f;
  const float inv = clothsoc::kernel::rsqrt_quake((qx * qx + qy * qy) + qz * qz);
  EXPECT_EQ(before.nx[0], qx * inv);
  EXPECT_EQ(before.ny[0], qy * inv);
  EXPECT_EQ(before.nz[0], qz * inv);
  EXPECT_LT(before.nx[0], 0.0f); // tilted away from the lifted neighbour
  EXPECT_GT(before.nz[0], 0.0f);

  // Moving any vertex outside that quadrant leaves the corner's normal alone.
  s.z[at(n, 1, 1)] -= 0.5f;
  s.x[at(n, 2, 0)] += 0.1f;
  s.y[at(n, 0, 2)] += 0.1f;
  const Normals after = compute_normals(s);
  EXPECT_EQ(after.nx[0], before.nx[0]);
  EXPECT_EQ(after.ny[0], before.ny[0]);
  EXPECT_EQ(after.nz[0], before.nz[0]);

  // The opposite corner (n-1, n-1) likewise has only (-1, -1); on the flat part it points up.
  const Eigen::Index last = at(n, n - 1, n - 1);
  EXPECT_EQ(after.nx[last], 0.0f);
  EXPECT_EQ(after.ny[last], 0.0f);
  EXPECT_GT(after.nz[last], 0.998f);
}

} // namespace
