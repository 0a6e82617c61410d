// The latency sweep: every variant at every mesh size through the SoC model,
// one frame each, each point in a process of its own (SystemC elaborates once
// per process), with the CSV reports of the cycle-model issue.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace clothsoc::tb {

struct SweepPoint {
  std::string variant;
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
};

struct SweepOptions {
  std::vector<std::string> variants;
  std::vector<std::uint32_t> meshes;
  std::uint32_t iterations = 1;
  std::vector<std::string> op_overrides;
  double clock_ns = 10.0; // the accelerator's clock period (the paper's 100 MHz)
};

// "32:1024" (powers of two from 32 to 1024) or "32,64,100". Throws std::invalid_argument.
std::vector<std::uint32_t> parse_mesh_list(const std::string& text);

// Throws std::runtime_error when a point fails (with the point's message).
std::vector<SweepPoint> run_sweep(const SweepOptions& opt);

// Writes PATH (variant,mesh,iterations,kernel_cycles,kernel_ms,frame_cycles,frame_ms,fits,bram18k,uram,dsp,wall_s,
// ref_max_distance,ref_rms_distance)
// and PATH with "-phases" before the extension (variant,mesh,iterations,phase,cycles),
// each through a temporary file renamed into place. Throws std::runtime_error.
void write_sweep_csv(const std::string& path, const std::vector<SweepPoint>& points);
std::string phases_path(const std::string& path);

} // namespace clothsoc::tb
