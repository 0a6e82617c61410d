// The converged double-precision reference (kernel/converged.hpp): that it is
// the float kernels' physics in double (same settings, nearby trajectories),
// that its budget converges (stretch falls to a floor), and that it keeps the
// scene's hard constraints (pins, colliders) and stays finite.
#include "kernel/converged.hpp"
#include "kernel/grid.hpp"
#include "kernel/metrics.hpp"
#include "kernel/scene.hpp"
#include "kernel/variants.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

namespace {

using namespace clothsoc::kernel;

Scene textbook_drape(int n, float height) {
  Scene s;
  s.name = "test-drape";
  s.model = Model::Textbook;
  s.n = n;
  s.dt = 1.0f / 60.0f;
  s.substeps = 8;
  s.iterations = 4;
  s.relaxation = 1.0f;
  s.rsqrt = Rsqrt::Exact;
  s.solver = Solver::GaussSeidel;
  s.gravity = {0.0f, 0.0f, -9.81f};
  s.damping = 0.01f;
  s.height = height;
  s.sphere = SphereCollider{};
  return s;
}

Scene paper_scene(int n) {
  Scene s; // the defaults are the paper's constants
  s.name = "test-paper";
  s.n = n;
  s.sphere = SphereCollider{};
  return s;
}

// A deterministic scramble of the flat grid, so that every constraint starts
// violated (up to about `amount` of the cloth's size); in the plane only when
// `in_plane` (see MoreIterationsReduceStretchDownToAFloor).
State scrambled(const Scene& s, float amount, bool in_plane = false) {
  State st = make_grid(s);
  std::uint32_t seed = 12345u;
  const auto next = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return static_cast<float>(seed >> 8) / static_cast<float>(1u << 24) - 0.5f;
  };
  for (Eigen::Index i = 0; i < st.x.size(); ++i) {
    st.x[i] += amount * next();
    st.y[i] += amount * next();
    st.z[i] += in_plane ? 0.0f : amount * next();
  }
  return st;
}

double min_distance_to(const State& st, const SphereCollider& sp) {
  double least = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < st.x.size(); ++i) {
    const double dx = static_cast<double>(st.x[i]) - static_cast<double>(sp.center[0]);
    const double dy = static_cast<double>(st.y[i]) - static_cast<double>(sp.center[1]);
    const double dz = static_cast<double>(st.z[i]) - static_cast<double>(sp.center[2]);
    least = std::min(least, std::sqrt(dx * dx + dy * dy + dz * dz));
  }
  return least;
}

double largest_stretch(const Scene& s, const State& st) {
  return compute_metrics(s, st).max_stretch();
}

// The float kernel and the converged kernel with the float kernel's own budget
// and order: the same physics, so they part only by float rounding, which the
// contact with the sphere (from frame 4 on here) amplifies but not to the
// scale of an edge (0.27 at n = 16).
TEST(Converged, TextbookStaysNearTheFloatKernelWithItsSettings) {
  struct Case {
    const char* kernel;
    Solver solver;
  };
  // PBD, and XPBD with a compliance of each family (multipliers kept across iterations).
  for (const Compliance& compliance : {Compliance{}, Compliance{1e-6f, 1e-5f, 1e-4f}})
    for (const Case& c : {Case{"gauss-seidel", Solver::GaussSeidel}, Case{"colored-gs", Solver::ColoredGaussSeidel},
                          Case{"jacobi", Solver::Jacobi}}) {
      SCOPED_TRACE(compliance.any() ? "xpbd" : "pbd");
      Scene s = textbook_drape(16, 1.05f);
      s.solver = c.solver;
      s.compliance = compliance;
      State f32 = make_grid(s);
      State f64 = f32;
      const auto fk = make_kernel(c.kernel, s, f32);
      ConvergedKernel ck(s, f64, ConvergedBudget{s.substeps, s.iterations, c.solver});
      bool touched = false;
      for (int frame = 1; frame <= 8; ++frame) {
        fk->frame(f32);
        ck.frame(f64);
        touched = touched || min_distance_to(f64, *s.sphere) < 1.0 + 1e-5;
        const Distance d = distance(f32, f64);
        EXPECT_LT(d.max, 1e-5) << c.kernel << " frame " << frame;
        EXPECT_LT(d.rms, 5e-6) << c.kernel << " frame " << frame;
      }
      EXPECT_TRUE(touched) << c.kernel << ": the cloth never reached the sphere, so the test shows little";
    }
}

