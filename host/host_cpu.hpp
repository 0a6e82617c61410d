// The host CPU model: an initiator thread that drives the accelerator frame by
// frame through the SoC's bus and interrupt, and nothing else.
//
// It writes the initial vertex image and the kernel's arguments, then per
// frame: sets ap_start, waits for the interrupt (or polls ap_done), acknowledges
// it, checks ERROR, reads back the image only for the frames it was asked to
// keep, and swaps the input and output buffers for the next frame. It records
// per frame the kernel latency (ap_start to ap_done, comparable with the
// paper; from the kernel's CYCLES register, and as the host saw it) and the
// end-to-end frame latency including its own transfers.
//
// Timing: loosely timed with temporal decoupling (tlm_quantumkeeper) for its
// register accesses; bulk transfers through DMI by default (data by pointer,
// time kept exact by timing-only bursts), or as ordinary bursts. Every wait has
// a watchdog: a kernel that never finishes ends the run with an error.
#pragma once

#include "model/bus/axi_master.hpp"

#include <systemc>
#include <tlm>
#include <tlm_utils/tlm_quantumkeeper.h>

#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <vector>

namespace clothsoc::host {

struct HostConfig {
  std::uint64_t ddr_base = 0x0000'0000;
  std::uint64_t regs_base = 0xA000'0000;
  model::AxiPortConfig port{128, 16, 4};                         // the host's memory port
  sc_core::sc_time clock = sc_core::sc_time(10, sc_core::SC_NS); // its bus clock
  bool use_interrupt = true;                                     // false: poll ap_done
  sc_core::sc_time poll_interval = sc_core::sc_time(1, sc_core::SC_US);
  bool use_dmi = true;
  sc_core::sc_time quantum = sc_core::sc_time(1, sc_core::SC_US);
  // Per frame, simulated: far above any frame the variants model (the published
  // design at 1024x1024 with 96 iterations takes 49 s).
  sc_core::sc_time watchdog = sc_core::sc_time(3600, sc_core::SC_SEC);
  model::TimingStyle style = model::TimingStyle::LooselyTimed;
};

// What the host runs: an initial image and the kernel's arguments.
struct HostJob {
  std::uint32_t resolution = 0;
  std::vector<std::uint8_t> initial_image; // resolution^2 packed 24-byte vertices
  float time_step = 0, bias = 0, constraint_two = 0, constraint_dia = 0;
  std::uint32_t iterations = 0;
  int frames = 0;
  std::set<int> read_back; // frames whose image the host reads back
  // Called with each read-back frame and its image.
  std::function<void(int frame, const std::vector<std::uint8_t>& image)> on_frame;
  // Test hooks: override what is written to the registers.
  std::uint64_t vertices_in_override = ~0ull, vertices_out_override = ~0ull;
  std::uint32_t range_override = 0;
  std::uint32_t flags = 0;  // the FLAGS register (model/accel/register_map.hpp), written when non-zero
  float tolerance = 0.0f;   // the TOLERANCE register, written with FLAGS
  float sleep_speed = 0.0f; // SLEEP_SPEED and SLEEP_STEPS, written when sleep_speed is non-zero
  std::uint32_t sleep_steps = 0;
  // The textbook datapath (model/accel/register_map.hpp), written when model is
  // non-zero: MODEL, SUBSTEPS, GRAVITY, DAMPING, COMPLIANCE, SPHERE, PLANE, and
  // with reg::kModelPins the pin bitmap (a bit per vertex r*N + c, least
  // significant bit first, in 32-bit words), which the host writes to DDR after
  // the two frame buffers and whose address it writes to PINS.
  std::uint32_t model = 0;
  std::uint32_t substeps = 0;
  float gravity[3] = {0.0f, 0.0f, 0.0f};
  float damping = 0.0f;
  float compliance[3] = {0.0f, 0.0f, 0.0f};
  float sphere[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  float plane[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  std::vector<std::uint8_t> pins;
  std::uint64_t pins_override = ~0ull; // test hook: the PINS address written
};

// The pin bitmap of an n x n mesh with the given pinned vertices (r*n + c), as
// model::reg::pin_bitmap_bytes lays it out. Throws std::invalid_argument for a
// vertex outside the mesh.
std::vector<std::uint8_t> pin_bitmap(std::uint32_t n, const std::vector<int>& pinned);

struct FrameRecord {
  int frame = 0;
  std::uint64_t kernel_cycles = 0; // the kernel's CYCLES register: ap_start taken to ap_done
  sc_core::sc_time kernel_seen;    // ap_start write to the interrupt (or the poll that saw ap_done)
  sc_core::sc_time frame_time;     // the whole frame as the host sees it, with its transfers
  std::uint32_t error = 0;         // the ERROR register
};

class HostCpu : public sc_core::sc_module {
public:
  model::AxiMaster bus; // bind bus.socket to the interconnect
  sc_core::sc_in<bool> irq;

  HostCpu(sc_core::sc_module_name name, const HostConfig& cfg, HostJob job);

  const std::vector<FrameRecord>& frames() const { return records_; }
  bool finished() const { return finished_; }
  // Empty if the run went well, else what went wrong (also reported with SC_REPORT_ERROR).
  const std::string& failure() const { return failure_; }

private:
  void run();
  std::uint32_t read_reg(std::uint32_t offset);
  void write_reg(std::uint32_t offset, std::uint32_t value);
  bool reg_access(tlm::tlm_command cmd, std::uint32_t offset, std::uint32_t& value);
  bool bulk(bool write, std::uint64_t address, std::uint8_t* data, std::uint64_t bytes);
  bool wait_for_done();
  void fail(const std::string& what);

  HostConfig cfg_;
  HostJob job_;
  tlm_utils::tlm_quantumkeeper qk_;
  std::vector<FrameRecord> records_;
  bool finished_ = false;
  std::string failure_;
  bool dmi_valid_ = false;
  tlm::tlm_dmi dmi_;
};

} // namespace clothsoc::host
