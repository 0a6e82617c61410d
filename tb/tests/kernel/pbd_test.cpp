// Textbook PBD and the variant interface: constraint order and colouring,
// pinned vertices, the zero-length guard, rsqrt variants, free fall, colliders,
// and every variant name.
#include "kernel/grid.hpp"
#include "kernel/metrics.hpp"
#include "kernel/pbd.hpp"
#include "kernel/reference.hpp"
#include "kernel/rsqrt.hpp"
#include "kernel/scene.hpp"
#include "kernel/variants.hpp"
#include "tb/testing/helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace {

using namespace clothsoc::kernel;

const std::string kScenesDir = CLOTHSOC_SCENES_DIR;

Scene textbook(int n, Solver solver) {
  Scene s;
  s.model = Model::Textbook;
  s.n = n;
  s.dt = 1.0f / 60.0f;
  s.substeps = 4;
  s.iterations = 4;
  s.solver = solver;
  s.relaxation = 1.0f;
  s.rsqrt = Rsqrt::Exact;
  s.gravity = {0.0f, 0.0f, -9.81f};
  return s;
}

TEST(KernelPbd, ConstraintsFollowTheReferencePassOrder) {
  const int n = 6;
  const auto cs = grid_constraints(n, rest_lengths(make_grid(textbook(n, Solver::Jacobi))));
  ASSERT_EQ(cs.size(), constraint_count(n));
  EXPECT_EQ(cs.front().a, 0);
  EXPECT_EQ(cs.front().b, n); // pass 1: (0,0)-(1,0)
  EXPECT_EQ(cs.back().a, (n - 1) * n + (n - 2));
  EXPECT_EQ(cs.back().b, (n - 2) * n + (n - 1)); // pass 6: (n-1,n-2)-(n-2,n-1)
  EXPECT_EQ(cs.back().family, Family::Diagonal);
}

TEST(KernelPbd, ColoursShareNoVertex) {
  for (int n : {2, 3, 8, 33}) {
    const auto cs = grid_constraints(n, RestLengths{1.0f, 2.0f, 1.4f});
    int colors = 0;
    const auto color = color_constraints(cs, n * n, &colors);
    std::set<std::pair<int, int>> seen; // (colour, vertex)
    for (std::size_t k = 0; k < cs.size(); ++k) {
      EXPECT_TRUE(seen.insert({color[k], cs[k].a}).second) << "n " << n << " constraint " << k;
      EXPECT_TRUE(seen.insert({color[k], cs[k].b}).second) << "n " << n << " constraint " << k;
    }
    // At least as many colours as the busiest vertex has constraints; a grid
    // vertex has at most 12, so greedy needs at most 23.
    std::vector<int> degree(static_cast<std::size_t>(n * n), 0);
    for (const Constraint& c : cs) {
      ++degree[static_cast<std::size_t>(c.a)];
      ++degree[static_cast<std::size_t>(c.b)];
    }
    EXPECT_GE(colors, *std::max_element(degree.begin(), degree.end()));
    EXPECT_LE(colors, 23);
  }
}

TEST(KernelPbd, PinnedVerticesStayBitIdentical) {
  for (const char* name : {"reference", "jacobi", "gauss-seidel", "colored-gs"}) {
    Scene s = load_scene("hanging", kScenesDir);
    s.n = 16;
    State st = make_grid(s);
    const State start = st;
    const auto k = make_kernel(name, s, st);
    for (int f = 0; f < 60; ++f) {
      k->frame(st);
    }
    for (int i : pinned_indices(s)) {
      EXPECT_EQ(st.x[i], start.x[i]) << name;
      EXPECT_EQ(st.y[i], start.y[i]) << name;
      EXPECT_EQ(st.z[i], start.z[i]) << name;
      EXPECT_EQ(st.vz[i], 0.0f) << name;
    }
    // The rest of the cloth has fallen and swung below the pins.
    EXPECT_LT(st.z[static_cast<Eigen::Index>(st.size()) - 1], start.z[0] - 1.0f) << name;
    EXPECT_EQ(compute_metrics(s, st).non_finite, 0u) << name;
  }
}

