// The published design (paper) and the same with its collision loop indexed
// correctly (paper-fixed). Open for extension: a design that changes one part
// of the published one (its buffers, one loop) derives from PaperVariant and
// overrides that part (docs/new-variant.md).
#pragma once

#include "hls/variant.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace clothsoc::hls {

// process_cloth: copy in, update (II=1), validate_positions (a memcpy, then per
// iteration six relax loops at II=2 and the collision loop), copy out; three
// vertex arrays of six dual-port BRAM field arrays each.
//
// The textbook datapath on this structure: Gauss-Seidel, the six relax loops
// projecting the predicted positions in place (validate_positions' P holds
// p*, process_cloth's copy the step's p and v); without the paper's DEPENDENCE
// pragma, since each constraint must see what the one before wrote: a pass
// whose consecutive constraints share a vertex d trips apart runs at
// II = ceil(projection latency / d). The iteration-start copy (the memcpy
// target) and P's velocities are not built.
class PaperVariant : public OnChipVariant {
public:
  explicit PaperVariant(const OperatorTable& ops);
  std::vector<BufferSpec> buffers(std::uint32_t max_n) const override;
  std::string datapath_refusal(const Datapath& d) const override;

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

  LoopSpec textbook_predict(std::uint32_t n) const override;
  std::vector<LoopSpec> textbook_iteration(std::uint32_t n) const override;
  LoopSpec textbook_collision(std::uint32_t n) const override { return collision_loop(n); }
  LoopSpec textbook_culling_test(std::uint32_t n) const override;
  LoopSpec textbook_velocity(std::uint32_t n, bool sleep) const override;
  // validate_positions' P: the predict loop writes p* there, so a vertex it
  // skips needs its p there (the velocity loop leaves p* = p in it).
  std::vector<ArrayUse> textbook_resting_positions() const override;
  std::vector<BufferSpec> textbook_buffers(std::uint32_t max_n) const override;

  // The parts of an iteration: relax loop `family` (0..5, library::relax_trips'
  // order) and the collision loop, as the published source writes them.
  virtual LoopSpec relax_loop(std::uint32_t n, unsigned family) const;
  virtual LoopSpec collision_loop(std::uint32_t n) const;

private:
  // library::relax_dependence_distances per mesh size, computed once.
  const std::vector<std::uint64_t>& dependence_distances(std::uint32_t n) const;
  mutable std::map<std::uint32_t, std::vector<std::uint64_t>> distances_;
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
