// PbdKernel's fast path (kernel/sweep.hpp and the fused Jacobi) against its
// scalar path, the constraint-by-constraint definition: the same bits for every
// order, every scene in scenes/ and synthetic scenes exercising each feature, at
// several mesh sizes (odd ones too) and several frames.
#include "kernel/grid.hpp"
#include "kernel/pbd.hpp"
#include "kernel/scene.hpp"
#include "tb/testing/helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

namespace {

using namespace clothsoc::kernel;
using clothsoc::testing::same_bits;

const std::string kScenesDir = CLOTHSOC_SCENES_DIR;

constexpr Solver kSolvers[] = {Solver::Jacobi, Solver::GaussSeidel, Solver::ColoredGaussSeidel};

// Runs `frames` frames on the fast path (on `threads` threads) and the scalar
// path from the same state and expects every position, velocity and statistic
// the same, frame by frame.
void expect_same(const Scene& scene, Solver solver, int frames, const std::function<void(State&)>& perturb = {},
                 int threads = 1) {
  SCOPED_TRACE("solver " + to_string(solver) + ", n " + std::to_string(scene.n) + ", threads " +
               std::to_string(threads));
  State fast = make_grid(scene);
  if (perturb) {
    perturb(fast);
  }
  State scalar = fast;
  const RestLengths rest = rest_lengths(scene); // x[n] - x[0] of the grid, defined for n = 1 too
  PbdKernel kf(scene, rest, solver, PbdPath::Fast, threads);
  PbdKernel ks(scene, rest, solver, PbdPath::Scalar);
  for (int f = 0; f < frames; ++f) {
    kf.frame(fast);
    ks.frame(scalar);
    ASSERT_TRUE(same_bits(fast, scalar)) << "frame " << f;
    const FrameStats& a = kf.last_stats();
    const FrameStats& b = ks.last_stats();
    ASSERT_EQ(a.iterations, b.iterations) << "frame " << f;
    ASSERT_EQ(a.collided, b.collided) << "frame " << f;
    ASSERT_EQ(a.slept, b.slept) << "frame " << f;
    ASSERT_EQ(a.integrated_rows, b.integrated_rows) << "frame " << f;
  }
}

// A textbook scene with nothing switched on but gravity.
Scene textbook(int n) {
  Scene s;
  s.model = Model::Textbook;
  s.n = n;
  s.dt = 1.0f / 60.0f;
  s.substeps = 1;
  s.iterations = 3;
  s.relaxation = 1.0f;
  s.rsqrt = Rsqrt::Exact;
  s.gravity = {0.0f, 0.0f, -9.81f};
  return s;
}

constexpr int kSizes[] = {2, 3, 4, 5, 6, 7, 10, 16, 17, 31, 33, 64};

TEST(KernelFast, EveryScene) {
  std::error_code ec;
  const std::vector<std::string> names = scene_names(kScenesDir, ec);
  ASSERT_FALSE(ec);
  ASSERT_FALSE(names.empty());
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    Scene scene = load_scene(name, kScenesDir);
    for (int n : {scene.n, 7, 33, 64}) {
      scene.n = n;
      scene.iterations = std::min(scene.iterations, 24);
      for (Solver solver : kSolvers) {
        expect_same(scene, solver, 4);
      }
    }
  }
}

TEST(KernelFast, RsqrtKindsAndGuard) {
  for (Model model : {Model::Textbook, Model::Reference}) {
    for (Rsqrt r : {Rsqrt::Exact, Rsqrt::Quake0, Rsqrt::Quake1, Rsqrt::Quake2}) {
      for (bool guard : {true, false}) {
        SCOPED_TRACE(to_string(r) + (guard ? " guard" : " no guard") + (model == Model::Reference ? " ref" : ""));
        Scene s = textbook(17);
        s.model = model;
        s.rsqrt = r;
        s.zero_length_guard = guard;
        s.relaxation = model == Model::Reference ? 0.17f : 1.0f;
        s.sphere = SphereCollider{};
        // Coincident pairs (the guard's case; without it NaNs spread, the same NaNs).
        const auto coincide = [](State& st) {
          for (int i : {0, 5, 40, 100}) {
            st.x[i + 17] = st.x[i];
            st.y[i + 17] = st.y[i];
            st.z[i + 17] = st.z[i];
            st.x[i + 1] = st.x[i];
            st.y[i + 1] = st.y[i];
            st.z[i + 1] = st.z[i];
          }
        };
        for (Solver solver : kSolvers) {
          expect_same(s, solver, 3, coincide);
        }
      }
    }
  }
}

