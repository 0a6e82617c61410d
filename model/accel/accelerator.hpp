// The PBD cloth accelerator: AXI4-Lite control registers, an AXI4 master port
// to memory, and a control state machine (idle, load, update, validate x
// iterations, collision, store, done) that raises ap_done and the interrupt.
//
// It runs a kernel variant: the functional result comes from kernel/ (through
// kernel::ClothKernel, by name), the cycles from the variant's Schedule; the
// load and store phases are DMA over the AXI port and take the time the bus and
// DDR models give. The model knows buses, memories and time; the physics stays
// behind kernel/'s interface.
//
// Bad input is answered, never trusted: on ap_start the latched arguments are
// checked (kErrBadArgument, kErrTooLarge, kErrBadPointer), a DMA error ends the
// run (kErrDma, or kErrBadPointer for an address nobody decodes); the kernel
// then finishes at once with the error bits in ERROR, ap_done and the
// interrupt, so the host never waits forever.
#pragma once

#include "hls/buffer_allocator.hpp"
#include "hls/schedule.hpp"
#include "model/accel/clock.hpp"
#include "model/accel/control_regs.hpp"
#include "model/accel/cycle_stepper.hpp"
#include "model/bus/axi_master.hpp"

#include "kernel/scene.hpp"
#include "kernel/variants.hpp"

