// Skipping what a scene does not need (kernel/skip.hpp, Scene::cull_collision,
// Scene::tolerance): the output is bit-identical where the skipped work had no
// effect, and each kernel reports what it skipped (FrameStats) for the timing
// model.
#include "kernel/grid.hpp"
#include "kernel/metrics.hpp"
#include "kernel/rsqrt.hpp"
#include "kernel/scene.hpp"
#include "kernel/skip.hpp"
#include "kernel/variants.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

namespace {

using namespace clothsoc::kernel;

const std::string kScenesDir = CLOTHSOC_SCENES_DIR;

bool same_bits(const State& a, const State& b) {
  const auto eq = [](const Array& x, const Array& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), sizeof(float) * x.size()) == 0;
  };
  return eq(a.x, b.x) && eq(a.y, b.y) && eq(a.z, b.z) && eq(a.vx, b.vx) && eq(a.vy, b.vy) && eq(a.vz, b.vz);
}

// Runs `frames` frames and returns the state; stats of every frame appended.
State run(const Scene& scene, const std::string& kernel, int frames, std::vector<FrameStats>* stats = nullptr,
          int threads = 1) {
  State s = make_grid(scene);
  auto k = make_kernel(kernel, scene, s, threads);
  for (int f = 0; f < frames; ++f) {
    k->frame(s);
    if (stats != nullptr) {
      stats->push_back(k->last_stats());
    }
  }
  return s;
}

// The skip test's premise: the paper's collision never moves a vertex with
// |p|^2 >= 1. Every float in [1, 16) (the Quake estimate's error repeats every
// two octaves: one exponent step of the input is half a step of the estimate).
TEST(KernelSkip, QuakeRsqrtIsBelowOneForEveryNormAtLeastOne) {
  std::uint64_t checked = 0;
  for (std::uint32_t bits = std::bit_cast<std::uint32_t>(1.0f); bits < std::bit_cast<std::uint32_t>(16.0f); ++bits) {
    const float x = std::bit_cast<float>(bits);
    ASSERT_LT(rsqrt_quake(x), 1.0f) << "x = " << x;
    ++checked;
  }
  EXPECT_EQ(checked, 4u << 23);
  // Just below 1 the collision does fire: the test is not vacuous.
  EXPECT_FALSE(rsqrt_quake(0.99f) < 1.0f);
}

TEST(KernelSkip, ReferenceCollisionTestMatchesItsPremise) {
  const float far[3] = {2.0f, 1.0f, 1.0001f};
  const float zero[3] = {0.0f, 0.0f, 0.0f};
  EXPECT_FALSE(reference_collision_needed(far, zero, zero, 3)); // every |p|^2 >= 1
  const float near[3] = {2.0f, 0.999f, 3.0f};
  EXPECT_TRUE(reference_collision_needed(near, zero, zero, 3));
  const float nan[1] = {std::numeric_limits<float>::quiet_NaN()};
  EXPECT_TRUE(reference_collision_needed(nan, zero, zero, 1)); // unknown: do not skip
}

// The paper scene falling onto its sphere, culled and not, for every kernel:
// the same bits every frame; before contact the kernel reports skipped collisions.
class CullPaper : public ::testing::TestWithParam<std::string> {};

TEST_P(CullPaper, BitIdenticalAndSkipsBeforeContact) {
  Scene scene = load_scene("paper", kScenesDir);
  scene.iterations = 2;
  Scene culled = scene;
  culled.cull_collision = true;
  std::vector<FrameStats> stats, plain_stats;
  const int frames = 70; // contact near frame 56
  const State a = run(scene, GetParam(), frames, &plain_stats);
  const State b = run(culled, GetParam(), frames, &stats);
  EXPECT_TRUE(same_bits(a, b));
  ASSERT_EQ(stats.size(), static_cast<std::size_t>(frames));
  EXPECT_EQ(stats.front().iterations, std::vector<int>{2});
  EXPECT_EQ(stats.front().collided, (std::vector<std::uint8_t>{0, 0})); // far above the sphere
  EXPECT_EQ(stats.back().collisions_skipped(), 0u);                     // draped on it
  EXPECT_EQ(plain_stats.front().collided, (std::vector<std::uint8_t>{1, 1}));
  std::uint64_t skipped = 0;
  for (const FrameStats& st : stats) {
    skipped += st.collisions_skipped();
  }
  EXPECT_GT(skipped, 80u);
  EXPECT_LT(skipped, 2u * frames);
}