TEST(KernelFast, PinsCollidersDampingSubsteps) {
  for (int n : kSizes) {
    Scene s = textbook(n);
    s.pinned = {{0, 0}, {0, -1}, {-1, -1}};
    s.sphere = SphereCollider{{0.1f, -0.2f, 0.0f}, 1.1f};
    s.plane = PlaneCollider{{0.0f, 0.0f, 1.0f}, -0.5f};
    s.damping = 0.02f;
    s.substeps = 3;
    s.iterations = 5;
    for (Solver solver : kSolvers) {
      expect_same(s, solver, 30);
    }
    s.cull_collision = true;
    for (Solver solver : kSolvers) {
      expect_same(s, solver, 30);
    }
  }
}

// The in-place sweeps skip the inverse masses on rows whose masses are all 1
// (with relaxation 1), and run on padded rows: rows with a pin among rows without, in both chain blocks
// of Gauss-Seidel's passes 2 and 4 (32 rows each) and at their edges, coincident
// pairs (the guard) on both kinds of rows, and the same with relaxation 0.8.
TEST(KernelFast, UnitMassRows) {
  for (int n : {33, 70}) {
    for (float relaxation : {1.0f, 0.8f}) {
      for (bool guard : {true, false}) {
        SCOPED_TRACE("relaxation " + std::to_string(relaxation) + (guard ? " guard" : " no guard"));
        Scene s = textbook(n);
        s.relaxation = relaxation;
        s.zero_length_guard = guard;
        for (const std::array<int, 2>& pin : {std::array<int, 2>{5, 3}, {31, -1}, {32, 0}, {-3, 7}}) {
          s.pinned.push_back(pin);
        }
        s.sphere = SphereCollider{{0.0f, 0.0f, 1.0f}, 1.0f};
        const auto coincide = [n](State& st) {
          for (int i : {2 * n + 4, 40 * n / 2 + 9, 5 * n + 3}) {
            st.x[i + 1] = st.x[i];
            st.y[i + 1] = st.y[i];
            st.z[i + 1] = st.z[i];
          }
        };
        // Culled collision: p in rows of n; else in padded rows (PbdKernel's stride).
        for (bool cull : {false, true}) {
          s.cull_collision = cull;
          for (Solver solver : {Solver::GaussSeidel, Solver::ColoredGaussSeidel}) {
            expect_same(s, solver, 4, guard ? coincide : std::function<void(State&)>{});
          }
        }
      }
    }
  }
}

// All pinned but one row: constraints whose ends both have inverse mass 0.
TEST(KernelFast, BothEndsPinned) {
  Scene s = textbook(9);
  for (int c = 0; c < 9; ++c) {
    s.pinned.push_back({0, c});
    s.pinned.push_back({1, c});
  }
  for (Solver solver : kSolvers) {
    expect_same(s, solver, 10);
  }
}

TEST(KernelFast, ToleranceAndSleeping) {
  for (int n : {7, 33}) {
    for (Model model : {Model::Textbook, Model::Reference}) {
      Scene s = textbook(n);
      s.model = model;
      s.relaxation = model == Model::Reference ? 0.17f : 1.0f;
      s.rsqrt = model == Model::Reference ? Rsqrt::Quake1 : Rsqrt::Exact;
      s.iterations = 20;
      s.plane = PlaneCollider{{0.0f, 0.0f, 1.0f}, 1.5f};
      s.sphere = SphereCollider{};
      s.tolerance = 1e-4f;
      s.sleep_speed = 0.05f;
      s.sleep_steps = 3;
      s.damping = 0.05f;
      for (Solver solver : kSolvers) {
        expect_same(s, solver, 40);
      }
    }
  }
}

TEST(KernelFast, XpbdCompliance) {
  for (int n : kSizes) {
    Scene s = textbook(n);
    s.pinned = {{0, 0}, {0, -1}};
    s.sphere = SphereCollider{};
    s.substeps = 2;
    s.iterations = 4;
    for (const Compliance& c :
         {Compliance{1e-4f, 1e-5f, 1e-3f}, Compliance{0.0f, 1e-6f, 0.0f}, Compliance{1e-30f, 1e-30f, 1e-30f}}) {
      s.compliance = c;
      for (Solver solver : kSolvers) {
        expect_same(s, solver, 12);
      }
    }
  }
}

// Every size up to 40 for the in-place orders: their schedule's row lag must hold
// whatever the greedy colouring does near the edges (a lag of 2 rows a colour
// broke at n = 6 and 10 only).
TEST(KernelFast, EverySmallSize) {
  for (int n = 1; n <= 40; ++n) {
    Scene s = textbook(n);
    s.pinned = {{0, 0}};
    s.sphere = SphereCollider{};
    for (Solver solver : kSolvers) {
      expect_same(s, solver, 3);
    }
    s.model = Model::Reference;
    s.rsqrt = Rsqrt::Quake1;
    s.relaxation = 0.17f;
    for (Solver solver : kSolvers) {
      expect_same(s, solver, 3);
    }
  }
}

