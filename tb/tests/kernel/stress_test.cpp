// The numerical-stability stress cases (shared/spec/fast-and-accurate.md,
// "Numerical stability stress cases"; docs/stress.md), fast versions: every
// functional kernel on every scene it applies to, at small meshes and short
// runs. The long runs and the threshold searches are bench/stress. Where a
// kernel has a known limit, the test asserts the limit as measured (the value
// that still passes, the value that fails and how soon, and that the metrics
// report it) instead of skipping.
#include "kernel/grid.hpp"
#include "kernel/metrics.hpp"
#include "kernel/scene.hpp"
#include "kernel/stress_cases.hpp"
#include "kernel/topology.hpp"
#include "kernel/variants.hpp"

#include "tb/testing/helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace {

using namespace clothsoc::kernel;

const std::string kScenesDir = CLOTHSOC_SCENES_DIR;
const std::vector<std::string> kScenes{"paper", "drape", "hanging", "freefall", "ground"};
const std::vector<std::string> kTextbookScenes{"drape", "hanging", "freefall", "ground"};

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

std::vector<std::string> kernel_names() {
  std::vector<std::string> names;
  for (const KernelInfo& k : kernel_list()) {
    names.push_back(k.name);
  }
  return names;
}

Scene scene_at(const std::string& name, int n) {
  Scene s = load_scene(name, kScenesDir);
  s.n = n;
  validate_scene(s);
  return s;
}

using clothsoc::testing::same_bits;

// One run: the metrics of every frame, frame 0 being the input state.
struct Trace {
  RunMetrics metrics;
  std::vector<std::size_t> non_finite; // per frame, [0] = the input
  std::vector<double> energy;          // per frame
  std::vector<double> max_stretch;     // per frame
  std::vector<double> penetration;     // per frame
  bool pins_intact = true;             // pinned vertices bit-identical in every frame
  State final;
};

Trace run(const Scene& s, const std::string& kernel, int frames, const Perturb& perturb = {}, int threads = 1) {
  Trace r;
  const State grid = make_grid(s);
  State st = grid;
  if (perturb) {
    perturb(st);
  }
  const State start = st;
  const std::vector<int> pins = s.model == Model::Textbook ? pinned_indices(s) : std::vector<int>{};
  const auto k = make_kernel(kernel, s, grid, threads);
  const auto record = [&](const FrameMetrics& m) {
    r.metrics.add(m);
    r.non_finite.push_back(m.non_finite);
    r.energy.push_back(m.energy.total);
    r.max_stretch.push_back(m.max_stretch());
    r.penetration.push_back(m.penetration);
  };
  record(compute_metrics(s, st));
  for (int f = 1; f <= frames; ++f) {
    k->frame(st);
    record(compute_metrics(s, st));
    for (int i : pins) {
      r.pins_intact = r.pins_intact && same_bits(st.x[i], start.x[i]) && same_bits(st.y[i], start.y[i]) &&
                      same_bits(st.z[i], start.z[i]);
    }
  }
  r.final = std::move(st);
  return r;
}

// The largest relative growth of the total energy from one frame to the next over
// frames [from, to], as RunMetrics computes it over a whole run: scaled by
// max(|E_{k-1}|, |E_ref|), E_ref the first finite energy of the run (frame 0 here),
// but skipping a zero scale, which RunMetrics counts as +Inf.
double energy_growth(const Trace& r, std::size_t from, std::size_t to) {
  const auto ref = std::find_if(r.energy.begin(), r.energy.end(), [](double e) { return std::isfinite(e); });
  const double e_ref = ref == r.energy.end() ? 0.0 : std::abs(*ref);
  double worst = 0.0;
  for (std::size_t f = std::max<std::size_t>(from, 1); f <= to && f < r.energy.size(); ++f) {
    const double prev = r.energy[f - 1];
    const double scale = std::max(std::abs(prev), e_ref);
    if (scale != 0.0 && std::isfinite(prev) && std::isfinite(r.energy[f])) {
      worst = std::max(worst, (r.energy[f] - prev) / scale);
    }
  }
  return worst;
}

std::string param_name(std::string s) {
  std::replace(s.begin(), s.end(), '-', '_');
  return s;
}

// ------------------------------------------------------------ kernel x scene

class KernelScene : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {
protected:
  const std::string& kernel() const { return std::get<0>(GetParam()); }
  const std::string& scene_name() const { return std::get<1>(GetParam()); }
  Scene scene(int n = 16) const { return scene_at(scene_name(), n); }
};

// 1. d = 0: the Quake rsqrt of 0 is about 2e19 (finite) and the textbook guard
// gives the pair no correction, so nothing turns non-finite.
TEST_P(KernelScene, CoincidentVerticesStayFinite) {
  const Scene s = scene();
  const Trace r = run(s, kernel(), 100, make_coincident);
  // The pairs really are coincident: an edge of length 0 has stretch exactly 1.
  State input = make_grid(s);
  make_coincident(input);
  ASSERT_EQ(compute_metrics(s, input).of(Family::Edge).max, 1.0);
  EXPECT_EQ(r.metrics.non_finite_total(), 0u)
      << "first at frame " << r.metrics.first_non_finite_frame() << ", vertex " << r.metrics.first_non_finite_vertex();
}

