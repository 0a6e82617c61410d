// The paper's cloth algorithm (shared/spec/reference-algorithm.md), bit for bit.
//
// Two implementations of one frame (update_positions, then validate_positions):
// - reference_frame_scalar: the spec's loops transcribed one to one; the yardstick.
// - ReferenceKernel::frame: the same arithmetic, fused and vectorised. Because
//   the constraints of one iteration all read the iteration-start state (Jacobi),
//   each vertex's sum can be formed on its own, as long as it receives its
//   corrections in the spec's order: B[v] = P[v] + ... - ..., pass by pass. So
//   the six passes and the collision are fused into one sweep over rows, each
//   correction computed once into a small ring of rows, and rows are split over
//   threads; every vertex still sees the same operations in the same order, so
//   the result is bit-identical to the scalar one for any thread count.
#pragma once

#include "kernel/state.hpp"
#include "kernel/topology.hpp"

#include <cstdint>
#include <vector>

namespace clothsoc::kernel {

struct ReferenceParams {
  float dt = 0.025f;   // DT
  int iterations = 96; // ITERS
  float bias = 0.17f;  // BIAS
  RestLengths rest{};  // C2, 2*C2, CD
  bool collide = true; // the unit-sphere collision stage (always on in the paper)
  // Skip the collision of vertex rows that all lie outside the sphere, and
  // report per iteration whether any vertex needed it (kernel/skip.hpp).
  bool cull = false;
};

// The spec's loops, transcribed: slow, obviously right.
void reference_frame_scalar(State& s, const ReferenceParams& p);

class ReferenceKernel {
public:
  // threads >= 1; results do not depend on it.
  explicit ReferenceKernel(int threads = 1);

  void frame(State& s, const ReferenceParams& p);
  int threads() const { return threads_; }
  // Per iteration of the last frame: 1 if its collision stage had a vertex to
  // project (always 1 without p.cull when p.collide; 0 without p.collide).
  const std::vector<std::uint8_t>& collided() const { return collided_; }

private:
  int threads_;
  Array bx_, by_, bz_;       // the second buffer B
  std::vector<float> rings_; // per thread: correction rows, see reference.cpp
  std::vector<std::uint8_t> collided_;
  std::vector<std::uint8_t> hits_; // per thread and iteration
};

} // namespace clothsoc::kernel
