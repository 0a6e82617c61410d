// The state's structure-of-arrays layout and its 24-byte memory image.
#include "kernel/state.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace {

using clothsoc::kernel::PackedVertex;
using clothsoc::kernel::State;

TEST(KernelState, PackUnpackRoundTripsBitForBit) {
  State s;
  s.resize(3);
  for (int i = 0; i < 9; ++i) {
    s.x[i] = 0.1f * float(i);
    s.y[i] = -0.0f;
    s.z[i] = 2.0f + float(i);
    s.vx[i] = 1e-30f;
    s.vy[i] = float(i);
    s.vz[i] = -3.5f;
  }
  const auto image = clothsoc::kernel::pack(s);
  ASSERT_EQ(image.size(), 9u);
  EXPECT_EQ(image[4].position[2], 6.0f);
  EXPECT_EQ(image[4].velocity[1], 4.0f);
  // The image is the paper's struct: position[3] then velocity[3], 24 bytes a vertex.
  float raw[6];
  std::memcpy(raw, &image[4], sizeof raw);
  EXPECT_EQ(raw[0], s.x[4]);
  EXPECT_EQ(raw[5], s.vz[4]);
  const State back = clothsoc::kernel::unpack(3, image.data(), image.size());
  EXPECT_TRUE(back == s);
}

TEST(KernelState, UnpackRefusesWrongCount) {
  const std::vector<PackedVertex> image(8);
  EXPECT_THROW(clothsoc::kernel::unpack(3, image.data(), image.size()), std::invalid_argument);
}

} // namespace