// 1. Where no pair is coincident the guard changes nothing, bit for bit (the
// reference model has no guard to switch: the flag is ignored there).
TEST_P(KernelScene, ZeroLengthGuardChangesNothingWithoutACoincidentPair) {
  Scene on = scene();
  on.zero_length_guard = true;
  Scene off = on;
  off.zero_length_guard = false;
  const Trace a = run(on, kernel(), 60);
  const Trace b = run(off, kernel(), 60);
  EXPECT_EQ(a.metrics.non_finite_total(), 0u);
  EXPECT_TRUE(a.final == b.final);
}

// 2. A NaN or Inf in the input is reported at frame 0 with its vertex, and it
// never disappears: the count of non-finite vertices never shrinks. Also with
// the scene's skipping options on (collision culling, early exit), whose
// reductions must not hide it.
TEST_P(KernelScene, InjectedNonFiniteIsReportedAndNeverVanishes) {
  const int n = 16;
  const int v = (n / 2) * n + n / 3; // an interior vertex
  struct Injection {
    const char* what;
    Perturb perturb;
  };
  const std::vector<Injection> injections{
      {"x = NaN", injection(v, Component::X, kNaN)},
      {"vz = +Inf", injection(v, Component::Vz, kInf)},
      {"z = -Inf", injection(v, Component::Z, -kInf)},
  };
  for (const bool skipping : {false, true}) {
    Scene s = scene(n);
    if (skipping) {
      s.cull_collision = true;
      s.tolerance = 1e-3f;
    }
    for (const Injection& inj : injections) {
      SCOPED_TRACE(std::string(inj.what) + (skipping ? ", skipping on" : ""));
      const Trace r = run(s, kernel(), 6, inj.perturb);
      EXPECT_EQ(r.non_finite[0], 1u);
      EXPECT_EQ(r.metrics.first_non_finite_frame(), 0);
      EXPECT_EQ(r.metrics.first_non_finite_vertex(), v);
      for (std::size_t f = 1; f < r.non_finite.size(); ++f) {
        EXPECT_GE(r.non_finite[f], r.non_finite[f - 1]) << "frame " << f;
      }
      EXPECT_GT(r.non_finite.back(), 1u); // it has spread
    }
  }
}

// 4. A long run (bench/stress runs 10^4 frames): no drift into non-finite values,
// pins bit-identical, and the energy bounded: a damped textbook scene never
// gains energy over its start. (Undamped scenes: the tests further down.)
TEST_P(KernelScene, LongRunStaysFiniteWithPinsAndEnergyBounded) {
  const Scene s = scene(12);
  const Trace r = run(s, kernel(), 1000);
  EXPECT_EQ(r.metrics.non_finite_total(), 0u) << "first at frame " << r.metrics.first_non_finite_frame();
  EXPECT_TRUE(r.pins_intact);
  if (s.model == Model::Textbook && s.damping > 0.0f) {
    const double e_max = *std::max_element(r.energy.begin(), r.energy.end());
    EXPECT_LE(e_max, r.energy[0]) << "a damped scene gained energy";
  }
}

// 6. Determinism: the same scene gives bit-identical results across runs and
// across thread counts (an odd n, so the reference kernel's thread bands differ).
TEST_P(KernelScene, BitIdenticalAcrossRunsAndThreadCounts) {
  const Scene s = scene(17);
  const Trace a = run(s, kernel(), 60);
  const Trace b = run(s, kernel(), 60);
  EXPECT_TRUE(a.final == b.final) << "two runs differ";
  for (int threads : {2, 3}) {
    EXPECT_TRUE(run(s, kernel(), 60, {}, threads).final == a.final) << threads << " threads";
  }
}

INSTANTIATE_TEST_SUITE_P(Stress, KernelScene,
                         ::testing::Combine(::testing::ValuesIn(kernel_names()), ::testing::ValuesIn(kScenes)),
                         [](const auto& p) { return param_name(std::get<0>(p.param) + "_" + std::get<1>(p.param)); });

// ------------------------------------------------------------------ per kernel

class Kernel : public ::testing::TestWithParam<std::string> {
protected:
  const std::string& kernel() const { return GetParam(); }
};