// The paper's frame with one iteration: the float kernel with the exact 1/sqrt
// (generic Jacobi, summed, BIAS) and the double one differ by float rounding
// only; the float kernel with the paper's Quake rsqrt is much further away,
// which is what the converged reference is meant to expose.
TEST(Converged, ReferenceWithOneIterationIsTheFloatReferenceInDouble) {
  Scene s = paper_scene(16);
  s.iterations = 1;
  s.rsqrt = Rsqrt::Exact;
  const State start = scrambled(s, 0.05f);
  State f32 = start;
  State f64 = start;
  const auto fk = make_kernel("jacobi", s, make_grid(s));
  ConvergedKernel ck(s, make_grid(s), ConvergedBudget{1, 1, Solver::Jacobi});
  for (int frame = 1; frame <= 5; ++frame) {
    fk->frame(f32);
    ck.frame(f64);
    EXPECT_LT(distance(f32, f64).max, 2e-6 * frame) << "frame " << frame;
  }
  Scene quake = s;
  quake.rsqrt = Rsqrt::Quake1;
  State q32 = start;
  const auto qk = make_kernel("jacobi", quake, make_grid(quake));
  for (int frame = 1; frame <= 5; ++frame) {
    qk->frame(q32);
  }
  EXPECT_GT(distance(q32, f64).max, 20.0 * distance(f32, f64).max);
}

// More iterations of one step from a scrambled cloth: the stretch falls with
// every doubling until it reaches the floor that rounding the result to float
// leaves (about 4e-7 of an edge here), for both models and the in-place and
// Jacobi orders. The scramble stays in the plane: every constraint of a flat
// sheet lies in it, so an out-of-plane offset is second order in all of them
// and PBD removes it only sublinearly (a plateau near 1e-5 that thousands of
// iterations barely lower), which is PBD's nature, not this kernel's.
TEST(Converged, MoreIterationsReduceStretchDownToAFloor) {
  struct Case {
    const char* what;
    Scene scene;
    Solver solver;
  };
  Scene tb = textbook_drape(12, 2.0f);
  tb.sphere.reset();
  tb.gravity = {0.0f, 0.0f, 0.0f};
  tb.damping = 0.0f;
  Scene ref = paper_scene(12);
  ref.sphere.reset();
  for (const Case& c :
       {Case{"textbook gauss-seidel", tb, Solver::GaussSeidel}, Case{"textbook jacobi", tb, Solver::Jacobi},
        Case{"reference jacobi", ref, Solver::Jacobi}, Case{"reference gauss-seidel", ref, Solver::GaussSeidel}}) {
    const State start = scrambled(c.scene, 0.04f, true);
    const double initial = largest_stretch(c.scene, start);
    ASSERT_GT(initial, 0.05) << c.what;
    double previous = initial;
    double last = initial;
    for (int iterations = 1; iterations <= 4096; iterations *= 2) {
      State st = start;
      ConvergedKernel k(c.scene, make_grid(c.scene), ConvergedBudget{1, iterations, c.solver});
      k.frame(st);
      last = largest_stretch(c.scene, st);
      if (previous > 1e-6) {
        EXPECT_LT(last, previous) << c.what << ", " << iterations << " iterations";
      }
      previous = last;
    }
    EXPECT_LT(last, 1e-6) << c.what;
  }
}

TEST(Converged, PinnedVerticesNeverMove) {
  Scene s = textbook_drape(12, 2.0f);
  s.sphere.reset();
  s.pinned = {{0, 0}, {0, -1}};
  State st = make_grid(s);
  const State start = st;
  ConvergedKernel k(s, st, ConvergedBudget{8, 16, Solver::GaussSeidel});
  for (int frame = 0; frame < 60; ++frame) {
    k.frame(st);
  }
  for (int i : pinned_indices(s)) {
    EXPECT_EQ(st.x[i], start.x[i]) << "vertex " << i;
    EXPECT_EQ(st.y[i], start.y[i]) << "vertex " << i;
    EXPECT_EQ(st.z[i], start.z[i]) << "vertex " << i;
    EXPECT_EQ(st.vx[i], 0.0f);
    EXPECT_EQ(st.vy[i], 0.0f);
    EXPECT_EQ(st.vz[i], 0.0f);
  }
  // The rest of the cloth did hang down, and stays close to its rest lengths.
  EXPECT_LT(st.z[static_cast<Eigen::Index>(11 * 12 + 6)], start.z[0] - 1.0f);
  EXPECT_LT(compute_metrics(s, st).max_stretch(), 0.01);
}