#include <systemc>

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace clothsoc::model {

struct AcceleratorConfig {
  std::string kernel = "reference"; // the functional kernel (kernel::kernel_list())
  AxiPortConfig port{256, 16, 16};  // the paper's kernel had a 256-bit memory port
  sc_core::sc_time clock = sc_core::sc_time(Clock::kDefaultPeriodNs, sc_core::SC_NS);
  std::uint64_t lite_latency_cycles = 2; // one AXI4-Lite register access
  TimingStyle style = TimingStyle::LooselyTimed;
  std::uint32_t max_resolution = 256; // the largest N the on-chip buffers were built for
  hls::Device device = hls::vu9p();   // the buffers must fit its BRAM and URAM
  // Refuse (SC_REPORT_ERROR) a design whose buffers do not fit the device. Off:
  // simulate it anyway, as a what-if (the published 512x512 and 1024x1024 points
  // are synthesis estimates of such designs); allocation() says by how much.
  bool refuse_unfit = true;
  // Step the variant's pipelines cycle by cycle (clocked processes, ports
  // arbitrated per cycle) instead of timing them in closed form. Slow; for small
  // meshes. The totals are the same (tested).
  bool cycle_accurate = false;
  // Drive ports_busy (the busy ports of each on-chip buffer) for a trace: the
  // running loop's steady-state rate (accesses x copies / II per buffer), or in
  // the cycle-stepped mode the ports taken in each cycle. Off: not driven.
  bool trace_ports = false;
  // Time frames without computing their physics (the output image is the input,
  // unchanged): for sweeps whose latency does not depend on the data. A frame
  // whose latency does (culling or an early exit asked for) is an SC_REPORT_ERROR.
  bool timing_only = false;
  // Build the design with its sleeping hardware (Schedule::sleep_buffers, allocated
  // with the rest): only then may a frame set SLEEP_SPEED. A design that cannot
  // sleep (a streaming one) is refused at construction.
  bool sleep = false;
};

// The MODEL word of a scene: 0 for the paper's model, else the textbook bits
// (register_map.hpp) that scene_of() reads back.
std::uint32_t model_word(const clothsoc::kernel::Scene& scene);
// The datapath a frame's arguments ask for (MODEL and the words it enables).
hls::Datapath datapath_of(const KernelArgs& a);
// Why a design built for `built` cannot run a frame asking for `asked`, as a
// clause; empty when it can: the same datapath, any substep count, and
// multipliers only where the design keeps them.
std::string incompatibility(const hls::Datapath& built, const hls::Datapath& asked);

struct PhaseRecord {
  std::string name;
  std::uint64_t cycles;
};

class Accelerator : public sc_core::sc_module {
public:
  ControlRegs regs;                   // bind its socket to the interconnect (AXI4-Lite)
  AxiMaster m_axi;                    // bind its socket to the interconnect (AXI4)
  sc_core::sc_out<bool> interrupt;    // the IRQ line
  sc_core::sc_signal<int> phase_code; // the state machine's phase (hls::Phase), for tracing
  sc_core::sc_signal<int> iteration;  // the validation iteration, -1 outside validate
  sc_core::sc_signal<int> substep;    // the textbook frame's step (from its predict loop on), -1 before
  // The ap_ctrl_hs handshake as the kernel's ports would show it (for traces):
  // ap_start high from the cycle the kernel samples it until it is done (the
  // host holds it until ap_ready, which for this non-pipelined kernel comes
  // with ap_done); ap_done and ap_ready pulse for one cycle; ap_idle low while
  // running. The register file's view (clear-on-read bits) is ControlRegs'.
  sc_core::sc_signal<bool> ap_start_port, ap_idle_port;
  // Raised by the state machine's thread, lowered a cycle later by a method.
  sc_core::sc_signal<bool, sc_core::SC_MANY_WRITERS> ap_done_port, ap_ready_port;
  sc_core::sc_signal<sc_dt::uint64> bytes_moved; // by the AXI master, updated after each transfer
  // With trace_ports: one per on-chip buffer, in port_buffers() order.
  std::vector<std::unique_ptr<sc_core::sc_signal<double>>> ports_busy;
  const std::vector<std::string>& port_buffers() const { return port_buffers_; }
  // For traces, one per processing element of a design with several (a loop's
  // LoopSpec::copies): high while that PE runs the current compute step's loop
  // (a seam loop runs on PE 0 alone). Empty for a single-PE design.
  std::vector<std::unique_ptr<sc_core::sc_signal<bool>>> pe_busy;

  Accelerator(sc_core::sc_module_name name, const AcceleratorConfig& cfg, std::unique_ptr<hls::Schedule> schedule);

  const AcceleratorConfig& config() const { return cfg_; }
  const hls::Schedule& schedule() const { return *schedule_; }
  // Where the schedule's buffers (for max_resolution) went on the device. A
  // design that does not fit is refused at construction (SC_REPORT_ERROR with
  // the shortfall).
  const hls::Allocation& allocation() const { return allocation_; }
  // Per phase of the last run, in order; repeated steps (per iteration) summed:
  // copy_in, update, validate (all of validate_positions), copy_out, as in the
  // paper's Table 2, then the finer rows the variant's steps name
  // (validate.memcpy, validate.relax, validate.collision, validate.overhead).
  const std::vector<PhaseRecord>& last_phases() const { return last_phases_; }
  std::uint64_t last_cycles() const { return last_cycles_; }
  // The cycles the last run's skips saved against the design that skips nothing
  // ("early_exit", "sleep", "collision"; negative when the culling test or the
  // sleep classification cost more than it saved); empty when the run asked for no skip.
  const std::vector<std::pair<std::string, std::int64_t>>& last_savings() const { return last_savings_; }
  // The arguments the last run was started with.
  const KernelArgs& last_args() const { return last_args_; }
  std::uint64_t runs() const { return runs_; }
  // Cycles the cycle-stepped mode stepped (0 in the closed-form mode).
  std::uint64_t stepped_cycles() const { return stepper_.cycles_stepped(); }

private:
  void run();
  const std::vector<hls::PhaseStep>& steps_for(std::uint32_t n, const hls::FrameWork& work);
  struct StepsCache {
    std::uint32_t n;
    hls::FrameWork work;
    std::vector<hls::PhaseStep> steps;
    std::vector<unsigned> pes; // with pe_busy: the PEs each step runs on
  };
  const StepsCache& steps_entry(std::uint32_t n, const hls::FrameWork& work);
  void show_pes(unsigned busy);
  static constexpr std::size_t kStepsCache = 8;
  std::deque<StepsCache> steps_cache_; // a deque: a reference stays valid while others are added
  std::uint32_t check(const KernelArgs& a) const;
  // The frame's function: the scene the arguments (and the pin bitmap read)
  // describe, checked as the kernel's scene checks would; the error bits.
  std::uint32_t prepare(const KernelArgs& a);
  clothsoc::kernel::Scene scene_of(const KernelArgs& a) const;
  clothsoc::kernel::ClothKernel& kernel_for(const KernelArgs& a);
  void enter(hls::Phase p, int it = -1);
  void end_pulses();
  // With trace_ports: the given buffers' busy ports, every other buffer's 0.
  void show_ports(const std::vector<std::pair<std::string, double>>& busy);
  void show_loop_ports(const hls::LoopSpec& loop);
  std::vector<std::string> port_buffers_;
  std::vector<double> port_values_;
  sc_core::sc_event pulse_end_;

  AcceleratorConfig cfg_;
  Clock clock_;
  std::unique_ptr<hls::Schedule> schedule_;
  CycleStepper stepper_;
  hls::Allocation allocation_;
  std::unique_ptr<clothsoc::kernel::ClothKernel> kernel_;
  KernelArgs kernel_args_{};
  KernelArgs last_args_{};
  hls::Datapath built_;                   // what the design was built for (its buffers)
  std::vector<std::uint8_t> pins_;        // the frame's pin bitmap, as read
  std::vector<std::uint8_t> kernel_pins_; // the bitmap the prepared scene holds
  bool prepared_ = false;
  std::uint32_t prepared_error_ = 0;
  clothsoc::kernel::Scene scene_;   // the prepared frame's
  std::vector<std::uint8_t> image_; // the on-chip copy of the vertex buffer
  clothsoc::kernel::State state_;   // the functional kernel's view of it
  std::vector<PhaseRecord> last_phases_;
  std::vector<std::pair<std::string, std::int64_t>> last_savings_;
  std::uint64_t last_cycles_ = 0;
  int substep_ = -1; // the textbook step the state machine is in (the substep signal)
  std::uint64_t runs_ = 0;
};

} // namespace clothsoc::model