// 5. Free fall: the internal constraints deform the cloth only by the rsqrt's
// bias: with an exact 1/sqrt no more than the initial grid's own rounding (4.5e-7
// at n = 16, plus 1e-7), with two Newton steps below 1e-5 (their error is
// 4.7e-6), with the Quake rsqrt and one step up to its 0.175 % (the cloth
// settles about 0.04-0.06 % short). The paper's cloth falls freely only below the
// sphere: its gravity acts only outside the unit ball.
TEST_P(Kernel, FreeFallDeformsOnlyByTheRsqrtBias) {
  struct Case {
    std::string scene;
    float height;
    Rsqrt rsqrt;
    double max_stretch;
  };
  const Scene probe = scene_at("freefall", 16);
  const double grid_rounding = compute_metrics(probe, make_grid(probe)).max_stretch(); // 4.5e-7 at n = 16
  const std::vector<Case> cases{
      {"freefall", 2.0f, Rsqrt::Exact, grid_rounding + 1e-7},
      {"freefall", 2.0f, Rsqrt::Quake2, 1e-5},
      {"freefall", 2.0f, Rsqrt::Quake1, 0.00175},
      {"paper", -2.0f, Rsqrt::Exact, grid_rounding + 1e-7},
      {"paper", -2.0f, Rsqrt::Quake1, 0.00175},
  };
  for (const Case& c : cases) {
    Scene s = scene_at(c.scene, 16);
    s.height = c.height;
    s.rsqrt = c.rsqrt;
    SCOPED_TRACE(c.scene + " " + to_string(c.rsqrt));
    const Trace r = run(s, kernel(), 120);
    EXPECT_EQ(r.metrics.non_finite_total(), 0u);
    EXPECT_LE(r.metrics.max_stretch(), c.max_stretch);
    if (c.rsqrt == Rsqrt::Quake1) {
      // The bias shows: the cloth has shrunk by a few 1e-4 of its rest length.
      EXPECT_GT(compute_metrics(s, r.final).of(Family::Edge).mean, 2e-4);
    }
    // And it fell: a free fall, not a cloth stuck somewhere.
    EXPECT_LT(r.final.z.mean(), c.height - 1.0f);
  }
}

// 5. Pinned vertices stay bit-identical, also under stress settings (a large
// step, over-relaxation, many iterations), as long as the run stays finite.
TEST_P(Kernel, PinsStayBitIdenticalUnderStressSettings) {
  const std::vector<std::pair<std::string, std::function<void(Scene&)>>> settings{
      {"dt 0.1", [](Scene& s) { s.dt = 0.1f; }},
      {"relaxation 1.5", [](Scene& s) { s.relaxation = 1.5f; }},
      {"iterations 32", [](Scene& s) { s.iterations = 32; }},
      {"no damping", [](Scene& s) { s.damping = 0.0f; }},
  };
  for (const auto& [label, set] : settings) {
    Scene s = scene_at("hanging", 12);
    set(s);
    SCOPED_TRACE(label);
    const Trace r = run(s, kernel(), 100);
    EXPECT_EQ(r.metrics.non_finite_total(), 0u);
    EXPECT_TRUE(r.pins_intact);
  }
}

// 2. How far one NaN spreads per solver sweep (64x64, one iteration, one step per
// frame, NaN in x of the centre vertex): the figure docs/stress.md quotes. The
// pattern depends only on the order of the constraints, so it is the same on
// every scene. Jacobi reads the sweep-start state: 12 neighbours a sweep (the
// stencil reaches two rows and columns, and the four diagonals). Gauss-Seidel
// in place carries it along each pass, forward in index order: from vertex 0 one
// sweep covers the whole 64x64 grid (the spec's figure), from the centre 47 % of
// it, from the last vertex 39 vertices; the coloured order a colour at a time.
TEST_P(Kernel, NaNSpreadPerSweepAsMeasured) {
  const std::map<std::string, std::vector<std::size_t>> expected{
      {"reference", {1, 13, 41, 85, 145, 221}},
      {"jacobi", {1, 13, 41, 85, 145, 221}},
      {"gauss-seidel", {1, 1933, 2337, 2732, 3118, 3495}},
      {"colored-gs", {1, 244, 984, 2200, 3738, 4095}},
  };
  // One sweep from vertex 0 and from the last vertex.
  const std::map<std::string, std::pair<std::size_t, std::size_t>> corners{
      {"reference", {6, 6}}, {"jacobi", {6, 6}}, {"gauss-seidel", {4096, 39}}, {"colored-gs", {83, 81}}};
  ASSERT_EQ(expected.count(kernel()), 1u) << "no measured figure for kernel " << kernel();
  for (const std::string& name : {std::string("paper"), std::string("drape")}) {
    Scene s = scene_at(name, 64);
    s.iterations = 1;
    s.substeps = 1;
    const int v = 32 * 64 + 32;
    const Trace r = run(s, kernel(), 5, injection(v, Component::X, kNaN));
    EXPECT_EQ(r.non_finite, expected.at(kernel())) << name;
    if (kernel() == "reference" || kernel() == "jacobi") {
      // After one sweep the report names the stencil's first vertex, (r - 2, c).
      Trace one = run(s, kernel(), 1, injection(v, Component::X, kNaN));
      RunMetrics after;
      after.add(compute_metrics(s, one.final));
      EXPECT_EQ(after.first_non_finite_vertex(), 30 * 64 + 32) << name;
    }
    const Trace first = run(s, kernel(), 1, injection(0, Component::X, kNaN));
    const Trace last = run(s, kernel(), 1, injection(64 * 64 - 1, Component::X, kNaN));
    EXPECT_EQ(first.non_finite[1], corners.at(kernel()).first) << name << ", from vertex 0";
    EXPECT_EQ(last.non_finite[1], corners.at(kernel()).second) << name << ", from the last vertex";
  }
}

