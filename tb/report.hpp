// The per-frame report of a run (clothsim run --report PATH): one row per frame
// with the modelled cycles and simulated times (SoC runs), the wall time, and
// the error metrics of the frame (kernel/metrics.hpp); one row per frame and
// phase; and the same numbers as JSON. Written through PendingFile, committed
// as one set: PATH (CSV), PATH with "-phases" before the extension, and PATH
// with the extension .json.
#pragma once

#include "kernel/metrics.hpp"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace clothsoc::tb {

struct FrameReport {
  int frame = 0;
  // Modelled (SoC runs; 0 in a native run).
  std::uint64_t kernel_cycles = 0; // ap_start taken to ap_done
  double kernel_ms = 0.0;          // kernel_cycles at the accelerator's clock
  double host_seen_ms = 0.0;       // the host's ap_start write to its interrupt (or poll)
  double frame_ms = 0.0;           // the host's whole frame, transfers included
  std::vector<std::pair<std::string, std::uint64_t>> phases;
  // Wall time on this machine: the native kernel's frame, or simulating the
  // frame through the SoC (which computes the physics natively too).
  double wall_ms = 0.0;
  kernel::FrameMetrics metrics; // of the frame's result
  bool has_metrics = true;      // false in a timing-only run (no physics computed)
  // Cycles the frame's skips saved (model::Accelerator::last_savings); empty
  // when the scene asks for none.
  std::vector<std::pair<std::string, std::int64_t>> savings;
};

struct RunReport {
  std::string tool;                   // "clothsim 0.1.0 (SystemC ...)"
  std::string mode;                   // "native" or "soc"
  std::string scene, kernel, variant; // variant: SoC runs only
  int n = 0, iterations = 0, substeps = 0;
  double clock_ns = 0.0; // SoC runs only
  std::vector<FrameReport> frames;
};

// Units in the reports' names (clothsim run --report, sweep, bench/pareto): a
// CSV column or JSON key carrying a number ends with the suffix of its unit
// (kernel_ms, penetration_m, edge_mean_frac); in the JSON, a number inside an
// object takes the unit of the nearest enclosing key with a suffix
// ("stretch_frac": {"edge": {"mean": ...}}, "saved_cycles": {"sleep": ...}),
// or, in an object with a "unit" key (bench/stress's limits), that unit.
// Names without a suffix are identifiers, counts or settings (frame, variant,
// mesh, iterations, non_finite, bram18k). Each JSON report carries the legend
// as its "units" object: {"rule": kUnitsRule, "_ms": "milliseconds", ...}.
inline constexpr const char* kUnitsRule =
    "a number's unit is the suffix of its key (of its column in the CSV) or, inside an object, of the nearest "
    "enclosing key with one, or that of a \"unit\" key beside it; keys without a suffix are names, counts or "
    "settings";
// The suffixes and what they mean, in the order the legend lists them.
const std::vector<std::pair<std::string, std::string>>& unit_suffixes();
// The legend as a JSON object's text.
std::string units_json();

// The JSON path beside a CSV path: PATH with its extension replaced by .json
// (added when there is none).
std::string json_path(const std::string& csv_path);
// PATH with "-phases" before its extension.
std::string phases_path(const std::string& path);

// Writes the three files as one set (all replaced or none: write_files_together
// in tb/output.hpp); throws std::runtime_error naming a file it cannot write
// and the cause, leaving the files as they were.
void write_run_report(const std::string& path, const RunReport& report);

} // namespace clothsoc::tb
