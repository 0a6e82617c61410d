// How a kernel variant's frame turns into cycles: the phases of the control
// state machine and the cycles of each, derived from loop structure.
//
// The kernel variants (variant.hpp) implement it from their loop structure;
// the accelerator only sees this interface.
#pragma once

#include "hls/datapath.hpp"
#include "hls/memory.hpp"
#include "hls/timing.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace clothsoc::hls {

// The state machine's phases (the codes are what the VCD trace shows; new ones
// are appended so that a trace's codes keep their meaning). Predict and
// Velocity are the textbook frame's loops around each step's solve.
enum class Phase : int {
  Idle = 0,
  Load = 1,
  Update = 2,
  Validate = 3,
  Collision = 4,
  Store = 5,
  Done = 6,
  Predict = 7,
  Velocity = 8,
};
const char* phase_name(Phase p);

struct PhaseStep {
  Phase phase;
  std::string name;     // e.g. "update", "validate.relax"
  std::uint64_t cycles; // compute cycles of this step (DMA phases are timed by the bus)
  int iteration = -1;   // validation iteration, or -1
  // The ports of each on-chip buffer the step keeps busy on average (for traces).
  std::vector<std::pair<std::string, double>> ports_busy = {};
};

// One step of a frame's compute, with the structure behind its cycles: a
// pipelined loop (stepped cycle by cycle in the cycle-accurate mode), or a fixed
// number of cycles (FSM overhead).
struct PlannedStep {
  Phase phase;
  std::string name;
  int iteration = -1;
  bool is_loop = true;
  LoopSpec loop;                  // when is_loop
  std::uint64_t fixed_cycles = 0; // when not
};

// What one frame's data let the kernel skip, as the kernel reports it
// (kernel::FrameStats): the hardware runs what the kernel ran.
struct FrameWork {
  std::uint32_t iterations = 0;       // solver iterations run (an early exit stops short of the argument)
  std::vector<std::uint8_t> collided; // per iteration run: 1 if its collision stage ran; empty: every one
  bool cull = false;                  // the design tests the cloth against the collider before each collision
  bool no_collider = false;           // the scene has no collider: no collision stage at all
  // Sleeping (a design built with it: Schedule::sleep_buffers): the copy-in loop
  // classifies each vertex and lists the awake ones; the update loop walks the
  // list. integrated_rows: per grid row, the vertices the update integrates
  // (kernel::FrameStats); empty: every vertex. The textbook frame: each step's
  // velocity loop classifies and lists, the next step's predict loop walks the
  // list; step_rows: per step then per grid row (steps x n), the vertices each
  // step's predict integrates (kernel::FrameStats::step_rows); missing: every vertex.
  bool sleep = false;
  std::vector<std::uint32_t> integrated_rows = {};
  std::vector<std::uint32_t> step_rows = {};
  // The iterations the frame was started with (the argument; 0: `iterations`).
  // A design that fuses iterations into passes runs a started pass to its end,
  // so an early exit saves only the passes after it (streaming).
  std::uint32_t started = 0;
  std::uint32_t started_iterations() const { return started != 0 ? started : iterations; }
  // The vertices the update integrates, in rows [r0, r1) of an n x n mesh.
  std::uint64_t integrated(std::uint32_t n, std::uint32_t r0, std::uint32_t r1) const {
    std::uint64_t k = 0;
    for (std::uint32_t r = r0; r < r1; ++r) {
      k += sleep && r < integrated_rows.size() ? integrated_rows[r] : n;
    }
    return k;
  }
  // The vertices step `step`'s predict integrates, in rows [r0, r1) of an n x n mesh.
  std::uint64_t integrated_in_step(std::uint32_t step, std::uint32_t n, std::uint32_t r0, std::uint32_t r1) const {
    std::uint64_t k = 0;
    for (std::uint32_t r = r0; r < r1; ++r) {
      const std::uint64_t at = std::uint64_t{step} * n + r;
      k += sleep && at < step_rows.size() ? step_rows[at] : n;
    }
    return k;
  }
  // The textbook frame (Datapath::textbook): the iterations each step ran
  // (kernel::FrameStats::iterations, one entry a step); empty: `iterations` in
  // every step. `collided` then runs over the iterations of all steps in order.
  std::vector<std::uint32_t> step_iterations = {};
  std::uint32_t iterations_of_step(std::uint32_t step) const {
    return step < step_iterations.size() ? step_iterations[step] : iterations;
  }
  bool collision_ran(std::uint32_t it) const {
    return !no_collider && (collided.empty() || (it < collided.size() && collided[it] != 0));
  }
  bool operator==(const FrameWork&) const = default;
};