// 3. Very stiff and very soft settings: no solver iteration at all, one, 256, and
// a relaxation factor of 0.01 stay finite on every scene; more iterations give a
// stiffer hanging cloth.
TEST_P(Kernel, StiffAndSoftSettingsStayFinite) {
  const std::vector<std::pair<std::string, std::function<void(Scene&)>>> settings{
      {"iterations 0", [](Scene& s) { s.iterations = 0; }},
      {"iterations 1", [](Scene& s) { s.iterations = 1; }},
      {"iterations 256", [](Scene& s) { s.iterations = 256; }},
      {"relaxation 0.01", [](Scene& s) { s.relaxation = 0.01f; }},
  };
  for (const std::string& name : kScenes) {
    for (const auto& [label, set] : settings) {
      Scene s = scene_at(name, 10);
      set(s);
      SCOPED_TRACE(name + ", " + label);
      const Trace r = run(s, kernel(), s.iterations > 96 ? 12 : 30);
      EXPECT_EQ(r.metrics.non_finite_total(), 0u);
    }
  }
  double previous = std::numeric_limits<double>::infinity();
  for (int iterations : {1, 4, 16}) {
    Scene s = scene_at("hanging", 10);
    s.iterations = iterations;
    const double stretch = run(s, kernel(), 60).metrics.max_stretch();
    EXPECT_LT(stretch, previous) << iterations << " iterations";
    previous = stretch;
  }
}

// 3. Huge and tiny cloth scales: the textbook model has no length scale of its
// own, so scaling the cloth, its height, gravity and the colliders by 2^k scales
// every position and velocity by exactly 2^k (multiplying by a power of two is
// exact, and so is 1/sqrt of 4^k y), as long as nothing overflows or underflows:
// bit for bit at 2^-50 and 2^50 (a cloth of 3.6e-15 and 4.5e15 units).
TEST_P(Kernel, TextbookScenesScaleExactlyByPowersOfTwo) {
  for (const std::string& name : kTextbookScenes) {
    for (const int k : {-50, 50}) {
      const Scene s = scene_at(name, 12);
      Scene big = s;
      const float f = std::ldexp(1.0f, k);
      big.size = s.size * f;
      big.height = s.height * f;
      for (float& g : big.gravity) {
        g *= f;
      }
      if (big.sphere) {
        big.sphere->radius *= f;
        for (float& c : big.sphere->center) {
          c *= f;
        }
      }
      if (big.plane) {
        big.plane->offset *= f;
      }
      validate_scene(big);
      SCOPED_TRACE(name + " scaled by 2^" + std::to_string(k));
      const Trace a = run(s, kernel(), 60);
      const Trace b = run(big, kernel(), 60);
      State scaled = a.final;
      for (Array* c : {&scaled.x, &scaled.y, &scaled.z, &scaled.vx, &scaled.vy, &scaled.vz}) {
        *c *= f;
      }
      EXPECT_EQ(b.metrics.non_finite_total(), 0u);
      EXPECT_TRUE(scaled == b.final);
    }
  }
}

// 4. An undamped free fall keeps its energy (symplectic Euler loses h^2 g^2 / 2 a
// step) over the first 300 frames (5 s, 120 m); see the fp32 limit below.
TEST_P(Kernel, UndampedFreeFallEnergyGrowsLessThanOnePercent) {
  const Scene s = scene_at("freefall", 16);
  ASSERT_EQ(s.damping, 0.0f);
  const Trace r = run(s, kernel(), 300);
  EXPECT_EQ(r.metrics.non_finite_total(), 0u);
  EXPECT_LE(r.metrics.max_energy_growth(), 0.01);
  EXPECT_LE(energy_growth(r, 1, 300), 0.003); // measured: 0.2 %, from fp32 rounding of z near -120
}

// 4. Known limit of the textbook model in fp32 (every kernel): positions are
// absolute and v = (p - x) / h, so a velocity is resolved only to ulp(z) / h. A
// cloth that falls forever leaves the range where that is small: the energy check
// fails after about 400 frames (from frame 437 at 4x4, z about -260): the kinetic
// energy moves in steps of about v ulp(z) / h, a real change of several % of E0 a
// frame, which grows with the fall (81 % of E0 at frame 1387, z about -2600). And
// once h g is below half that resolution the velocity stops changing at all:
// gravity is lost (from z of about -4500 with h = 1/240 s; 305.27 m/s instead of
// 300-330).
TEST_P(Kernel, KnownLimitFp32FreeFallLosesGravityFarFromTheOrigin) {
  const Scene s = scene_at("freefall", 4);
  const State grid = make_grid(s);
  State st = grid;
  const auto k = make_kernel(kernel(), s, grid);
  RunMetrics rm;
  RunMetrics first_400; // frames 0-400, near the origin
  rm.add(compute_metrics(s, st));
  first_400.add(compute_metrics(s, st));
  float vz_1900 = 0.0f;
  for (int f = 1; f <= 2000; ++f) {
    k->frame(st);
    const FrameMetrics m = compute_metrics(s, st);
    rm.add(m);
    if (f <= 400) {
      first_400.add(m);
    }
    if (f == 1900) {
      vz_1900 = st.vz[0];
    }
  }
  EXPECT_EQ(rm.non_finite_total(), 0u);
  EXPECT_LT(st.z[0], -4500.0f);
  EXPECT_EQ(st.vz[0], vz_1900) << "the velocity still changes: no fp32 terminal velocity";
  EXPECT_LE(first_400.max_energy_growth(), 0.01) << "the energy check fails already near the origin";
  EXPECT_GT(rm.max_energy_growth(), 0.01) << "the energy check no longer fails far from the origin";
}