// Relaxation other than 1 (the stiffness scale of the in-place orders, Jacobi's omega).
TEST(KernelFast, Relaxation) {
  Scene s = textbook(33);
  s.relaxation = 0.6f;
  s.sphere = SphereCollider{};
  for (Solver solver : kSolvers) {
    expect_same(s, solver, 10);
  }
}

// The fused Jacobi (JacobiSweep) against the scalar loop over the whole matrix:
// tiny, odd and larger meshes; PBD and XPBD; every rsqrt; the guard on and off
// (with coincident pairs); relaxation 1 and not; pins; several frames.
TEST(KernelFast, JacobiMatrix) {
  for (int n : {1, 2, 3, 4, 5, 17, 33, 64}) {
    for (bool xpbd : {false, true}) {
      for (Rsqrt r : {Rsqrt::Exact, Rsqrt::Quake0, Rsqrt::Quake1, Rsqrt::Quake2}) {
        for (bool guard : {true, false}) {
          for (float omega : {1.0f, 0.6f, 1.5f}) {
            SCOPED_TRACE(to_string(r) + (guard ? " guard" : " no guard") + (xpbd ? " xpbd" : " pbd") + " omega " +
                         std::to_string(omega));
            Scene s = textbook(n);
            s.rsqrt = r;
            s.zero_length_guard = guard;
            s.relaxation = omega;
            s.iterations = 4;
            s.substeps = 2;
            s.pinned = {{0, 0}, {0, -1}};
            s.sphere = SphereCollider{};
            if (xpbd) {
              s.compliance = Compliance{1e-4f, 1e-5f, 1e-3f};
            }
            const auto coincide = [n](State& st) {
              for (int i : {0, 3, 40, 100}) {
                if (i + n + 1 < n * n) {
                  st.x[i + n] = st.x[i];
                  st.y[i + n] = st.y[i];
                  st.z[i + n] = st.z[i];
                  st.x[i + 1] = st.x[i];
                  st.y[i + 1] = st.y[i];
                  st.z[i + 1] = st.z[i];
                }
              }
            };
            expect_same(s, Solver::Jacobi, 5, coincide);
          }
        }
      }
    }
  }
}

// XPBD with every compliance 0 is plain PBD, bit for bit, on both paths; and a
// compliance of 0 in one family gives that family PBD's arithmetic.
TEST(KernelFast, ZeroComplianceIsPbd) {
  for (int n : {5, 17, 33}) {
    for (Solver solver : kSolvers) {
      for (PbdPath path : {PbdPath::Fast, PbdPath::Scalar}) {
        SCOPED_TRACE("solver " + to_string(solver) + ", n " + std::to_string(n) +
                     (path == PbdPath::Fast ? " fast" : " scalar"));
        Scene pbd = textbook(n);
        pbd.pinned = {{0, 0}, {0, -1}};
        pbd.sphere = SphereCollider{};
        pbd.iterations = 5;
        Scene zero = pbd;
        zero.compliance = Compliance{0.0f, 0.0f, 0.0f};
        State a = make_grid(pbd);
        State b = a;
        const RestLengths rest = rest_lengths(a);
        PbdKernel ka(pbd, rest, solver, path);
        PbdKernel kb(zero, rest, solver, path);
        for (int f = 0; f < 6; ++f) {
          ka.frame(a);
          kb.frame(b);
          ASSERT_TRUE(same_bits(a, b)) << "frame " << f;
        }
      }
    }
    // Stretch and bending compliant, shear 0: the diagonal rows take PBD's arithmetic.
    Scene s = textbook(n);
    s.sphere = SphereCollider{};
    s.compliance = Compliance{1e-4f, 0.0f, 1e-3f};
    for (Solver solver : kSolvers) {
      expect_same(s, solver, 6);
    }
  }
}

// `solver` on `threads` threads against the scalar loop, 4 frames of an n x n
// textbook scene (pins, the sphere, 2 steps of 5 iterations, relaxation 0.8),
// then with XPBD, then the reference model; returns that last scene.
Scene expect_same_on_threads(int n, Solver solver, int threads) {
  Scene s = textbook(n);
  s.pinned = {{0, 0}, {0, -1}};
  s.sphere = SphereCollider{};
  s.substeps = 2;
  s.iterations = 5;
  s.relaxation = 0.8f;
  expect_same(s, solver, 4, {}, threads);
  s.compliance = Compliance{1e-4f, 1e-5f, 1e-3f};
  expect_same(s, solver, 4, {}, threads);
  s.compliance = Compliance{};
  s.model = Model::Reference;
  s.rsqrt = Rsqrt::Quake1;
  s.relaxation = 0.17f;
  expect_same(s, solver, 4, {}, threads);
  return s;
}