INSTANTIATE_TEST_SUITE_P(Kernels, CullPaper, ::testing::Values("reference", "jacobi", "gauss-seidel", "colored-gs"),
                         [](const auto& p) {
                           std::string n = p.param;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(KernelSkip, CulledReferenceIsTheSameWithThreads) {
  Scene scene = load_scene("paper", kScenesDir);
  scene.n = 48;
  scene.iterations = 3;
  scene.cull_collision = true;
  std::vector<FrameStats> one, two;
  const State a = run(scene, "reference", 65, &one, 1);
  const State b = run(scene, "reference", 65, &two, 2);
  EXPECT_TRUE(same_bits(a, b));
  for (std::size_t f = 0; f < one.size(); ++f) {
    EXPECT_EQ(one[f].collided, two[f].collided) << "frame " << f + 1;
  }
}

// Textbook scenes: the drape (sphere), the ground (plane), the hanging cloth (pins, no collider).
TEST(KernelSkip, TextbookCullingIsBitIdentical) {
  for (const char* name : {"drape", "ground", "hanging"}) {
    Scene scene = load_scene(name, kScenesDir);
    scene.n = 16; // small and quick; 40 frames reach the collider in each
    Scene culled = scene;
    culled.cull_collision = true;
    for (const char* k : {"jacobi", "gauss-seidel", "colored-gs"}) {
      std::vector<FrameStats> stats;
      const State a = run(scene, k, 40);
      const State b = run(culled, k, 40, &stats);
      EXPECT_TRUE(same_bits(a, b)) << name << " " << k;
      std::uint64_t skipped = 0;
      for (const FrameStats& st : stats) {
        EXPECT_EQ(st.iterations.size(), static_cast<std::size_t>(scene.substeps));
        skipped += st.collisions_skipped();
      }
      EXPECT_GT(skipped, 0u) << name << " " << k << ": the fall before contact skips collisions";
    }
  }
}

TEST(KernelSkip, NoColliderMeansNoCollisionStage) {
  Scene scene = load_scene("paper", kScenesDir);
  scene.sphere.reset();
  scene.iterations = 4;
  for (const char* k : {"reference", "jacobi"}) {
    std::vector<FrameStats> stats;
    run(scene, k, 3, &stats);
    EXPECT_EQ(stats.back().collided, (std::vector<std::uint8_t>(4, 0))) << k;
  }
}

// An early exit: with a tolerance no iteration reaches, the result is the
// scene's bit for bit (the reference then runs iteration by iteration, the
// same arithmetic); with a loose one the solve stops early, and the change it
// leaves out is small.
TEST(KernelSkip, EarlyExitKeepsTheResultUntilItFires) {
  Scene scene = load_scene("paper", kScenesDir);
  scene.iterations = 24;
  Scene tight = scene;
  tight.tolerance = 1e-30f;
  std::vector<FrameStats> stats;
  EXPECT_TRUE(same_bits(run(scene, "reference", 5), run(tight, "reference", 5, &stats)));
  EXPECT_EQ(stats.back().iterations, std::vector<int>{24});

  Scene loose = scene;
  loose.tolerance = 1e-4f;
  stats.clear();
  const State a = run(scene, "reference", 5);
  const State b = run(loose, "reference", 5, &stats);
  ASSERT_EQ(stats.back().iterations.size(), 1u);
  EXPECT_LT(stats.back().iterations[0], 24);
  EXPECT_GE(stats.back().iterations[0], 1);
  EXPECT_EQ(stats.back().collided.size(), static_cast<std::size_t>(stats.back().iterations[0]));
  EXPECT_LT(distance(a, b).max, 24 * 5 * 1e-4);
}

TEST(KernelSkip, TextbookEarlyExitStopsEachSubstep) {
  Scene scene = load_scene("drape", kScenesDir);
  scene.iterations = 32;
  scene.tolerance = 1e-3f;
  std::vector<FrameStats> stats;
  run(scene, "gauss-seidel", 10, &stats);
  for (const FrameStats& st : stats) {
    ASSERT_EQ(st.iterations.size(), static_cast<std::size_t>(scene.substeps));
    for (int it : st.iterations) {
      EXPECT_LE(it, 32);
      EXPECT_GE(it, 1);
    }
  }
  EXPECT_LT(stats.back().iterations[0], 32); // a cloth in free fall converges at once
}

TEST(KernelSkip, ToleranceIsValidated) {
  Scene scene = load_scene("paper", kScenesDir);
  scene.tolerance = -1.0f;
  EXPECT_THROW(validate_scene(scene), SceneError);
  scene.tolerance = std::numeric_limits<float>::infinity();
  EXPECT_THROW(validate_scene(scene), SceneError);
  EXPECT_THROW(parse_scene(R"({"name": "x", "cull_collision": 3})", "x.json"), SceneError);
  const Scene parsed = parse_scene(R"({"name": "x", "cull_collision": true, "tolerance": 0.001})", "x.json");
  EXPECT_TRUE(parsed.cull_collision);
  EXPECT_FLOAT_EQ(parsed.tolerance, 0.001f);
  EXPECT_TRUE(parse_scene(scene_to_json(parsed), "round trip").cull_collision);
}

} // namespace