// 4. An undamped pendulum (hanging, damping 0): PBD only loses energy, but the
// metric has no elastic term, so energy released by the stretched constraints
// shows as growth. Known limit of the Jacobi order (reference and jacobi on
// textbook scenes): the growth reaches 1.71 % per frame (frame 163 at 16x16),
// and in the first swing the energy even exceeds its start by 6.2 % (frame 53):
// averaging each vertex's corrections by its own count scales the two ends of a
// constraint differently, so the projection does not conserve momentum. The
// Gauss-Seidel orders stay below 1 % (0.34 % gauss-seidel, 0.40 % colored-gs)
// and never exceed the start.
TEST_P(Kernel, UndampedHangingEnergyGrowth) {
  Scene s = scene_at("hanging", 16);
  s.damping = 0.0f;
  const Trace r = run(s, kernel(), 600);
  EXPECT_EQ(r.metrics.non_finite_total(), 0u);
  EXPECT_TRUE(r.pins_intact);
  const double growth = r.metrics.max_energy_growth();
  const double e_max = *std::max_element(r.energy.begin(), r.energy.end());
  if (kernel() == "reference" || kernel() == "jacobi") {
    EXPECT_GT(growth, 0.01);
    EXPECT_LT(growth, 0.025);
    EXPECT_GT(e_max, r.energy[0] * 1.05);
    EXPECT_LT(e_max, r.energy[0] * 1.08);
  } else {
    EXPECT_LE(growth, 0.01);
    EXPECT_LE(e_max, r.energy[0]) << "the pendulum gained energy over its start";
  }
}

// 4. Known limit of the reference model (the paper's algorithm; every kernel):
// gravity keeps accelerating a vertex that the sphere holds up (vz -= dt while it
// is outside the unit ball, and velocities never learn of the position
// corrections), so while the cloth rests on the sphere its kinetic energy grows
// by up to 1.6 % a frame. Before contact and after it has slid off, the energy
// does not grow by more than 1 %.
TEST_P(Kernel, KnownLimitPaperEnergyGrowsWhileOnTheSphere) {
  const Scene s = scene_at("paper", 16);
  const Trace r = run(s, kernel(), 400);
  EXPECT_EQ(r.metrics.non_finite_total(), 0u);
  std::size_t first = 0;
  std::size_t last = 0;
  for (std::size_t f = 1; f < r.penetration.size(); ++f) {
    if (r.penetration[f] > 0.0) {
      first = first == 0 ? f : first;
      last = f;
    }
  }
  ASSERT_GT(first, 0u) << "the cloth never touched the sphere";
  EXPECT_EQ(first, 57u); // as in the spec's 32x32 scene
  EXPECT_LT(last, 300u);
  EXPECT_LE(energy_growth(r, 1, first - 1), 0.01);
  EXPECT_LE(energy_growth(r, last + 1, r.energy.size() - 1), 0.01);
  const double growth = r.metrics.max_energy_growth();
  EXPECT_GT(growth, 0.01);
  EXPECT_LT(growth, 0.02);
  EXPECT_DOUBLE_EQ(energy_growth(r, first, last), growth);
}

// 1. The zero-length guard in the reference model: with the paper's Quake
// rsqrt a coincident pair stays finite anyway (rsqrt(0) ~ 2e19, times d = 0);
// a reference scene with "rsqrt": "exact" stays finite with the guard and
// turns non-finite in the first frame without it (reported at frame 1), with
// every kernel. On the paper's own scene the guard changes no bit.
TEST_P(Kernel, ReferenceModelZeroLengthGuard) {
  for (const bool guard : {true, false}) {
    Scene s = scene_at("paper", 16);
    s.rsqrt = Rsqrt::Exact;
    s.zero_length_guard = guard;
    const Trace r = run(s, kernel(), 3, make_coincident);
    EXPECT_EQ(r.non_finite[0], 0u);
    if (guard) {
      EXPECT_EQ(r.metrics.non_finite_total(), 0u);
    } else {
      EXPECT_EQ(r.metrics.first_non_finite_frame(), 1);
      EXPECT_GE(r.metrics.first_non_finite_vertex(), 0);
    }
    // Without a coincident pair the exact rsqrt is fine.
    EXPECT_EQ(run(s, kernel(), 3).metrics.non_finite_total(), 0u);
  }
  Scene paper = scene_at("paper", 16);
  Scene unguarded = paper;
  unguarded.zero_length_guard = false;
  const Trace a = run(paper, kernel(), 3, make_coincident);
  const Trace b = run(unguarded, kernel(), 3, make_coincident);
  EXPECT_EQ(a.metrics.non_finite_total(), 0u);
  EXPECT_TRUE(a.final == b.final);
}