// Two coincident vertices: with an exact 1/sqrt the correction is 0 * inf = NaN;
// the guard skips the pair and keeps everything finite.
TEST(KernelPbd, ZeroLengthGuardKeepsCoincidentVerticesFinite) {
  for (Solver solver : {Solver::Jacobi, Solver::GaussSeidel, Solver::ColoredGaussSeidel}) {
    for (bool guard : {true, false}) {
      Scene s = textbook(8, solver);
      s.zero_length_guard = guard;
      // Vertices 0 and n are the pair of the first constraint in every order, so an
      // in-place order cannot pull them apart before projecting it.
      State st = make_grid(s);
      st.x[s.n] = st.x[0];
      st.y[s.n] = st.y[0];
      st.z[s.n] = st.z[0];
      PbdKernel k(s, make_grid(s), solver);
      k.frame(st);
      const std::size_t bad = compute_metrics(s, st).non_finite;
      if (guard) {
        EXPECT_EQ(bad, 0u) << to_string(solver);
      } else {
        EXPECT_GT(bad, 0u) << to_string(solver) << ": without the guard the NaN should appear";
      }
    }
  }
}

// Where no pair is coincident the guard changes nothing, bit for bit.
TEST(KernelPbd, ZeroLengthGuardDoesNotChangeOrdinaryResults) {
  for (Solver solver : {Solver::Jacobi, Solver::GaussSeidel, Solver::ColoredGaussSeidel}) {
    Scene on = textbook(12, solver);
    on.sphere = SphereCollider{};
    Scene off = on;
    off.zero_length_guard = false;
    State a = make_grid(on);
    State b = a;
    PbdKernel ka(on, a, solver);
    PbdKernel kb(off, b, solver);
    for (int f = 0; f < 40; ++f) {
      ka.frame(a);
      kb.frame(b);
    }
    EXPECT_TRUE(a == b) << to_string(solver);
  }
}

TEST(KernelPbd, RsqrtVariantsHaveTheirKnownErrors) {
  double worst[4] = {0, 0, 0, 0};
  for (float v = 1e-4f; v < 1e4f; v *= 1.01f) {
    const double exact = 1.0 / std::sqrt(double(v));
    const Rsqrt kinds[4] = {Rsqrt::Exact, Rsqrt::Quake0, Rsqrt::Quake1, Rsqrt::Quake2};
    for (int k = 0; k < 4; ++k) {
      worst[k] = std::max(worst[k], std::fabs(rsqrt(kinds[k], v) - exact) / exact);
    }
  }
  EXPECT_LT(worst[0], 1.2e-7);  // 1/sqrtf: about 8.9e-8
  EXPECT_LT(worst[1], 0.035);   // the bare estimate: about 3.4 %
  EXPECT_LT(worst[2], 0.00176); // one Newton step: 0.175 %
  EXPECT_GT(worst[2], 0.0017);
  EXPECT_LT(worst[3], 5e-6); // two steps: 4.7e-6
}

// No collider: the cloth's centre of mass falls as symplectic Euler predicts,
// z_k = z_0 + g h^2 k (k + 1) / 2 for k substeps of h, and constraints do not
// deform it (exact rsqrt: no bias).
TEST(KernelPbd, FreeFallMatchesTheClosedFormWithoutDeforming) {
  for (Solver solver : {Solver::Jacobi, Solver::GaussSeidel, Solver::ColoredGaussSeidel}) {
    Scene s = textbook(16, solver);
    State st = make_grid(s);
    PbdKernel k(s, st, solver);
    const int frames = 30;
    for (int f = 0; f < frames; ++f) {
      k.frame(st);
    }
    const double h = double(s.dt) / s.substeps;
    const double steps = double(frames) * s.substeps;
    const double expected = 2.0 + (-9.81) * h * h * steps * (steps + 1) / 2.0;
    // fp32 limits the match: v = (p - x) / h loses about ulp(x) / h per step
    // (3e-5 here), which over 120 steps adds up to a few 1e-4.
    EXPECT_NEAR(st.z.cast<double>().mean(), expected, 1e-3) << to_string(solver);
    const FrameMetrics m = compute_metrics(s, st);
    EXPECT_LT(m.max_stretch(), 1e-4) << to_string(solver);
  }
}

