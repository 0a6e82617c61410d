// What the tests repeat: bit-for-bit equality of floats and cloth states, a
// whole file as a string (dumps, documents), a scratch path, and a buffer spec.
// No SystemC: the kernel and estimator tests include it too.
#pragma once

#include "hls/memory.hpp"
#include "kernel/state.hpp"

#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

namespace clothsoc::testing {

inline bool same_bits(float a, float b) {
  return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}

inline bool same_bits(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  return same_bits(a[0], b[0]) && same_bits(a[1], b[1]) && same_bits(a[2], b[2]);
}

// Every position and velocity, bit for bit (NaNs with the same bits are equal).
inline bool same_bits(const kernel::State& a, const kernel::State& b) {
  const auto eq = [](const kernel::Array& x, const kernel::Array& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), sizeof(float) * x.size()) == 0;
  };
  return eq(a.x, b.x) && eq(a.y, b.y) && eq(a.z, b.z) && eq(a.vx, b.vx) && eq(a.vy, b.vy) && eq(a.vz, b.vz);
}

// The file's bytes; empty when it cannot be read.
inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// A path in GoogleTest's scratch folder, unique to this process: PREFIX_NAME_PID.csv.
inline std::string temp_path(const std::string& prefix, const std::string& name) {
  return ::testing::TempDir() + prefix + "_" + name + "_" + std::to_string(::getpid()) + ".csv";
}

// A buffer named "buf" of depth x width bits in `partitions` cyclic banks.
inline hls::BufferSpec buffer_spec(std::uint64_t depth, unsigned width, unsigned partitions = 1,
                                   hls::MemoryKind kind = hls::MemoryKind::Bram, bool one_read_one_write = false) {
  hls::BufferSpec s;
  s.name = "buf";
  s.depth = depth;
  s.width_bits = width;
  s.partitions = partitions;
  s.kind = kind;
  s.one_read_one_write = one_read_one_write;
  return s;
}

} // namespace clothsoc::testing