// 1. In the textbook model the guard is what keeps a coincident pair finite:
// without it the exact 1/sqrt gives 0 * inf = NaN in the first frame, reported.
TEST_P(Kernel, WithoutTheGuardACoincidentPairTurnsNaNAndIsReported) {
  for (const std::string& name : kTextbookScenes) {
    Scene s = scene_at(name, 16);
    ASSERT_EQ(s.rsqrt, Rsqrt::Exact);
    s.zero_length_guard = false;
    const Trace r = run(s, kernel(), 2, make_coincident);
    EXPECT_EQ(r.metrics.first_non_finite_frame(), 1) << name;
    EXPECT_GE(r.metrics.first_non_finite_vertex(), 0) << name;
  }
}

// 3. Known limit of the textbook model in fp32 (every kernel): with many substeps
// h^2 |g| falls below half an ulp of z, so a cloth at rest never starts to fall
// (x + h v rounds back to x and v = (p - x) / h = 0): at z = 2 and dt = 1/60,
// from 256 substeps on (h = 6.5e-5 s; 128: 72 % of the fall, 16: 99.7 %).
TEST_P(Kernel, KnownLimitManySubstepsFreezeAClothAtRest) {
  for (const int substeps : {16, 256, 1024}) {
    Scene s = scene_at("freefall", 8);
    s.iterations = 1;
    s.substeps = substeps;
    const Trace r = run(s, kernel(), 2);
    const double h = double(s.dt) / substeps;
    const double steps = 2.0 * substeps;
    const double expected = 9.81 * h * h * steps * (steps + 1) / 2.0;
    const double fell = double(s.height) - r.final.z.cast<double>().mean();
    EXPECT_EQ(r.metrics.non_finite_total(), 0u);
    if (substeps <= 16) {
      EXPECT_NEAR(fell / expected, 1.0, 0.01) << substeps << " substeps";
    } else {
      EXPECT_EQ(fell, 0.0) << substeps << " substeps: the cloth moved";
    }
  }
}

// 3. A cloth that starts inside the sphere (height below the radius; at n = 17
// and height 0 one vertex sits exactly at the centre) is pushed out in the first
// frame: to the surface in the textbook model, to within the Quake bias (0.175 %
// of the radius) in the reference model.
TEST_P(Kernel, ClothStartingInsideTheSphereIsPushedOut) {
  for (const std::string& name : {std::string("paper"), std::string("drape")}) {
    for (const auto& [n, height] : std::vector<std::pair<int, float>>{{16, 0.5f}, {16, 0.0f}, {17, 0.0f}}) {
      Scene s = scene_at(name, n);
      s.height = height;
      SCOPED_TRACE(name + " n " + std::to_string(n) + " height " + std::to_string(height));
      const Trace r = run(s, kernel(), 30);
      EXPECT_GT(r.penetration[0], 0.4);
      EXPECT_EQ(r.metrics.non_finite_total(), 0u);
      const double limit = s.model == Model::Reference ? 0.00175 : 1e-6;
      for (std::size_t f = 1; f < r.penetration.size(); ++f) {
        EXPECT_LE(r.penetration[f], limit) << "frame " << f;
      }
    }
  }
}

// 3. Known limit of the reference model's summed Jacobi (reference, jacobi; the
// paper's algorithm itself): a cloth far from rest diverges. Started at the
// sphere's equator (height 0) the collision throws the inner vertices out to the
// surface, every constraint is stretched far beyond its rest length, and each
// vertex then adds up to 12 corrections of BIAS 0.17 each (12 x 0.17 = 2.04 > 2:
// the summed update overshoots and grows every iteration). From 24x24 on the
// state is non-finite by frame 2 (24x24) or 1 (28x28 and up), reported; at 16x16
// and 20x20 it recovers. The in-place orders push the cloth out and stay finite.
TEST_P(Kernel, KnownLimitPaperClothStartingInsideTheSphereAtLargerMeshes) {
  const bool summed_jacobi = kernel() == "reference" || kernel() == "jacobi";
  for (const auto& [n, within] : std::vector<std::pair<int, int>>{{24, 2}, {32, 1}}) {
    Scene s = scene_at("paper", n);
    s.height = 0.0f;
    const Trace r = run(s, kernel(), 4);
    if (summed_jacobi) {
      EXPECT_GE(r.metrics.first_non_finite_frame(), 1) << n;
      EXPECT_LE(r.metrics.first_non_finite_frame(), within) << n;
      EXPECT_GE(r.metrics.first_non_finite_vertex(), 0) << n;
    } else {
      EXPECT_EQ(r.metrics.non_finite_total(), 0u) << n;
      EXPECT_LE(r.penetration.back(), 0.00175) << n;
    }
  }
}

