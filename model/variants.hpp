// The accelerator's kernel variants: each declares its loops (timing.hpp) and
// its buffers, and from them the framework derives its phases' cycles and its
// resources. Selected by name (clothsim --variant, --list-variants).
#pragma once

#include "model/buffer_allocator.hpp"
#include "model/device.hpp"
#include "model/schedule.hpp"
#include "model/timing.hpp"

#include <memory>
#include <string>
#include <vector>

namespace clothsoc::model {

struct Resources {
  unsigned dsp = 0;
  unsigned lut = 0; // rough: operators only
  unsigned ff = 0;
  Allocation memory; // BRAM_18K and URAM, with the fit against the device
  bool fits(const Device& d) const;
  std::string shortfall(const Device& d) const; // empty when it fits
};

class TimedVariant : public Schedule {
public:
  const std::string& name() const override { return name_; }
  const std::string& summary() const { return summary_; }
  // The functional kernel whose order the variant implements (kernel::make_kernel).
  const std::string& functional_kernel() const { return functional_; }
  const OperatorTable& operators() const { return ops_; }

  using Schedule::compute_steps;
  using Schedule::plan;
  std::vector<PhaseStep> compute_steps(std::uint32_t n, const FrameWork& work) const override;
  std::vector<PlannedStep> plan(std::uint32_t n, const FrameWork& work) const override;
  LoopSpec copy_in_loop(std::uint32_t n, bool sleep = false) const override;
  LoopSpec copy_out_loop(std::uint32_t n) const override { return copy_out(n); }
  const OperatorTable& operator_table() const override { return ops_; }
  std::uint64_t copy_in_cycles(std::uint32_t n, bool sleep = false) const override;
  // Sleeping: every design with a copy-in loop (not the streaming ones, whose
  // update is a stage of the pass's pipeline: skipping it would save nothing).
  bool can_sleep() const override { return !streams(); }
  // The previous frame's input positions (to see how far each vertex moved),
  // each vertex's count of slow frames (8 bits), and the list of awake vertices.
  std::vector<BufferSpec> sleep_buffers(std::uint32_t max_n) const override;
  std::uint64_t copy_out_cycles(std::uint32_t n) const override;

  // The timed loops of a frame (copy in, update, validate's loops, copy out) for
  // reports and docs; `iterations` only scales nothing here (loops per iteration).
  std::vector<LoopTiming> loop_timings(std::uint32_t n) const;
  // With sleep: the design built with its sleeping hardware (sleep_buffers).
  Resources resources(std::uint32_t n, const Device& d = vu9p(), bool sleep = false) const;
  // With culling: the loop that tests the cloth against the collider before an
  // iteration's collision loop (one vertex a cycle: any |p|^2 < 1), for the
  // designs whose collision is a loop of its own.
  LoopSpec bounds_loop(std::uint32_t n) const;

protected:
  TimedVariant(std::string name, std::string summary, std::string functional, OperatorTable ops);

  // The structure a variant declares.
  virtual LoopSpec copy_in(std::uint32_t n) const = 0;
  virtual LoopSpec update(std::uint32_t n) const = 0;
  // With sleeping: the update loop's trips over the awake list (one vertex a
  // trip; a design that splits the update over PEs waits for its fullest one).
  virtual std::uint64_t awake_trips(std::uint32_t n, const FrameWork& work) const { return work.integrated(n, 0, n); }
  // validate_positions: steps before the iterations (e.g. the memcpy), and the loops of one iteration.
  virtual std::vector<LoopSpec> validate_prologue(std::uint32_t n) const = 0;
  virtual std::vector<LoopSpec> iteration(std::uint32_t n) const = 0;
  virtual std::uint64_t iteration_overhead() const = 0;
  virtual LoopSpec copy_out(std::uint32_t n) const = 0;
  // DSP of hardware outside the declared loops' bodies (a streaming stage chain).
  virtual unsigned extra_dsp() const { return 0; }

  std::string name_, summary_, functional_;
  OperatorTable ops_;
};

struct VariantInfo {
  std::string name;
  std::string summary;
};

const std::vector<VariantInfo>& variant_list();
// Throws std::invalid_argument for an unknown name, listing the known ones.
std::unique_ptr<TimedVariant> make_variant(const std::string& name,
                                           const OperatorTable& ops = OperatorTable::vitis_ultrascale_plus());

} // namespace clothsoc::model
