// How a kernel variant's frame turns into cycles: the phases of the control
// state machine and the cycles of each, derived from loop structure.
//
// This is the simple schedule the SoC model starts with: every loop a Vitis
// pipeline whose cycles follow the tool's rule (pipelined_loop_cycles), with the
// published design's loop structure in outline (update at II=1, a copy at II=2
// per iteration, six relax loops at II=2, a collision loop at II=1). The
// cycle-model work replaces it with per-variant structures; the accelerator only
// sees the interface.
#pragma once

#include "model/onchip_memory.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace clothsoc::model {

// A pipelined loop of trip count tc, initiation interval ii and iteration
// latency il takes ii*(tc-1) + max(il-1, 1) cycles; an outlined *_Pipeline_*
// instance adds 2 (UG1399's rule, as in the spec's example: tc 1024, il 7,
// ii 1 gives 1029 cycles in a 1031-cycle instance). tc = 0 costs nothing.
std::uint64_t pipelined_loop_cycles(std::uint64_t tc, std::uint64_t ii, std::uint64_t il);
std::uint64_t pipeline_instance_cycles(std::uint64_t tc, std::uint64_t ii, std::uint64_t il);

// The state machine's phases (the codes are what the VCD trace shows).
enum class Phase : int { Idle = 0, Load = 1, Update = 2, Validate = 3, Collision = 4, Store = 5, Done = 6 };
const char* phase_name(Phase p);

struct PhaseStep {
  Phase phase;
  std::string name;     // e.g. "update", "validate.relax"
  std::uint64_t cycles; // compute cycles of this step (DMA phases are timed by the bus)
  int iteration = -1;   // validation iteration, or -1
};

class Schedule {
public:
  virtual ~Schedule() = default;
  virtual const std::string& name() const = 0;
  // The compute steps of one frame for an n x n mesh and the given iterations,
  // in execution order (between the load and the store DMA).
  virtual std::vector<PhaseStep> compute_steps(std::uint32_t n, std::uint32_t iterations) const = 0;
  // The on-chip buffers the design needs for meshes up to max_n x max_n.
  virtual std::vector<BufferSpec> buffers(std::uint32_t max_n) const = 0;
};

std::unique_ptr<Schedule> make_simple_schedule();

} // namespace clothsoc::model