// 3. The colliders are projected inside the solver iterations (the spec's loop),
// so a scene with 0 iterations has no collisions either: the cloth falls through.
TEST_P(Kernel, NoIterationsMeansNoCollisions) {
  for (const std::string& name : {std::string("paper"), std::string("drape"), std::string("ground")}) {
    for (const int iterations : {0, 1}) {
      Scene s = scene_at(name, 12);
      s.iterations = iterations;
      const Trace r = run(s, kernel(), 150);
      EXPECT_EQ(r.metrics.non_finite_total(), 0u);
      if (iterations == 0) {
        EXPECT_GT(r.metrics.max_penetration(), 0.5) << name;
      } else {
        EXPECT_LT(r.metrics.max_penetration(), s.model == Model::Reference ? 0.00176 : 1e-6) << name;
      }
    }
  }
}

// The first frame at which a run has failed: a non-finite vertex, or a constraint
// stretched beyond 100 % (the cloth is torn); 0 when it never failed.
std::size_t failed_frame(const Trace& r) {
  for (std::size_t f = 1; f < r.non_finite.size(); ++f) {
    if (r.non_finite[f] > 0 || r.max_stretch[f] > 1.0) {
      return f;
    }
  }
  return 0;
}

// A measured limit: `pass` survives `frames` frames (finite, nothing torn);
// `fail` fails within `fail_within` frames, non-finite (reported by the metrics
// at that frame) or, when `non_finite` is false, torn while still finite.
struct Limit {
  std::string scene;
  std::vector<std::string> kernels;
  double pass;
  double fail;
  int fail_within;
  bool non_finite;
};

void check_limit(const std::string& kernel, const Limit& l, int n, int frames,
                 const std::function<void(Scene&, double)>& set) {
  if (std::find(l.kernels.begin(), l.kernels.end(), kernel) == l.kernels.end()) {
    return;
  }
  SCOPED_TRACE(l.scene + ": pass " + std::to_string(l.pass) + ", fail " + std::to_string(l.fail));
  Scene ok = scene_at(l.scene, n);
  set(ok, l.pass);
  validate_scene(ok);
  const Trace good = run(ok, kernel, frames);
  EXPECT_EQ(failed_frame(good), 0u) << "max stretch " << good.metrics.max_stretch() << ", first non-finite frame "
                                    << good.metrics.first_non_finite_frame();
  Scene bad = scene_at(l.scene, n);
  set(bad, l.fail);
  validate_scene(bad);
  const Trace r = run(bad, kernel, l.fail_within);
  const std::size_t f = failed_frame(r);
  EXPECT_GE(f, 1u);
  EXPECT_LE(f, static_cast<std::size_t>(l.fail_within));
  if (l.non_finite) {
    EXPECT_GE(r.metrics.first_non_finite_frame(), 1);
    EXPECT_LE(r.metrics.first_non_finite_frame(), l.fail_within);
    EXPECT_GE(r.metrics.first_non_finite_vertex(), 0);
  } else {
    EXPECT_EQ(r.metrics.non_finite_total(), 0u) << "torn, but expected to stay finite";
  }
}

// 3. Relaxation factors (16x16; bench/stress searches the thresholds). Known
// limits: the reference model's summed Jacobi (reference, jacobi on `paper`)
// tears at 0.25 and turns non-finite at 0.3, both in the first frame: each
// vertex adds up to 12 corrections, so BIAS 0.17 is already close to its limit
// (the largest passing 200 frames is 0.215). In place, the reference model takes
// 0.9 and gauss-seidel turns NaN at 1.2 in the first frame (colored-gs tears).
// The textbook Jacobi averages its corrections and survives 4.0; it tears at 5.0
// by frame 4 and is non-finite by frame 10. The textbook Gauss-Seidel orders are
// over-relaxed beyond 1 and survive 1.8; at 2.5 they are non-finite by frame 1
// (gauss-seidel) and 2 (colored-gs).
TEST_P(Kernel, KnownLimitRelaxation) {
  const std::vector<Limit> limits{
      {"paper", {"reference", "jacobi"}, 0.2, 0.25, 1, false}, {"paper", {"reference", "jacobi"}, 0.2, 0.3, 1, true},
      {"paper", {"gauss-seidel"}, 0.9, 1.2, 1, true},          {"paper", {"colored-gs"}, 0.9, 1.2, 1, false},
      {"drape", {"reference", "jacobi"}, 4.0, 5.0, 4, false},  {"drape", {"reference", "jacobi"}, 4.0, 5.0, 10, true},
      {"drape", {"gauss-seidel"}, 1.8, 2.5, 1, true},          {"drape", {"colored-gs"}, 1.8, 2.5, 2, true},
  };
  for (const Limit& l : limits) {
    check_limit(kernel(), l, 16, l.scene == "paper" ? 100 : 150,
                [](Scene& s, double v) { s.relaxation = static_cast<float>(v); });
  }
}

// 3. Large time steps (hanging: no collider to tunnel through). Known limits at
// 16x16 with 8 substeps of 4 iterations: the textbook Jacobi survives dt 0.1
// (max stretch 0.74) and tears at 0.13 by frame 8; the Gauss-Seidel orders
// survive 0.25 and tear at 0.4 by frame 2. Nothing turns non-finite.
TEST_P(Kernel, KnownLimitTimeStep) {
  const std::vector<Limit> limits{
      {"hanging", {"reference", "jacobi"}, 0.1, 0.13, 8, false},
      {"hanging", {"gauss-seidel", "colored-gs"}, 0.25, 0.4, 2, false},
  };
  for (const Limit& l : limits) {
    check_limit(kernel(), l, 16, 150, [](Scene& s, double v) { s.dt = static_cast<float>(v); });
  }
}

