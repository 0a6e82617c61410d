// The cloth's state: an N x N grid of vertices, row-major (index r*N + c),
// stored as structure of arrays so the kernels vectorise over vertices.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace clothsoc::kernel {

using Array = Eigen::ArrayXf;

struct State {
  int n = 0; // vertices per side
  Array x, y, z;
  Array vx, vy, vz;

  std::size_t size() const { return static_cast<std::size_t>(x.size()); }
  void resize(int side);
  bool operator==(const State& o) const; // bitwise on every component
};

// The 24-byte vertex the accelerator reads from and writes to memory, as the
// paper's HLS source declares it.
struct PackedVertex {
  float position[3];
  float velocity[3];
};
static_assert(sizeof(PackedVertex) == 24, "the accelerator's vertex image is 24 bytes");

std::vector<PackedVertex> pack(const State& s);
// Inverse of pack(); count must be n*n.
State unpack(int n, const PackedVertex* v, std::size_t count);
// The same into storage the caller keeps (no allocation once it has the size):
// out holds s.size() vertices; s is resized to n x n.
void pack_into(const State& s, PackedVertex* out);
void unpack_into(State& s, int n, const PackedVertex* v, std::size_t count);

} // namespace clothsoc::kernel