TEST(KernelPbd, SphereAndGroundStopTheCloth) {
  for (const char* name : {"drape", "ground"}) {
    Scene s = load_scene(name, kScenesDir);
    s.n = 16;
    State st = make_grid(s);
    const auto k = make_kernel(default_kernel(s), s, st);
    double deepest = 0.0;
    for (int f = 0; f < 150; ++f) {
      k->frame(st);
      deepest = std::max(deepest, compute_metrics(s, st).penetration);
    }
    const FrameMetrics m = compute_metrics(s, st);
    EXPECT_EQ(m.non_finite, 0u) << name;
    EXPECT_LT(deepest, 1e-3) << name; // collisions are projected last in every iteration
    EXPECT_LT(m.max_stretch(), 0.25) << name;
  }
}

// The reference model through the generic kernel with the Jacobi order is the
// fused reference kernel, bit for bit; the coloured order is a different cloth.
TEST(KernelPbd, ReferenceModelJacobiIsTheReference) {
  Scene s = load_scene("paper", kScenesDir);
  s.n = 12;
  s.iterations = 8;
  State a = make_grid(s);
  State b = a;
  State c = a;
  PbdKernel generic(s, a, Solver::Jacobi);
  const auto fused = make_kernel("reference", s, b);
  const auto colored = make_kernel("colored-gs", s, c);
  for (int f = 0; f < 70; ++f) {
    generic.frame(a);
    fused->frame(b);
    colored->frame(c);
  }
  EXPECT_TRUE(a == b);
  const Distance d = distance(b, c);
  EXPECT_GT(d.max, 0.0);
  EXPECT_EQ(compute_metrics(s, c).non_finite, 0u);
}

