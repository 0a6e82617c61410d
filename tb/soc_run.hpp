// Runs a scene through the SoC model: the host drives the accelerator frame by
// frame; the dump and the metrics are those of a native run.
#pragma once

#include "hls/variant.hpp"
#include "kernel/metrics.hpp"
#include "kernel/scene.hpp"
#include "kernel/state.hpp"
#include "model/bus/axi_master.hpp"
#include "tb/report.hpp"
#include "tb/soc.hpp"
#include "tb/trace.hpp"

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace clothsoc::tb {

struct SocRunOptions {
  kernel::Scene scene; // validated; the variant must carry its datapath (hls::Datapath::of)
  int frames = 0;
  std::optional<std::string> dump_path;
  std::set<int> dump_frames;             // frame 0 is the initial state
  SocConfig soc;                         // bus, memory, accelerator, host settings
  std::string variant = "paper";         // the timed variant (hls/registry.hpp)
  std::vector<std::string> op_overrides; // operator latencies, e.g. "fdiv=12"
  std::optional<std::string> vcd_path;   // a VCD trace of the run (tb/trace.hpp)
  TraceOptions trace;                    // level cycle needs soc.accelerator.cycle_accurate
  // Record a FrameReport per frame (the tb reads each result from DDR without
  // bus traffic, so the run's timing is unchanged).
  bool per_frame = false;
  // Measure every frame the host reads back into SocRunResult::run (the
  // stretch over the run, as a native run's summary); per_frame does too.
  bool metrics = false;
  bool progress = false;          // a status line on a terminal
  double estimated_seconds = 0.0; // the run's expected wall time, for the status line until a frame is done
};

struct SocRunResult {
  std::vector<host::FrameRecord> frames;
  std::vector<model::PhaseRecord> phases; // of the last frame
  double wall_seconds = 0.0;
  std::uint64_t ddr_bytes_read = 0, ddr_bytes_written = 0;
  kernel::FrameMetrics last;                                 // of the last read-back frame
  kernel::RunMetrics run;                                    // over the frames, with metrics or per_frame
  kernel::State last_state;                                  // the last frame as the host read it back
  hls::Allocation allocation;                                // the variant's buffers on the device
  std::vector<FrameReport> per_frame;                        // with SocRunOptions::per_frame
  std::vector<std::pair<std::string, std::int64_t>> savings; // of the last frame (Accelerator::last_savings)
  // The first frame whose result had a NaN or Inf, and its first such vertex; -1: none.
  std::int64_t first_non_finite_frame = -1, first_non_finite_vertex = -1;
};

// Why `variant` cannot run `scene` (the datapath the scene needs, what the
// variant lacks, the variants that can); empty when it can.
std::string design_refusal(const std::string& variant, const kernel::Scene& scene);
// The variant built for the scene's datapath (hls::Datapath::of); throws
// std::invalid_argument with design_refusal's message.
std::unique_ptr<hls::TimedVariant>
make_design(const std::string& variant, const kernel::Scene& scene,
            const hls::OperatorTable& ops = hls::OperatorTable::vitis_ultrascale_plus());

// The host's job for `frames` frames of `scene` from `initial`: the image,
// the paper's arguments, the skips' and, for a textbook scene, its registers
// and pin bitmap (run_soc adds what it reads back).
host::HostJob host_job(const kernel::Scene& scene, const kernel::State& initial, int frames);

// Elaborates the SoC and simulates it (SystemC elaborates once per process:
// call this once). Throws std::invalid_argument for a scene the accelerator
// cannot run and std::runtime_error when the run fails (the host's message).
SocRunResult run_soc(const SocRunOptions& opt);

} // namespace clothsoc::tb
