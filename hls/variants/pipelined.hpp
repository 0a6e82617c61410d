// One processing element at II=1 over the constraints in graph-coloured order
// (pipelined), the base of the designs that run several such elements (multi-pe).
#pragma once

#include "hls/variant.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace clothsoc::hls {

// Each coordinate array is split into five simple-dual-port banks by
// (r + 2c) mod 5, which puts the two vertices of every constraint of all six
// families in different banks (offsets 1, 2, 2, 4, 3, 1, none 0 mod 5): a
// constraint reads one word from each of two banks' read ports and, IL cycles
// later, writes one to each of two write ports. Constraints of one colour share
// no vertex, so there is no hazard inside a colour; between colours the
// pipeline drains (twelve fills per iteration). The collision is fused into the
// relax pipeline.
//
// The textbook datapath: coloured Gauss-Seidel, the same colour loops
// projecting the predicted positions in place (x/y/z's banks hold p*; the
// step's p waits in prev.x/y/z for the velocity loop), the colliders in a loop
// of their own after each iteration, as the kernel applies them.
class PipelinedVariant : public OnChipVariant {
public:
  explicit PipelinedVariant(const OperatorTable& ops);
  std::vector<BufferSpec> buffers(std::uint32_t max_n) const override;
  std::string datapath_refusal(const Datapath& d) const override;

protected:
  LoopSpec copy_in(std::uint32_t n) const override;
  LoopSpec update(std::uint32_t n) const override;
  // One loop per colour.
  std::vector<LoopSpec> iteration(std::uint32_t n) const override;
  std::uint64_t iteration_overhead() const override { return 11; }
  LoopSpec copy_out(std::uint32_t n) const override;

  LoopSpec textbook_predict(std::uint32_t n) const override;
  std::vector<LoopSpec> textbook_iteration(std::uint32_t n) const override { return iteration(n); }
  LoopSpec textbook_collision(std::uint32_t n) const override;
  LoopSpec textbook_culling_test(std::uint32_t n) const override;
  // With sleep it also writes p* into prev.x/y/z: the next step's p for a
  // vertex the predict loop skips (the predict writes it for the others).
  LoopSpec textbook_velocity(std::uint32_t n, bool sleep) const override;
  // prev.x/y/z: x/y/z keep p as p* for a skipped vertex, prev must hold p.
  std::vector<ArrayUse> textbook_resting_positions() const override;
  std::vector<BufferSpec> textbook_buffers(std::uint32_t max_n) const override;
  unsigned textbook_banks() const override { return elements(); }
  // The processing elements a loop over the vertices is split between (each its strip).
  virtual unsigned elements() const { return 1; }

  // The relax pipeline of one processing element (trip count and name left to
  // the caller), for the datapath the design is built with.
  LoopSpec relax_loop() const;
  // The constraints per colour of the kernel's colouring (the order the
  // functional colored-gs kernel projects in), computed once per mesh size.
  const std::vector<std::uint64_t>& color_sizes(std::uint32_t n) const;

private:
  mutable std::map<std::uint32_t, std::vector<std::uint64_t>> colors_;
};

} // namespace clothsoc::hls
