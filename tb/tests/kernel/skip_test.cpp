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

#include "tb/testing/helpers.hpp"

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

using clothsoc::testing::same_bits;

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

namespace {

// Sleeping (Scene::sleep_speed): integrations skipped for vertices that have
// stayed slow. It changes the result wherever a resting vertex would still
// have moved a little, so its tests bound the change instead of asking for the
// same bits, except where nothing could sleep.

std::uint64_t slept(const std::vector<FrameStats>& stats) {
  std::uint64_t k = 0;
  for (const FrameStats& st : stats) {
    k += st.slept;
  }
  return k;
}

// Under gravity a vertex released from rest never stays slow long enough to
// sleep at the largest sleep_speed the scene allows: the free fall is the
// unskipped one bit for bit, on every kernel and on both models.
TEST(KernelSleep, NothingFallsAsleepInMidAir) {
  for (const char* name : {"freefall", "paper"}) {
    Scene scene = load_scene(name, kScenesDir);
    scene.iterations = std::min(scene.iterations, 4);
    Scene sleepy = scene;
    sleepy.sleep_speed = 1.0f; // any: replaced by the limit
    sleepy.sleep_speed = sleep_speed_limit(sleepy);
    validate_scene(sleepy);
    // The paper's cloth reaches its sphere at frame 57: fall for 50 frames.
    const int frames = 50;
    for (const std::string k : {"reference", "jacobi", "gauss-seidel", "colored-gs"}) {
      std::vector<FrameStats> stats;
      EXPECT_TRUE(same_bits(run(scene, k, frames), run(sleepy, k, frames, &stats))) << name << " " << k;
      EXPECT_EQ(slept(stats), 0u) << name << " " << k;
      ASSERT_EQ(stats.back().integrated_rows.size(), static_cast<std::size_t>(scene.n));
      EXPECT_EQ(stats.back().integrated_rows[3], static_cast<std::uint32_t>(scene.n * scene.substeps));
    }
  }
}

// Above the limit a falling vertex could freeze in mid-air: refused, naming the field.
TEST(KernelSleep, SleepSpeedAboveTheLimitIsRefused) {
  Scene scene = load_scene("drape", kScenesDir);
  scene.sleep_speed = 1.01f * sleep_speed_limit(scene);
  try {
    validate_scene(scene);
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("sleep_speed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mid-air"), std::string::npos) << e.what();
  }
  // (K - 1) g h / 2 for the paper: 9 x 1 x 0.025 / 2.
  EXPECT_FLOAT_EQ(sleep_speed_limit(load_scene("paper", kScenesDir)), 0.1125f);
  Scene weightless = scene;
  weightless.gravity = {0.0f, 0.0f, 0.0f};
  EXPECT_EQ(sleep_speed_limit(weightless), std::numeric_limits<float>::max());
  for (float bad : {-1.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    scene.sleep_speed = bad;
    EXPECT_THROW(validate_scene(scene), SceneError) << bad;
  }
  scene.sleep_speed = 0.01f;
  for (int bad : {0, kMaxSleepSteps + 1}) {
    scene.sleep_steps = bad;
    EXPECT_THROW(validate_scene(scene), SceneError) << bad;
  }
  const Scene parsed = parse_scene(R"({"name": "x", "sleep_speed": 0.01, "sleep_steps": 20})", "x.json");
  EXPECT_FLOAT_EQ(parsed.sleep_speed, 0.01f);
  EXPECT_EQ(parsed.sleep_steps, 20);
  const Scene again = parse_scene(scene_to_json(parsed), "round trip");
  EXPECT_EQ(again.sleep_steps, 20);
  EXPECT_FLOAT_EQ(again.sleep_speed, 0.01f);
}

// A weightless cloth at rest: every vertex falls asleep after sleep_steps
// steps, and what it then misses is the creep its rounding would have given
// it: at most sleep_speed x h per step each.
TEST(KernelSleep, ARestingClothSleepsAndStaysWithinItsBound) {
  Scene scene = load_scene("drape", kScenesDir);
  scene.gravity = {0.0f, 0.0f, 0.0f};
  scene.sphere.reset();
  const int frames = 20;
  Scene sleepy = scene;
  sleepy.sleep_speed = 0.05f;
  const double h = double{scene.dt} / scene.substeps;
  for (const std::string k : {"reference", "jacobi", "gauss-seidel", "colored-gs"}) {
    std::vector<FrameStats> stats;
    const State a = run(scene, k, frames);
    const State b = run(sleepy, k, frames, &stats);
    const std::uint64_t steps = static_cast<std::uint64_t>(frames) * static_cast<std::uint64_t>(scene.substeps);
    const std::uint64_t vertices = static_cast<std::uint64_t>(scene.n) * static_cast<std::uint64_t>(scene.n);
    // Awake for the first sleep_steps steps, asleep for every later one.
    EXPECT_EQ(slept(stats), (steps - static_cast<std::uint64_t>(sleepy.sleep_steps)) * vertices) << k;
    EXPECT_LE(distance(a, b).max, static_cast<double>(steps) * sleepy.sleep_speed * h) << k;
  }
}

// The draped cloth (32x32, 300 frames): most integrations sleep once the cloth
// rests, and the run's error statistics stay those of the unskipped run.
TEST(KernelSleep, TheDrapeSleepsWithinItsErrorBudget) {
  Scene scene = load_scene("drape", kScenesDir);
  Scene sleepy = scene;
  sleepy.sleep_speed = 0.05f;
  const auto stats_of = [&](const Scene& s, std::uint64_t* skipped) {
    State st = make_grid(s);
    auto k = make_kernel("colored-gs", s, st);
    RunMetrics run_metrics;
    *skipped = 0;
    for (int f = 0; f < s.frames; ++f) {
      k->frame(st);
      run_metrics.add(compute_metrics(s, st));
      *skipped += k->last_stats().slept;
    }
    return run_metrics;
  };
  std::uint64_t none = 0, skipped = 0;
  const RunMetrics a = stats_of(scene, &none);
  const RunMetrics b = stats_of(sleepy, &skipped);
  const double asked = static_cast<double>(scene.frames) * scene.substeps * scene.n * scene.n;
  EXPECT_EQ(none, 0u);
  EXPECT_GT(static_cast<double>(skipped) / asked, 0.5);
  EXPECT_NEAR(b.mean_stretch(), a.mean_stretch(), 0.1 * a.mean_stretch());
  EXPECT_NEAR(b.mean_max_stretch(), a.mean_max_stretch(), 0.1 * a.mean_max_stretch());
  EXPECT_LE(b.max_penetration(), 1e-6);
  EXPECT_EQ(b.non_finite_total(), 0u);
  std::printf("slept %.2f %% of integrations; mean stretch %.5f%% vs %.5f%%, time-averaged max %.4f%% vs %.4f%%\n",
              100.0 * static_cast<double>(skipped) / asked, 100 * b.mean_stretch(), 100 * a.mean_stretch(),
              100 * b.mean_max_stretch(), 100 * a.mean_max_stretch());
}

// A sleeping vertex that the solve moves wakes: a weightless cloth at rest
// falls asleep; a corner displaced between frames (the kernel keeps its
// counters) is pulled back and pulls its neighbours, and those moves wake them.
TEST(KernelSleep, AVertexTheSolveMovesWakes) {
  Scene scene = load_scene("drape", kScenesDir);
  scene.gravity = {0.0f, 0.0f, 0.0f};
  scene.sphere.reset();
  scene.sleep_speed = 0.05f;
  for (const std::string k : {"reference", "jacobi", "gauss-seidel", "colored-gs"}) {
    State s = make_grid(scene);
    auto kernel = make_kernel(k, scene, s);
    for (int f = 0; f < 3; ++f) {
      kernel->frame(s);
    }
    const auto awake_in_row0 = [&] { return kernel->last_stats().integrated_rows.at(0); };
    ASSERT_EQ(awake_in_row0(), 0u) << k; // all asleep
    s.z[0] += 0.05f;
    kernel->frame(s); // the corner is asleep when the frame starts: moved by the solve only
    EXPECT_GT(awake_in_row0(), 0u) << k;
    const float corner = s.z[0];
    kernel->frame(s);
    EXPECT_GT(awake_in_row0(), 0u) << k;
    EXPECT_NE(s.z[0], corner) << k; // still moving
  }
}

} // namespace