// How a design moves the mesh in a frame (Schedule::frame_shape).
enum class FrameShape : std::uint8_t {
  OnChip,   // copied into on-chip buffers, computed there, copied back
  Streamed, // streamed from memory and back once per pass, nothing kept on chip
};

class Schedule {
public:
  virtual ~Schedule() = default;
  virtual const std::string& name() const = 0;
  // The compute steps of one frame for an n x n mesh and the given work, in
  // execution order (between the load and the store DMA).
  virtual std::vector<PhaseStep> compute_steps(std::uint32_t n, const FrameWork& work) const = 0;
  // Every iteration with its collision: the published design's frame.
  std::vector<PhaseStep> compute_steps(std::uint32_t n, std::uint32_t iterations) const {
    return compute_steps(n, FrameWork{iterations, {}, false, false});
  }
  // The on-chip buffers the design needs for meshes up to max_n x max_n.
  virtual std::vector<BufferSpec> buffers(std::uint32_t max_n) const = 0;
  // The loops that copy the vertices from the memory interface into the
  // buffers and back: the load (store) phase lasts as long as the longer of this
  // loop and the DMA that feeds (drains) it. A design without them (one that
  // streams) keeps the defaults: no loop, 0 cycles: the DMA alone.
  // With sleep: the copy-in loop also classifies every vertex (FrameWork::sleep).
  virtual std::uint64_t copy_in_cycles(std::uint32_t /*n*/, bool /*sleep*/ = false) const { return 0; }
  virtual std::uint64_t copy_out_cycles(std::uint32_t /*n*/) const { return 0; }
  // The same frame as loops, for the cycle-stepped mode: the compute steps (their
  // timed cycles are compute_steps()'), the copy loops and the operator table.
  virtual std::vector<PlannedStep> plan(std::uint32_t n, const FrameWork& work) const = 0;
  std::vector<PlannedStep> plan(std::uint32_t n, std::uint32_t iterations) const {
    return plan(n, FrameWork{iterations, {}, false, false});
  }
  virtual LoopSpec copy_in_loop(std::uint32_t /*n*/, bool /*sleep*/ = false) const { return {}; }
  virtual LoopSpec copy_out_loop(std::uint32_t /*n*/) const { return {}; }
  virtual const OperatorTable& operator_table() const = 0;
  // The frame's shape, the one hook by which a design that is not "copy in,
  // compute on chip, copy out" says so. Streamed: no copy phases; each step (a
  // LoopRole::StreamPass loop) reads the whole mesh from memory and writes it
  // back while its loop runs, and lasts as long as the slowest of the three.
  virtual FrameShape frame_shape() const { return FrameShape::OnChip; }
  bool streams() const { return frame_shape() == FrameShape::Streamed; }
  // Whether the design can be built with sleeping hardware, and the buffers it
  // then adds (for meshes up to max_n x max_n).
  virtual bool can_sleep() const { return false; }
  virtual std::vector<BufferSpec> sleep_buffers(std::uint32_t /*max_n*/) const { return {}; }
  // The datapath the design is built with (Datapath::paper() until set_datapath).
  const Datapath& datapath() const { return datapath_; }
  // Why the design cannot carry datapath d, as a clause naming what it lacks
  // ("its relax loops project in place, not the Jacobi order"); empty when it can.
  virtual std::string datapath_refusal(const Datapath& d) const;
  // Builds the design for d; throws std::invalid_argument with the refusal when it cannot.
  void set_datapath(const Datapath& d);
  // The buffers of the design as built for its datapath: buffers() for the
  // paper's; a design that carries the textbook's keeps what its loops use and
  // adds what the datapath needs (the pin bitmap, the multipliers).
  virtual std::vector<BufferSpec> datapath_buffers(std::uint32_t max_n) const { return buffers(max_n); }
  // Every buffer of the design as built: datapath_buffers(), plus sleep_buffers() with sleep.
  std::vector<BufferSpec> built_buffers(std::uint32_t max_n, bool sleep) const {
    std::vector<BufferSpec> b = datapath_buffers(max_n);
    if (sleep) {
      const std::vector<BufferSpec> s = sleep_buffers(max_n);
      b.insert(b.end(), s.begin(), s.end());
    }
    return b;
  }

private:
  Datapath datapath_ = Datapath::paper();
};

// Why the accelerator cannot be built with design `s` as asked (with sleeping
// hardware; approximately timed), in the words the accelerator refuses it with
// at elaboration; empty when it can. Pure, so a driver can ask before it builds
// anything: a design without sleeping hardware cannot sleep, and the streaming
// designs are modelled loosely timed only.
std::string build_refusal(const Schedule& s, bool sleep, bool approximately_timed);

} // namespace clothsoc::hls