// Threads over bands of rows: the same bits as the scalar loop (and so as one
// thread) for any thread count, including more threads than rows.
TEST(KernelFast, JacobiThreads) {
  for (int n : {1, 2, 3, 5, 17, 33, 64}) {
    for (int threads : {2, 3, 4, 7}) {
      (void)expect_same_on_threads(n, Solver::Jacobi, threads);
    }
  }
}

// Coloured Gauss-Seidel on threads (colour by colour, bands of rows within a
// colour): the same bits as the scalar loop for any thread count; Gauss-Seidel
// ignores the threads (its order is one sequence).
TEST(KernelFast, InPlaceThreads) {
  for (int n : {1, 2, 3, 5, 6, 10, 17, 33, 64}) {
    for (int threads : {2, 3, 4, 7}) {
      const Scene reference = expect_same_on_threads(n, Solver::ColoredGaussSeidel, threads);
      expect_same(reference, Solver::GaussSeidel, 2, {}, threads);
    }
  }
  const Scene s = textbook(33);
  EXPECT_EQ(PbdKernel(s, make_grid(s), Solver::ColoredGaussSeidel, PbdPath::Fast, 2).threads(), 2);
  EXPECT_EQ(PbdKernel(s, make_grid(s), Solver::Jacobi, PbdPath::Fast, 2).threads(), 2);
  EXPECT_EQ(PbdKernel(s, make_grid(s), Solver::GaussSeidel, PbdPath::Fast, 2).threads(), 1);
  EXPECT_EQ(PbdKernel(s, make_grid(s), Solver::Jacobi, PbdPath::Scalar, 2).threads(), 1);
}

// The reference model's frame on the fast path (vectorised update and sphere;
// Jacobi projects each row onto the sphere inside its sweep unless culled), with
// and without the sphere and culling, on one and two threads.
TEST(KernelFast, ReferenceModelColliders) {
  for (int n : {2, 5, 17, 33, 64}) {
    for (bool sphere : {false, true}) {
      for (bool cull : {false, true}) {
        for (Rsqrt r : {Rsqrt::Quake1, Rsqrt::Exact}) {
          SCOPED_TRACE(std::string(sphere ? "sphere" : "no sphere") + (cull ? " culled " : " ") + to_string(r));
          Scene s = textbook(n);
          s.model = Model::Reference;
          s.rsqrt = r;
          s.relaxation = 0.17f;
          s.iterations = 6;
          s.cull_collision = cull;
          if (sphere) {
            s.sphere = SphereCollider{};
          }
          for (Solver solver : kSolvers) {
            expect_same(s, solver, 6);
            expect_same(s, solver, 3, {}, 2);
          }
        }
      }
    }
  }
}

// The textbook step's integration and end inside the sweeps of its first and
// last iterations (one iteration: both in the same sweep), with and without
// colliders and culling (culled, the step ends after the collision instead).
TEST(KernelFast, FusedStep) {
  for (int n : {1, 2, 3, 4, 17, 40}) {
    for (int iterations : {1, 2, 3}) {
      for (int colliders : {0, 1, 2}) {
        for (bool cull : {false, true}) {
          SCOPED_TRACE("iterations " + std::to_string(iterations) + ", colliders " + std::to_string(colliders) +
                       (cull ? ", culled" : ""));
          Scene s = textbook(n);
          s.iterations = iterations;
          s.substeps = 3;
          s.damping = 0.03f;
          s.pinned = {{0, 0}, {-1, -1}};
          s.cull_collision = cull;
          if (colliders >= 1) {
            s.sphere = SphereCollider{{0.0f, 0.0f, -0.3f}, 0.8f};
          }
          if (colliders >= 2) {
            s.plane = PlaneCollider{{0.0f, 0.0f, 1.0f}, -0.2f};
          }
          for (Solver solver : kSolvers) {
            expect_same(s, solver, 8);
          }
        }
      }
    }
  }
}

// Larger meshes: several pairs of 16-row blocks of Gauss-Seidel's chains (and
// their schedule), tiles cut at the row's end, the coloured order's pair segments.
TEST(KernelFast, LargerMeshes) {
  for (int n : {95, 130}) {
    Scene s = textbook(n);
    s.pinned.push_back({0, 0}); // (push_back: GCC 12 misreads the list assignment here as a null memmove)
    s.pinned.push_back({0, -1});
    s.sphere = SphereCollider{};
    s.iterations = 4;
    for (Solver solver : kSolvers) {
      expect_same(s, solver, 3);
    }
    s.compliance = Compliance{1e-4f, 1e-5f, 1e-3f};
    for (Solver solver : kSolvers) {
      expect_same(s, solver, 3);
    }
  }
}

} // namespace
