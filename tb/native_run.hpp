// Runs a scene natively (no SoC): frames of a kernel variant on this CPU, with
// the frame dump and the per-frame error metrics.
#pragma once

#include "kernel/metrics.hpp"
#include "kernel/scene.hpp"
#include "tb/report.hpp"

#include <optional>
#include <set>
#include <string>
#include <vector>

namespace clothsoc::tb {

struct NativeRunOptions {
  kernel::Scene scene; // validated, overrides applied
  std::string kernel;  // variant name; empty = the scene's own
  int frames = 0;
  int threads = 1;
  std::optional<std::string> dump_path;
  std::set<int> dump_frames; // frame 0 is the initial state
  bool quiet = false;
  bool per_frame = false; // record a FrameReport per frame (wall time and metrics)
  // Compute the metrics of every frame (last, run). Off, only the first
  // non-finite vertex is looked for (a cheap scan); per_frame computes them anyway.
  bool metrics = true;
  bool progress = false;          // a status line on a terminal
  double estimated_seconds = 0.0; // the run's expected wall time, for the status line until a frame is done
};

struct NativeRunResult {
  std::string kernel;
  int frames = 0;
  double wall_seconds = 0.0; // kernel frames only (no dump, no metrics)
  double projections = 0.0;  // constraint projections computed
  kernel::FrameMetrics last; // metrics of the final frame (with metrics or per_frame)
  kernel::RunMetrics run;    // aggregated over all frames (with metrics or per_frame)
  // Always: the first frame (1-based; 0 the initial state) with a non-finite
  // value and its first such vertex, -1 when none.
  std::int64_t first_non_finite_frame = -1, first_non_finite_vertex = -1;
  std::vector<FrameReport> per_frame; // with NativeRunOptions::per_frame
  // What the kernel skipped over the run (kernel::FrameStats): iterations run of
  // those the scene asks for, collision stages run of those iterations.
  std::uint64_t iterations_run = 0, iterations_asked = 0, collisions_run = 0;
  // Sleeping: the vertex integrations skipped, of those the free vertices would have had.
  std::uint64_t integrations_slept = 0, integrations_asked = 0;
};

// Throws std::runtime_error (unwritable dump, ...) or std::invalid_argument.
NativeRunResult run_native(const NativeRunOptions& opt);

} // namespace clothsoc::tb