// No vertex ends a frame inside the collider by more than float rounding, in
// either model, and the cloth does reach it (else the check would be empty).
TEST(Converged, TheSphereIsRespected) {
  struct Case {
    const char* what;
    Scene scene;
    ConvergedBudget budget;
    int frames;
  };
  Scene ref = paper_scene(16);
  for (const Case& c : {Case{"textbook", textbook_drape(16, 1.05f), ConvergedBudget{8, 8, Solver::GaussSeidel}, 40},
                        Case{"reference", ref, ConvergedBudget{1, 64, Solver::Jacobi}, 80}}) {
    State st = make_grid(c.scene);
    ConvergedKernel k(c.scene, st, c.budget);
    double closest = std::numeric_limits<double>::infinity();
    for (int frame = 1; frame <= c.frames; ++frame) {
      k.frame(st);
      const double least = min_distance_to(st, *c.scene.sphere);
      EXPECT_GT(least, 1.0 - 1e-6) << c.what << " frame " << frame;
      EXPECT_LT(compute_metrics(c.scene, st).penetration, 1e-6) << c.what << " frame " << frame;
      closest = std::min(closest, least);
    }
    EXPECT_LT(closest, 1.0 + 1e-5) << c.what << ": never touched the sphere";
  }
}

// The kernel carries on in double from its own output, and restarts from the
// floats when the caller hands it a state it did not write.
TEST(Converged, ContinuesInDoubleAndRestartsFromAChangedState) {
  Scene s = paper_scene(12);
  s.iterations = 8;
  const State start = scrambled(s, 0.03f);
  const ConvergedBudget budget{1, 8, Solver::Jacobi};

  State continued = start;
  ConvergedKernel a(s, make_grid(s), budget);
  a.frame(continued);
  State shifted = continued;
  a.frame(continued);

  // From the rounded floats instead of the doubles: the scrambled cloth's
  // doubles are not floats, so the second frame differs, at rounding scale.
  State restarted = start;
  ConvergedKernel b(s, make_grid(s), budget);
  b.frame(restarted);
  ConvergedKernel fresh(s, make_grid(s), budget);
  fresh.frame(restarted);
  EXPECT_FALSE(continued == restarted);
  EXPECT_LT(distance(continued, restarted).max, 2e-6);

  // A state changed behind its back: the kernel starts over from it, exactly
  // as a new kernel would.
  for (Eigen::Index i = 0; i < shifted.x.size(); ++i) {
    shifted.x[i] += 0.25f;
  }
  State expected = shifted;
  ConvergedKernel c(s, make_grid(s), budget);
  c.frame(expected);
  b.frame(shifted);
  EXPECT_TRUE(shifted == expected);
}

// A coincident pair would be 0 * inf with the exact 1/sqrt; the reference
// guards it even when the scene's own guard is off.
TEST(Converged, CoincidentVerticesStayFinite) {
  for (const Model model : {Model::Textbook, Model::Reference}) {
    Scene s = model == Model::Textbook ? textbook_drape(8, 2.0f) : paper_scene(8);
    s.zero_length_guard = false;
    State st = make_grid(s);
    st.x[1] = st.x[0];
    st.y[1] = st.y[0];
    st.z[1] = st.z[0];
    ConvergedKernel k(s, make_grid(s), ConvergedBudget{1, 16, Solver::GaussSeidel});
    for (int frame = 0; frame < 5; ++frame) {
      k.frame(st);
    }
    EXPECT_EQ(compute_metrics(s, st).non_finite, 0u) << to_string(model);
    EXPECT_TRUE(std::isfinite(distance(st, make_grid(s)).max)) << to_string(model);
  }
}

TEST(Converged, RefusesWhatTheModelCannotRun) {
  const Scene ref = paper_scene(8);
  EXPECT_THROW(ConvergedKernel(ref, make_grid(ref), ConvergedBudget{2, 8, Solver::Jacobi}), std::invalid_argument);
  const Scene tb = textbook_drape(8, 2.0f);
  EXPECT_THROW(ConvergedKernel(tb, make_grid(tb), ConvergedBudget{0, 8, Solver::GaussSeidel}), std::invalid_argument);
  EXPECT_THROW(ConvergedKernel(tb, make_grid(tb), ConvergedBudget{1, -1, Solver::GaussSeidel}), std::invalid_argument);
  ConvergedKernel k(tb, make_grid(tb), ConvergedBudget{1, 1, Solver::GaussSeidel});
  Scene other = tb;
  other.n = 9;
  State wrong = make_grid(other);
  EXPECT_THROW(k.frame(wrong), std::invalid_argument);
}

} // namespace
