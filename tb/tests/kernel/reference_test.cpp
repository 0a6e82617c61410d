// The paper's algorithm, bit for bit: the initial grid and rest lengths against
// the spec's hex values, a free fall against the closed form, the first frame
// of one vertex computed by hand, and the fused kernel against the spec's loops
// for every size, iteration count and thread count.
#include "kernel/grid.hpp"
#include "kernel/reference.hpp"
#include "kernel/rsqrt.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

namespace {

using namespace clothsoc::kernel;

Scene paper_scene(int n) {
  Scene s;
  s.n = n;
  return s; // the defaults are the paper's constants
}

ReferenceParams paper_params(const State& initial, int iterations) {
  ReferenceParams p;
  p.iterations = iterations;
  p.rest = rest_lengths(initial);
  return p;
}

std::uint32_t bits(float f) {
  return std::bit_cast<std::uint32_t>(f);
}

TEST(KernelReference, ConstantsAreTheSpecsFloats) {
  EXPECT_EQ(0.025f, 0x1.99999ap-6f);
  EXPECT_EQ(0.17f, 0x1.5c28f6p-3f);
}

TEST(KernelReference, InitialGridAndRestLengthsMatchTheSpec) {
  const State s = make_grid(paper_scene(32));
  ASSERT_EQ(s.size(), 1024u);
  // Row sets x, column sets y; the middle coordinates are slightly asymmetric.
  EXPECT_EQ(s.x[15 * 32], -0.0645161867f);
  EXPECT_EQ(s.x[16 * 32], 0.0645160675f);
  EXPECT_EQ(s.y[15], -0.0645161867f);
  EXPECT_EQ(s.y[16], 0.0645160675f);
  EXPECT_EQ(s.x[0], -2.0f);
  EXPECT_EQ(s.y[31], 2.0f);
  EXPECT_EQ(s.z[500], 2.0f);
  EXPECT_EQ(s.vz[500], 0.0f);
  const RestLengths rl = rest_lengths(s);
  EXPECT_EQ(bits(rl.edge), bits(0x1.08421p-3f));
  EXPECT_EQ(bits(rl.diagonal), bits(0x1.75b7a2p-3f));
  EXPECT_EQ(rl.bend, 2.0f * rl.edge);
  EXPECT_EQ(constraint_count(32), 5826u);
}

TEST(KernelReference, QuakeRsqrtIsTheSpecsBitTrick) {
  // rsqrt(1): i = 0x5f3759df - (0x3f800000 >> 1) = 0x1f3759df... evaluated by hand.
  const float y0 = std::bit_cast<float>(0x5f3759df - (0x3f800000 >> 1));
  EXPECT_EQ(rsqrt_quake(1.0f, 0), y0);
  EXPECT_EQ(rsqrt_quake(1.0f), y0 * (1.5f - ((0.5f * y0) * y0)));
  // One Newton step is always low, by at most 0.175 %.
  for (float v : {1e-6f, 0.01f, 0.5f, 1.0f, 2.0f, 3.7f, 1e6f}) {
    const double exact = 1.0 / std::sqrt(double(v));
    EXPECT_LE(rsqrt_quake(v), exact);
    EXPECT_GT(rsqrt_quake(v), exact * (1.0 - 0.00176));
  }
  EXPECT_TRUE(std::isfinite(rsqrt_quake(0.0f))); // about 2e19: the coincident pair stays finite
}

// Before contact the cloth falls freely: the constraints lie in the z-plane, so
// z and vz follow the update rule's recurrence exactly, and the closed form
// z = 2 - DT^2 k (k + 1) / 2 closely.
TEST(KernelReference, FreeFallFollowsTheClosedForm) {
  State s = make_grid(paper_scene(16));
  const ReferenceParams p = paper_params(s, 4);
  ReferenceKernel kernel;
  float vz = 0.0f;
  float z = 2.0f;
  for (int k = 1; k <= 20; ++k) {
    kernel.frame(s, p);
    vz = vz - p.dt;
    z = z + p.dt * vz;
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(s.size()); ++i) {
      ASSERT_EQ(bits(s.vz[i]), bits(vz)) << "frame " << k << " vertex " << i;
      ASSERT_EQ(bits(s.z[i]), bits(z)) << "frame " << k << " vertex " << i;
      ASSERT_EQ(s.vx[i], 0.0f);
      ASSERT_EQ(s.vy[i], 0.0f);
    }
    const double closed = 2.0 - double(p.dt) * double(p.dt) * k * (k + 1) / 2.0;
    EXPECT_NEAR(z, closed, 1e-5);
  }
}