TEST(KernelPbd, VariantNamesAndErrors) {
  const Scene s = load_scene("paper", kScenesDir);
  const State st = make_grid(s);
  for (const KernelInfo& info : kernel_list()) {
    EXPECT_EQ(make_kernel(info.name, s, st)->name(), info.name);
    EXPECT_FALSE(info.summary.empty());
  }
  EXPECT_EQ(default_kernel(s), "reference");
  EXPECT_EQ(default_kernel(load_scene("drape", kScenesDir)), "colored-gs");
  try {
    (void)make_kernel("warp-drive", s, st);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown kernel 'warp-drive' (known: reference, jacobi"), std::string::npos)
        << e.what();
  }
}

TEST(KernelPbd, KernelRefusesAStateOfAnotherSize) {
  const Scene s = textbook(8, Solver::Jacobi);
  PbdKernel k(s, make_grid(s), Solver::Jacobi);
  State other;
  other.resize(9);
  EXPECT_THROW(k.frame(other), std::invalid_argument);
}

// ---------------------------------------------------------------- XPBD

// A drape with pins at two corners (so both endpoint masses occur), a sphere and
// the ground, after `frames` frames; compliance `alpha` for every family.
State xpbd_run(Solver solver, float alpha, int iterations, int frames, int n = 12) {
  Scene s = textbook(n, solver);
  s.iterations = iterations;
  s.damping = 0.01f;
  s.sphere = SphereCollider{};
  s.plane = PlaneCollider{{0.0f, 0.0f, 1.0f}, -1.5f};
  s.pinned = {{0, 0}, {0, -1}};
  s.compliance = Compliance{alpha, alpha, alpha};
  State st = make_grid(s);
  PbdKernel k(s, st, solver);
  for (int f = 0; f < frames; ++f) {
    k.frame(st);
  }
  return st;
}

// Zero compliance is PBD exactly, and the XPBD arithmetic reduces to it: with a
// compliance so small that alpha~ vanishes next to w_a + w_b and alpha~ lambda
// next to L (1e-30 m/N), every order runs the XPBD path (multipliers kept) and
// gives today's PBD result bit for bit.
TEST(KernelPbd, XpbdWithoutComplianceIsPbdBitForBit) {
  for (const Solver solver : {Solver::Jacobi, Solver::GaussSeidel, Solver::ColoredGaussSeidel}) {
    SCOPED_TRACE(to_string(solver));
    const State pbd = xpbd_run(solver, 0.0f, 4, 30);
    EXPECT_TRUE(clothsoc::testing::same_bits(pbd, xpbd_run(solver, 1e-30f, 4, 30)));
    EXPECT_FALSE(clothsoc::testing::same_bits(pbd, xpbd_run(solver, 1e-5f, 4, 30))); // and compliance does act
  }
}

// The XPBD paper's claim: with a compliance the cloth's stiffness no longer
// depends on the iteration count, where PBD's does (its constraints get stiffer
// with every iteration). Mean edge stretch after 60 frames at 4 and 32
// iterations a step.
TEST(KernelPbd, XpbdStiffnessDoesNotDependOnTheIterationCount) {
  const auto edge_stretch = [](float alpha, int iterations) {
    Scene s = textbook(24, Solver::ColoredGaussSeidel);
    s.sphere = SphereCollider{};
    return compute_metrics(s, xpbd_run(Solver::ColoredGaussSeidel, alpha, iterations, 60, 24))
        .stretch[static_cast<std::size_t>(Family::Edge)]
        .mean;
  };
  const double pbd4 = edge_stretch(0.0f, 4), pbd32 = edge_stretch(0.0f, 32);
  const double xpbd4 = edge_stretch(1e-4f, 4), xpbd32 = edge_stretch(1e-4f, 32);
  EXPECT_GT(pbd4 / pbd32, 1.5) << pbd4 << " vs " << pbd32; // PBD: 8 times the iterations, much stiffer
  EXPECT_NEAR(xpbd4 / xpbd32, 1.0, 0.05) << xpbd4 << " vs " << xpbd32;
  EXPECT_GT(xpbd32, 2.0 * pbd32); // and the compliance is what sets it: softer than rigid
}

// Each family takes its own compliance: a soft bend leaves the edges nearly as
// rigid as before and lets the bending pairs give.
TEST(KernelPbd, XpbdComplianceIsPerFamily) {
  Scene s = textbook(16, Solver::GaussSeidel);
  s.sphere = SphereCollider{};
  const auto metrics_with = [&](Compliance c) {
    Scene t = s;
    t.compliance = c;
    State st = make_grid(t);
    PbdKernel k(t, st, Solver::GaussSeidel);
    for (int f = 0; f < 60; ++f) {
      k.frame(st);
    }
    return compute_metrics(t, st);
  };
  const FrameMetrics rigid = metrics_with({});
  const FrameMetrics soft_bend = metrics_with({0.0f, 0.0f, 1e-3f});
  const auto mean = [](const FrameMetrics& m, Family f) { return m.stretch[static_cast<std::size_t>(f)].mean; };
  EXPECT_GT(mean(soft_bend, Family::Bend), 2.0 * mean(rigid, Family::Bend));
  EXPECT_LT(mean(soft_bend, Family::Edge), 2.0 * mean(rigid, Family::Edge));
}

TEST(KernelPbd, CompliancePerStepIsAlphaOverHSquared) {
  const auto a = compliance_per_step(Compliance{1e-6f, 2e-6f, 3e-6f}, 0.01f);
  EXPECT_EQ(a[static_cast<std::size_t>(Family::Edge)], static_cast<float>(1e-6f / (double{0.01f} * double{0.01f})));
  EXPECT_EQ(a[static_cast<std::size_t>(Family::Diagonal)], static_cast<float>(2e-6f / (double{0.01f} * double{0.01f})));
  EXPECT_EQ(a[static_cast<std::size_t>(Family::Bend)], static_cast<float>(3e-6f / (double{0.01f} * double{0.01f})));
}

} // namespace