// 3. Known limit of the reference model's summed Jacobi (reference, jacobi) at
// the paper's 32x32: dt 0.1 (four times the paper's) turns non-finite by frame
// 55, reported; the in-place orders stay finite (the paper's dt 0.025 is fine
// for all, see the long runs).
TEST_P(Kernel, KnownLimitPaperLargeTimeStep) {
  Scene s = scene_at("paper", 32);
  s.dt = 0.1f;
  const Trace r = run(s, kernel(), 56);
  if (kernel() == "reference" || kernel() == "jacobi") {
    EXPECT_GE(r.metrics.first_non_finite_frame(), 40);
    EXPECT_LE(r.metrics.first_non_finite_frame(), 55);
    EXPECT_GE(r.metrics.first_non_finite_vertex(), 0);
  } else {
    EXPECT_EQ(r.metrics.non_finite_total(), 0u);
  }
}

// 3. Known limit (every kernel, discrete collisions): with a very large step the
// cloth passes through the sphere between two frames and never touches it.
TEST_P(Kernel, KnownLimitLargeStepsTunnelThroughTheSphere) {
  for (const std::string& name : {std::string("paper"), std::string("drape")}) {
    Scene s = scene_at(name, 16);
    s.dt = 10.0f;
    const Trace r = run(s, kernel(), 3);
    EXPECT_EQ(r.metrics.non_finite_total(), 0u) << name;
    EXPECT_EQ(r.metrics.max_penetration(), 0.0) << name << ": the cloth was caught";
    EXPECT_LT(r.final.z.maxCoeff(), -10.0f) << name;
    EXPECT_LT(r.metrics.max_stretch(), 0.001) << name;
  }
}

// 3. Huge cloths (16x16). Known limit (every kernel): once a constraint's |d|^2
// overflows to Inf the state turns non-finite in the first frame, reported: for
// the reference model once the two-apart edges overflow (|2 d| > 1.8e19: size >
// 1.38e20), for the textbook model once the diagonals do (size > 1.96e20), since
// with the exact rsqrt an overflowed bend gets 1/sqrt(Inf) = 0 and a full,
// finite correction instead; that collapses the bends silently, shown only by
// the stretch metric (max stretch 0.3-2.6 at size 1.5e20).
TEST_P(Kernel, KnownLimitHugeCloth) {
  for (const std::string& name : kScenes) {
    const bool reference = name == "paper";
    for (const auto& [size, finite] : std::vector<std::pair<float, bool>>{
             {1e18f, true}, {1.3e20f, true}, {1.5e20f, !reference}, {1.9e20f, !reference}, {2.1e20f, false}}) {
      Scene s = scene_at(name, 16);
      s.size = size;
      validate_scene(s);
      SCOPED_TRACE(name + " size " + std::to_string(size));
      const Trace r = run(s, kernel(), 3);
      if (finite) {
        EXPECT_EQ(r.metrics.non_finite_total(), 0u);
      } else {
        EXPECT_EQ(r.metrics.first_non_finite_frame(), 1);
        EXPECT_GE(r.metrics.first_non_finite_vertex(), 0);
      }
    }
  }
}

// 3. Tiny cloths (16x16). Known limit of the reference model's summed Jacobi
// (reference, jacobi on `paper`): below a size of about 1.3e-19 the squared
// lengths are subnormal floats, where the Quake rsqrt's bit trick is far off (an
// estimate 80 % low at 1e-40), and the cloth turns non-finite: at 1.2e-19 by
// frame 4, reported. The in-place orders and the textbook model (exact 1/sqrt)
// stay finite down to 1e-30 (where even the rest lengths underflow).
TEST_P(Kernel, KnownLimitTinyCloth) {
  for (const std::string& name : kScenes) {
    for (const float size : {1e-12f, 1.4e-19f, 1.2e-19f, 1e-30f}) {
      Scene s = scene_at(name, 16);
      s.size = size;
      validate_scene(s);
      SCOPED_TRACE(name + " size " + std::to_string(size));
      const Trace r = run(s, kernel(), 8);
      const bool summed_jacobi = name == "paper" && (kernel() == "reference" || kernel() == "jacobi");
      if (summed_jacobi && size < 1.3e-19f) {
        EXPECT_GE(r.metrics.first_non_finite_frame(), 1);
        EXPECT_LE(r.metrics.first_non_finite_frame(), size < 1e-20f ? 3 : 4);
        EXPECT_GE(r.metrics.first_non_finite_vertex(), 0);
      } else {
        EXPECT_EQ(r.metrics.non_finite_total(), 0u);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Stress, Kernel, ::testing::ValuesIn(kernel_names()),
                         [](const auto& p) { return param_name(p.param); });

} // namespace
