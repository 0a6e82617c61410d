// The published design (paper) and the same with its collision loop indexed
// correctly (paper-fixed). Open for extension: a design that changes one part
// of the published one (its buffers, one loop) derives from PaperVariant and
// overrides that part (docs/new-variant.md).
#pragma once

#include "hls/variant.hpp"

#include <cstdint>
#include <vector>

namespace clothsoc::hls {

// process_cloth: copy in, update (II=1), validate_positions (a memcpy, then per
// iteration six relax loops at II=2 and the collision loop), copy out; three
// vertex arrays of six dual-port BRAM field arrays each.
class PaperVariant : public OnChipVariant {
public:
  explicit PaperVariant(const OperatorTable& ops);
  std::vector<BufferSpec> buffers(std::uint32_t max_n) const override;

protected:
  LoopSpec copy_in(std::uint32_t n) const override;
  LoopSpec update(std::uint32_t n) const override;
  std::vector<LoopSpec> validate_prologue(std::uint32_t n) const override;
  // The six relax loops, then the collision loop.
  std::vector<LoopSpec> iteration(std::uint32_t n) const override;
  // The spec's estimate of the FSM and call overhead per validation iteration.
  std::uint64_t iteration_overhead() const override { return 11; }
  LoopSpec copy_out(std::uint32_t n) const override;
  LoopSpec culling_test(std::uint32_t n) const override;

  // The parts of an iteration: relax loop `family` (0..5, library::relax_trips'
  // order) and the collision loop, as the published source writes them.
  virtual LoopSpec relax_loop(std::uint32_t n, unsigned family) const;
  virtual LoopSpec collision_loop(std::uint32_t n) const;
};

// The published design with the collision loop indexing the vertex it projects
// (the published loop indexes with the validation counter): no recurrence, II=1.
class PaperFixedVariant : public PaperVariant {
public:
  using PaperVariant::PaperVariant;

protected:
  LoopSpec collision_loop(std::uint32_t n) const override;
};

} // namespace clothsoc::hls
