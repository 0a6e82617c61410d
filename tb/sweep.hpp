// The latency sweep: every variant at every mesh size through the SoC model,
// one frame each, each point in a process of its own (SystemC elaborates once
// per process); the reference kernel timed natively on this machine beside it;
// the paper's published figures; reports as CSV and JSON.
#pragma once

#include "kernel/scene.hpp"
#include "tb/trace.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace clothsoc::tb {

struct SweepPoint {
  std::string variant;
  // The point's scene is the paper's model (its latency is the published
  // kernel's, comparable with the published figures), or a textbook one.
  bool reference_model = true;
  std::uint32_t mesh = 0;
  std::uint32_t iterations = 0;
  double clock_ns = 10.0;
  std::uint64_t kernel_cycles = 0; // ap_start taken to ap_done
  std::uint64_t frame_cycles = 0;  // the host's frame, with its transfers
  std::vector<std::pair<std::string, std::uint64_t>> phases;
  bool fits = false;
  std::string shortfall;
  std::uint64_t bram18k = 0, uram = 0;
  unsigned dsp = 0;
  double wall_s = 0.0; // simulating the point
  // The variant's functional result after the frame against the reference
  // kernel's (0 for the variants that implement the reference's order).
  double ref_max_distance = 0.0, ref_rms_distance = 0.0;
  std::string trace;             // the VCD of the point, when traced
  std::string trace_level;       // its level (phase, bus)
  std::uint64_t trace_bytes = 0; // its size
  // The first frame (1-based) whose result had a NaN or infinity, and its first
  // such vertex; -1: none.
  std::int64_t non_finite_frame = -1, non_finite_vertex = -1;
  double kernel_ms() const { return static_cast<double>(kernel_cycles) * clock_ns * 1e-6; }
  double frame_ms() const { return static_cast<double>(frame_cycles) * clock_ns * 1e-6; }
  // The paper's published HLS latency of this point (the paper's design on the
  // paper's model at its 100 MHz), or 0 where the paper has none.
  double published_ms() const;
};

// The reference kernel on this CPU, for the same mesh and iterations.
struct NativeTiming {
  std::string kernel = "reference";
  std::uint32_t mesh = 0, iterations = 0;
  int threads = 1;
  double ms_per_frame = 0.0; // the median frame
  int frames = 0;            // timed
};

// The paper's published figures (ms per frame at 100 MHz; the C++ on an
// i7-9750H, an unoptimised build).
struct PublishedFigure {
  std::uint32_t mesh, iterations;
  double hls_ms, cpp_ms;
};
const std::vector<PublishedFigure>& published_figures();
// The published HLS latency of (mesh, iterations), or 0.
double published_hls_ms(std::uint32_t mesh, std::uint32_t iterations);

struct SweepOptions {
  // The points' scene, whose n and iterations each point sets; default the
  // paper's (the unit sphere, the reference model).
  std::optional<kernel::Scene> scene;
  std::vector<std::string> variants;
  std::vector<std::uint32_t> meshes;
  std::uint32_t iterations = 1;
  // Further (mesh, iterations) points for every variant (the paper's 96
  // iterations at 32x32).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> extra;
  std::vector<std::string> op_overrides;
  double clock_ns = 10.0; // the accelerator's clock period (the paper's 100 MHz)
  // Traces into this folder: every point at a mesh of trace_meshes with
  // `iterations` at trace.level (bus by default); with phase_traces, every
  // other point at the phase level (handshake, phases, iterations: small at any
  // mesh). Named VARIANT-NxN.vcd, VARIANT-NxN-Kit.vcd for K iterations other
  // than `iterations` (':' in a variant's name becomes '-').
  std::optional<std::string> traces_dir;
  std::vector<std::uint32_t> trace_meshes = {32};
  bool phase_traces = false;
  TraceOptions trace;
  bool progress = false; // a status line on a terminal
  // Time the points without computing the physics (the paper's scene: its
  // latency does not depend on the data); the distance to the reference is then
  // not known (NaN, empty in the CSV, null in the JSON).
  bool timing_only = false;
  // A failing point's process prints SystemC's full report (file, process,
  // time) on stderr; its one-line message is in run_sweep's exception either way.
  bool verbose = false;
};

// "32:1024" (powers of two from 32 to 1024) or "32,64,100". Throws std::invalid_argument.
std::vector<std::uint32_t> parse_mesh_list(const std::string& text);
// "32@96,64@8" (mesh@iterations). Throws std::invalid_argument.
std::vector<std::pair<std::uint32_t, std::uint32_t>> parse_extra_points(const std::string& text);

// The (mesh, iterations) points of a sweep, in order: every mesh at
// opt.iterations, then the extra points not already among them.
std::vector<std::pair<std::uint32_t, std::uint32_t>> sweep_points(const SweepOptions& opt);

// The trace path of a point (in opt.traces_dir); iterations 0: opt.iterations.
std::string trace_path(const SweepOptions& opt, const std::string& variant, std::uint32_t mesh,
                       std::uint32_t iterations = 0);
// The level a point is traced at when the sweep traces (traces_dir), or none.
std::optional<TraceLevel> traced_level(const SweepOptions& opt, std::uint32_t mesh, std::uint32_t iterations);

// Throws std::runtime_error when a point fails (with the point's message).
std::vector<SweepPoint> run_sweep(const SweepOptions& opt);

// Times the reference kernel natively at every (mesh, iterations) of the
// sweep, with each thread count: a warm-up frame, then frames until 0.2 s or
// 50 frames (at least 3), the median kept.
std::vector<NativeTiming> time_native(const SweepOptions& opt, const std::vector<int>& thread_counts);

// Writes PATH (variant,mesh,iterations,kernel_cycles,kernel_ms,published_ms,frame_cycles,frame_ms,fits,bram18k,
// uram,dsp,wall_s,ref_max_distance_m,ref_rms_distance_m,non_finite_frame,non_finite_vertex: the last two empty when
// the state stayed finite; units in the names, tb/report.hpp), PATH-phases (variant,mesh,iterations,phase,cycles),
// PATH-native (kernel,mesh,iterations,threads,ms_per_frame,frames) and PATH.json with all of it and the
// published figures, each through a temporary file, committed as one set (all replaced or none, see
// tb/output.hpp). Throws std::runtime_error naming the file and the cause.
// The JSON names the points' scene and its steps a frame; it lists the published figures only for
// the paper's model.
void write_sweep_report(const std::string& path, const std::vector<SweepPoint>& points,
                        const std::vector<NativeTiming>& native, const std::string& tool,
                        const std::string& scene = "paper", int substeps = 1);
// The files write_sweep_report writes for PATH.
std::vector<std::string> sweep_report_paths(const std::string& path);

} // namespace clothsoc::tb