// The corner vertex (0,0) after one frame of one iteration, written out: it is
// vertex a of passes 1 to 5 and of no pass-6 constraint, and vertex b of none.
TEST(KernelReference, FirstFrameOfTheCornerByHand) {
  const int n = 32;
  State s = make_grid(paper_scene(n));
  const ReferenceParams p = paper_params(s, 1);
  const float dt = 0.025f;
  const float bias = 0.17f;
  const float c2 = rest_lengths(s).edge;
  const float cd = rest_lengths(s).diagonal;
  // After update_positions every vertex sits at z = 2 - DT*DT; x and y are unchanged.
  const auto X = [&](int r) { return (float(r) * 4.0f) / float(n - 1) - 2.0f; };
  const auto Y = [&](int c) { return (float(c) * 4.0f) / float(n - 1) - 2.0f; };
  const auto corr = [&](float dx, float dy, float len, float& tx, float& ty) {
    const float inv = rsqrt_quake((dx * dx + dy * dy) + 0.0f * 0.0f);
    const float f = (1.0f - len * inv) * bias;
    tx = dx * f;
    ty = dy * f;
  };
  float x = X(0);
  float y = Y(0);
  float tx;
  float ty;
  corr(X(0) - X(1), Y(0) - Y(0), c2, tx, ty); // pass 1: (0,0)-(1,0)
  x = x - tx;
  y = y - ty;
  corr(X(0) - X(0), Y(0) - Y(1), c2, tx, ty); // pass 2: (0,0)-(0,1)
  x = x - tx;
  y = y - ty;
  corr(X(0) - X(2), Y(0) - Y(0), 2.0f * c2, tx, ty); // pass 3: (0,0)-(2,0)
  x = x - tx;
  y = y - ty;
  corr(X(0) - X(0), Y(0) - Y(2), 2.0f * c2, tx, ty); // pass 4: (0,0)-(0,2)
  x = x - tx;
  y = y - ty;
  corr(X(0) - X(1), Y(0) - Y(1), cd, tx, ty); // pass 5: (0,0)-(1,1)
  x = x - tx;
  y = y - ty;
  State scalar = s;
  reference_frame_scalar(scalar, p);
  ReferenceKernel().frame(s, p);
  EXPECT_EQ(bits(s.x[0]), bits(x));
  EXPECT_EQ(bits(s.y[0]), bits(y));
  EXPECT_EQ(bits(s.z[0]), bits(2.0f + dt * (0.0f - dt)));
  EXPECT_EQ(bits(scalar.x[0]), bits(x));
  EXPECT_EQ(bits(scalar.y[0]), bits(y));
  // The rsqrt is low, so every constraint pulls a little: the corner moves inwards.
  EXPECT_GT(x, -2.0f);
  EXPECT_GT(y, -2.0f);
}

// A scrambled state: positions inside and outside the sphere, random velocities,
// so both sides of every branch (gravity, collision) are taken.
State scrambled(int n, unsigned seed) {
  State s = make_grid(paper_scene(n));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-1.6f, 1.6f);
  std::uniform_real_distribution<float> vel(-0.5f, 0.5f);
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(s.size()); ++i) {
    s.x[i] = s.x[i] * 0.5f + pos(rng) * 0.3f;
    s.y[i] = s.y[i] * 0.5f + pos(rng) * 0.3f;
    s.z[i] = pos(rng);
    s.vx[i] = vel(rng);
    s.vy[i] = vel(rng);
    s.vz[i] = vel(rng);
  }
  return s;
}

class FusedVsScalar : public ::testing::TestWithParam<int> {};

TEST_P(FusedVsScalar, BitIdenticalForEveryIterationAndThreadCount) {
  const int n = GetParam();
  for (int iterations : {0, 1, 2, 5}) {
    for (unsigned seed : {1u, 2u}) {
      const State start = seed == 1 ? make_grid(paper_scene(n)) : scrambled(n, seed);
      const ReferenceParams p = paper_params(make_grid(paper_scene(n)), iterations);
      State expected = start;
      for (int f = 0; f < 3; ++f) {
        reference_frame_scalar(expected, p);
      }
      for (int threads : {1, 2, 3, 7}) {
        State got = start;
        ReferenceKernel kernel(threads);
        for (int f = 0; f < 3; ++f) {
          kernel.frame(got, p);
        }
        ASSERT_TRUE(got == expected) << "n " << n << " iterations " << iterations << " seed " << seed << " threads "
                                     << threads;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, FusedVsScalar, ::testing::Values(2, 3, 4, 5, 6, 7, 8, 17, 32, 33, 130));

// The standard scene through first contact (frame 57) and the drape: the fused,
// threaded kernel stays on the scalar one's exact trajectory.
TEST(KernelReference, PaperSceneThroughContactMatchesTheScalarLoops) {
  State a = make_grid(paper_scene(32));
  State b = a;
  const ReferenceParams p = paper_params(a, 96);
  ReferenceKernel kernel(2);
  for (int f = 0; f < 80; ++f) {
    reference_frame_scalar(a, p);
    kernel.frame(b, p);
    ASSERT_TRUE(a == b) << "frame " << f + 1;
  }
  // By frame 80 the cloth touches the sphere.
  float lowest = 10.0f;
  for (Eigen::Index i = 0; i < b.z.size(); ++i) {
    lowest = std::min(lowest, std::sqrt(b.x[i] * b.x[i] + b.y[i] * b.y[i] + b.z[i] * b.z[i]));
  }
  EXPECT_LT(lowest, 1.01f);
}

TEST(KernelReference, RefusesBadArguments) {
  EXPECT_THROW(ReferenceKernel(0), std::invalid_argument);
  State tiny;
  tiny.resize(1);
  ReferenceKernel k;
  EXPECT_THROW(k.frame(tiny, ReferenceParams{}), std::invalid_argument);
}

} // namespace
