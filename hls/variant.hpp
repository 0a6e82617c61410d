// The variant framework: a design declares its loops (timing.hpp) and its
// buffers, and from them this derives its phases' cycles and its resources.
//
// Two frame shapes, two bases:
// - OnChipVariant: copy in, update, validate (a prologue, then per iteration its
//   loops and a fixed overhead), copy out; the framework composes the frame
//   (culling, early exit, sleeping) from the declared loops and their roles.
// - TimedVariant directly, for a design whose frame has another shape: it
//   declares plan() itself and says so with frame_shape() (streaming.cpp).
//
// Designs are made by name through the registry (registry.hpp); adding one is
// a file in hls/variants/ and a row of its table (docs/new-variant.md).
#pragma once

#include "hls/buffer_allocator.hpp"
#include "hls/device.hpp"
#include "hls/schedule.hpp"
#include "hls/timing.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace clothsoc::hls {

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
  // The registry's name ("multi-pe:4") and summary; set by make_variant.
  const std::string& name() const override { return name_; }
  const std::string& summary() const { return summary_; }
  void set_identity(std::string name, std::string summary);
  // The functional kernel whose order the variant implements (kernel::make_kernel).
  const std::string& functional_kernel() const { return functional_; }
  const OperatorTable& operators() const { return ops_; }
  const OperatorTable& operator_table() const override { return ops_; }

  using Schedule::compute_steps;
  using Schedule::plan;
  // The timed form of plan(): each loop's cycles from time_loop.
  std::vector<PhaseStep> compute_steps(std::uint32_t n, const FrameWork& work) const override;
  std::uint64_t copy_in_cycles(std::uint32_t n, bool sleep = false) const override;
  std::uint64_t copy_out_cycles(std::uint32_t n) const override;

  // The distinct timed loops of a frame (each once, whatever the iteration
  // count), for reports, docs and resources.
  virtual std::vector<LoopTiming> loop_timings(std::uint32_t n) const = 0;
  // With sleep: the design built with its sleeping hardware (sleep_buffers).
  Resources resources(std::uint32_t n, const Device& d = vu9p(), bool sleep = false) const;

protected:
  TimedVariant(std::string functional, OperatorTable ops);
  // DSP of hardware outside the declared loops' bodies (a streaming stage chain).
  virtual unsigned extra_dsp() const { return 0; }

  OperatorTable ops_;

private:
  std::string name_, summary_, functional_;
};

// A design that keeps the mesh on chip (frame_shape() OnChip).
class OnChipVariant : public TimedVariant {
public:
  using Schedule::plan;
  std::vector<PlannedStep> plan(std::uint32_t n, const FrameWork& work) const override;
  // The declared copy-in loop, with sleep also classifying each vertex.
  LoopSpec copy_in_loop(std::uint32_t n, bool sleep = false) const override;
  LoopSpec copy_out_loop(std::uint32_t n) const override { return copy_out(n); }
  std::vector<LoopTiming> loop_timings(std::uint32_t n) const override;
  // Sleeping. The paper's frame: the copy-in loop classifies, the update walks
  // the awake list. The textbook frame: each step's velocity loop classifies
  // (it reads p and p* already) and lists the awake vertices, the next step's
  // predict loop walks the list; the first step of a frame walks the list the
  // previous frame's last step left (the counts and the list stay on chip); on
  // the first frame after the arguments change the copy-in loop clears the
  // counts and lists every free vertex.
  bool can_sleep() const override { return true; }
  // The paper's frame: the previous frame's input positions (to see how far
  // each vertex moved), each vertex's count of slow frames (8 bits), and the
  // list of awake vertices. The textbook frame: the counts (of slow steps) and
  // the list, in the design's banks (one a processing element); the step's p
  // and p* are held already.
  std::vector<BufferSpec> sleep_buffers(std::uint32_t max_n) const override;
  // The textbook datapath's buffers: the design's textbook_buffers() and the
  // library's pin bitmap and multipliers (library::textbook_buffers).
  std::vector<BufferSpec> datapath_buffers(std::uint32_t max_n) const override;

protected:
  using TimedVariant::TimedVariant;

  // The structure a design declares. Each loop's role says what it is to the
  // framework: an Update, a Prologue, Relax/Seam/Collision in an iteration.
  virtual LoopSpec copy_in(std::uint32_t n) const = 0;
  virtual LoopSpec update(std::uint32_t n) const = 0;
  // With sleeping: the update loop's trips over the awake list (one vertex a
  // trip; a design that splits the update over PEs waits for its fullest one).
  virtual std::uint64_t awake_trips(std::uint32_t n, const FrameWork& work) const { return work.integrated(n, 0, n); }
  // validate_positions: loops before the iterations (e.g. the memcpy), and the loops of one iteration.
  virtual std::vector<LoopSpec> validate_prologue(std::uint32_t /*n*/) const { return {}; }
  virtual std::vector<LoopSpec> iteration(std::uint32_t n) const = 0;
  // The FSM and call overhead of one validation iteration.
  virtual std::uint64_t iteration_overhead() const = 0;
  virtual LoopSpec copy_out(std::uint32_t n) const = 0;
  // With culling: the test run before each LoopRole::Collision loop
  // (library::bounds_loop; by default over positions the trace does not name).
  virtual LoopSpec culling_test(std::uint32_t n) const;

  // The textbook frame (Datapath::textbook), copied in and out once: per step
  // the predict loop, per iteration the solve's loops in the design's order
  // then (with a collider) the collision loop and the iteration's overhead,
  // then the velocity loop. A design that carries it declares these (the
  // defaults are for a design that does not: datapath_refusal refuses it).
  virtual LoopSpec textbook_predict(std::uint32_t /*n*/) const { return {}; }
  virtual std::vector<LoopSpec> textbook_iteration(std::uint32_t /*n*/) const { return {}; }
  virtual LoopSpec textbook_collision(std::uint32_t /*n*/) const { return {}; }
  virtual LoopSpec textbook_culling_test(std::uint32_t /*n*/) const { return {}; }
  // With sleep the velocity loop also classifies each vertex
  // (library::textbook_classifying_velocity_loop), with the design's arrays
  // for what it then writes for the next step's skipped vertices.
  virtual LoopSpec textbook_velocity(std::uint32_t /*n*/, bool /*sleep*/) const { return {}; }
  // With sleep: where a vertex the predict loop skips must hold its step-start
  // position as its predicted one; the copy-in loop writes it there (the later
  // steps' velocity loops leave it so).
  virtual std::vector<ArrayUse> textbook_resting_positions() const { return {}; }
  // With sleep: step `step`'s predict loop trips over the awake list (a design
  // that splits the loop over PEs waits for its fullest strip's list).
  virtual std::uint64_t textbook_awake_trips(std::uint32_t n, const FrameWork& work, std::uint32_t step) const {
    return work.integrated_in_step(step, n, 0, n);
  }
  // Its buffers before the library's pin bitmap and multipliers, and the banks
  // those are split into (one a processing element).
  virtual std::vector<BufferSpec> textbook_buffers(std::uint32_t max_n) const { return buffers(max_n); }
  virtual unsigned textbook_banks() const { return 1; }

private:
  std::vector<PlannedStep> textbook_plan(std::uint32_t n, const FrameWork& work) const;
  bool has_collider() const { return datapath().sphere || datapath().plane; }
};

} // namespace clothsoc::hls
