// clothsim: the simulation binary.
//   clothsim run --native --scene paper --frames 1000 --dump out.csv --dump-frames 1,10,100,1000
// Bad options and values print a message and the usage and exit with status 2;
// so does (without the usage) a design that does not fit the device, refused
// before simulating with the variants that do fit, and a mesh the SoC's DDR or
// this machine's memory cannot hold; failures while running exit with status 1;
// a run (or a sweep point) whose state became non-finite exits with 3 after
// writing its outputs (0 with --keep-going). An error is one line (tb/messages.hpp); --verbose adds
// SystemC's full report (file, process, simulated time).
#include "hls/registry.hpp"
#include "kernel/grid.hpp"
#include "kernel/scene.hpp"
#include "kernel/variants.hpp"
#include "tb/dump.hpp"
#include "tb/messages.hpp"
#include "tb/native_run.hpp"
#include "tb/output.hpp"
#include "tb/process.hpp"
#include "tb/report.hpp"
#include "tb/soc_run.hpp"
#include "tb/suggest.hpp"
#include "tb/sweep.hpp"

#include <CLI/CLI.hpp>
#include <sys/wait.h>
#include <systemc>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace {

constexpr int kUsageError = 2;
// A run whose state became non-finite (NaN or infinity) without --keep-going:
// its outputs are written (they are the evidence), then it exits with this.
constexpr int kNonFinite = 3;

// ---------------------------------------------------------------- the validation layer
// Every option's value is checked by CLI11 before any work: CLI11 names the
// option ("--clock: ..."), clothsim prints it with the usage and exits with 2.
// Options that take a value are never empty (options_checked() below), and none
// but --op may be given twice (repeated_option()).

// A number that is finite: CLI11's Range lets NaN through (every comparison with
// it is false), so Finite comes first.
const CLI::Validator kFinite(
    [](std::string& text) -> std::string {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (text.empty() || end != text.c_str() + text.size()) {
        return "'" + text + "' is not a number";
      }
      if (!std::isfinite(v)) {
        return "must be a finite number, got '" + text + "'";
      }
      return {};
    },
    "", "Finite");

const CLI::Validator
    kNonEmpty([](std::string& text) -> std::string { return text.empty() ? "must not be empty" : std::string(); }, "",
              "NonEmpty");

// A comma-separated list without empty items or an item given twice.
const CLI::Validator kNoDuplicates(
    [](std::string& text) -> std::string {
      std::set<std::string> seen;
      std::size_t start = 0;
      while (start <= text.size()) {
        const std::size_t end = std::min(text.find(',', start), text.size());
        const std::string item = text.substr(start, end - start);
        if (item.empty()) {
          return "'" + text + "' has an empty item";
        }
        if (!seen.insert(item).second) {
          return "'" + text + "' lists '" + item + "' twice";
        }
        start = end + 1;
      }
      return {};
    },
    "", "NoDuplicates");

// Applies the rules every option follows: a value is never empty (the option's
// own validators come after, in the order added), and an option is given at
// most once unless it is `repeatable`. The second is checked after parsing
// (repeated_option), in clothsim's words rather than CLI11's ("At Most 1
// required but received 2"): CLI11 is told to keep every occurrence.
void options_checked(CLI::App& app, const std::set<std::string>& repeatable) {
  for (CLI::Option* o : app.get_options()) {
    if (o->get_name() == "--help" || o->get_name() == "--version") {
      continue;
    }
    if (o->get_type_size() != 0) {
      o->transform(kNonEmpty); // a transform runs before the option's checks
    }
    if (repeatable.count(o->get_name()) == 0) {
      o->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    }
  }
}

// "--frames given twice; give it once" for the first option of `app` given more
// than once and not in `repeatable` (named as given on the command line when it
// has several names); empty when there is none.
std::string repeated_option(const CLI::App& app, const std::set<std::string>& repeatable) {
  for (const CLI::Option* o : app.get_options()) {
    if (o->count() <= 1 || repeatable.count(o->get_name()) != 0) {
      continue;
    }
    std::string names;
    for (const std::string& n : o->get_lnames()) {
      names += (names.empty() ? "--" : " or --") + n;
    }
    for (const std::string& n : o->get_snames()) {
      names += (names.empty() ? "-" : " or -") + n;
    }
    const std::string times = o->count() == 2 ? "twice" : std::to_string(o->count()) + " times";
    return names + " given " + times + "; give it once";
  }
  return {};
}

// Runs `parse`, the parsing of option `name`'s value; a message that does not
// name the option is rethrown with "NAME: " before it, so every refusal of a
// value says which option it was.
template <class F> auto named(const std::string& name, F&& parse) {
  try {
    return parse();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.find(name) != std::string::npos) {
      throw;
    }
    throw std::invalid_argument(name + ": " + what);
  }
}

// The operator overrides (--op OP=CYCLES, repeatable), each operator at most once.
void check_op_overrides(const std::vector<std::string>& ops) {
  std::set<std::string> seen;
  for (const std::string& o : ops) {
    const std::string op = o.substr(0, o.find('='));
    if (!seen.insert(op).second) {
      throw std::invalid_argument("--op: operator '" + op + "' is given twice");
    }
  }
}

// ---------------------------------------------------------------- sizes and work

// The SoC places the input and the output image (n*n vertices of 24 bytes, each
// 4 KB aligned) at the bottom of its DDR (host/host_cpu.cpp): both must fit.
std::uint64_t soc_frame_buffers_bytes(std::uint64_t n) {
  const std::uint64_t bytes = n * n * 24;
  return 2 * ((bytes + 4095) / 4096 * 4096);
}

std::uint64_t ddr_capacity() {
  return clothsoc::tb::SocConfig{}.ddr.capacity_bytes;
}

// The largest mesh whose two frame buffers fit the DDR.
int largest_soc_mesh() {
  int n = 2;
  while (soc_frame_buffers_bytes(static_cast<std::uint64_t>(n) + 1) <= ddr_capacity()) {
    ++n;
  }
  return n;
}

// Refuses a mesh the SoC's DDR cannot hold; empty when it fits.
std::string ddr_refusal(const std::string& what, std::uint64_t n) {
  const std::uint64_t need = soc_frame_buffers_bytes(n);
  if (need <= ddr_capacity()) {
    return {};
  }
  return what + " " + std::to_string(n) + ": the SoC's two frame buffers (input and output image, 2 x " +
         std::to_string(need / 2) + " bytes) do not fit its " + std::to_string(ddr_capacity() >> 20) +
         " MiB DDR; the largest mesh the SoC holds is " + std::to_string(largest_soc_mesh());
}

// This machine's available memory (MemAvailable in /proc/meminfo), 0 if unknown.
std::uint64_t available_memory_bytes() {
  std::FILE* f = std::fopen("/proc/meminfo", "r");
  if (f == nullptr) {
    return 0;
  }
  char line[256];
  unsigned long long kb = 0;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::sscanf(line, "MemAvailable: %llu kB", &kb) == 1) {
      break;
    }
  }
  std::fclose(f);
  return static_cast<std::uint64_t>(kb) * 1024;
}

// Refuses a mesh this machine cannot hold now: about 4 copies of the 24-byte
// vertex (the kernel's state and scratch, the DDR image, the host's frame), the
// estimate validate_scene checks against the physical memory, here against what
// is available.
std::string memory_refusal(std::uint64_t n) {
  const std::uint64_t need = n * n * 96;
  const std::uint64_t available = available_memory_bytes();
  if (available == 0 || need <= available) {
    return {};
  }
  return "--mesh " + std::to_string(n) + ": the run needs about " + std::to_string(need >> 20) +
         " MiB (n*n vertices x 96 bytes), more than this machine's available memory (" +
         std::to_string(available >> 20) + " MiB, MemAvailable in /proc/meminfo)";
}

// An estimate, labelled as one, of a run's wall time, from rates measured on
// this project's 2-core machine (docs/bench-kernel.md, docs/bench-soc.md):
// constraint projections (about 6 n^2 per iteration, plus the integration) at
// the rate of the kernel that computes them, plus the set-up (the state's and
// the DDR's first touch), plus for --cycle-accurate the cycles stepped. A note
// is printed when it exceeds a minute.
struct Estimate {
  double seconds = 0.0;
  double projections_per_second = 0.0; // 0: no physics (--timing-only)
  double stepped_cycles = 0.0;         // --cycle-accurate: kernel cycles stepped in all
};

// One core's rate for the kernel, at 256x256 and up (smaller meshes run slower).
double projections_per_second(const std::string& kernel, int threads) {
  if (kernel == "reference") {
    return 1.2e9 * std::max(1, std::min(threads, 2)); // the fused Jacobi kernel, threaded (2 cores)
  }
  if (kernel == "colored-gs") {
    return 2.5e8;
  }
  return 1.5e8; // jacobi, gauss-seidel: scalar, in order
}

constexpr double kSteppedCyclesPerSecond = 1.0e7;  // the cycle-stepped pipelines (--cycle-accurate)
constexpr double kSetupSecondsPerVertex = 1.5e-7;  // native: the state's first touch
constexpr double kSocSetupSecondsPerVertex = 4e-7; // SoC: the image, the DDR, the host's copy
constexpr double kTimingOnlySecondsPerVertexFrame = 3e-9;

Estimate estimate_run(const clothsoc::kernel::Scene& scene, bool native, bool timing_only, bool cycle_accurate,
                      const std::string& kernel, int threads, const std::string& variant) {
  Estimate e;
  const double n2 = static_cast<double>(scene.n) * static_cast<double>(scene.n);
  const double frames = static_cast<double>(scene.frames);
  e.seconds = n2 * (native ? kSetupSecondsPerVertex : kSocSetupSecondsPerVertex);
  if (timing_only) {
    e.seconds += frames * n2 * kTimingOnlySecondsPerVertexFrame;
  } else {
    e.projections_per_second = projections_per_second(kernel, native ? threads : 1);
    e.seconds += n2 * (6.0 * scene.iterations + 1.0) * scene.substeps * frames / e.projections_per_second;
  }
  if (cycle_accurate && !native) {
    const auto schedule = clothsoc::tb::make_design(variant, scene);
    const auto n = static_cast<std::uint32_t>(scene.n);
    clothsoc::hls::FrameWork work;
    work.iterations = static_cast<std::uint32_t>(scene.iterations);
    double cycles = static_cast<double>(schedule->copy_in_cycles(n) + schedule->copy_out_cycles(n));
    for (const clothsoc::hls::PhaseStep& st : schedule->compute_steps(n, work)) {
      cycles += static_cast<double>(st.cycles);
    }
    e.stepped_cycles = cycles * frames;
    e.seconds += e.stepped_cycles / kSteppedCyclesPerSecond;
  }
  return e;
}

std::string format_duration(double seconds) {
  char buf[64];
  if (seconds < 3600.0) {
    std::snprintf(buf, sizeof buf, "%.0f minutes", seconds / 60.0);
  } else if (seconds < 2.0 * 86400.0) {
    std::snprintf(buf, sizeof buf, "%.1f hours", seconds / 3600.0);
  } else {
    std::snprintf(buf, sizeof buf, "%.0f days", seconds / 86400.0);
  }
  return buf;
}

std::string scenes_dir() {
  if (const char* env = std::getenv("CLOTHSOC_SCENES_DIR")) {
    return env;
  }
  return CLOTHSOC_SCENES_DIR;
}

struct RunArgs {
  std::string scene = "paper";
  std::optional<int> mesh, iterations, substeps, frames;
  std::string kernel;
  int threads = 1;
  bool native = false;
  std::string dump;
  std::string dump_frames;
  bool quiet = false;
  // The SoC path.
  bool poll = false, no_dmi = false, at = false, no_trains = false;
  double quantum_ns = 1000.0;
  std::optional<int> max_mesh; // default: the run's mesh
  std::string variant = "paper";
  bool variant_given = false; // --variant on the command line (else chosen for the scene)
  std::vector<std::string> ops;
  bool cycle_accurate = false;
  double clock_ns = 10.0;
  std::string vcd;
  std::string vcd_level = "bus";
  std::string vcd_window;
  double vcd_limit_mb = 100.0;
  std::string report;
  std::string out; // DIR: the report as DIR/run.csv (+ -phases, .json)
  bool timing_only = false;
  bool verbose = false;
  bool keep_going = false; // a non-finite state exits 0 (with the warning), not 3
};

int usage_error(const CLI::App& app, const std::string& message);

std::string tool_version() {
  return std::string("clothsim ") + CLOTHSOC_VERSION + " (SystemC " + sc_core::sc_release() + ")";
}

// Refuses, before simulating, a report whose files (CSV, -phases CSV, JSON)
// cannot be written. Throws std::runtime_error naming the path.
void check_report_paths(const std::string& csv) {
  for (const std::string& path : {csv, clothsoc::tb::phases_path(csv), clothsoc::tb::json_path(csv)}) {
    clothsoc::tb::check_writable(path);
  }
}

struct SweepArgs {
  std::string variants;        // comma-separated; empty: all
  std::string scene = "paper"; // NAME (scenes/NAME.json) or a scene file
  std::string meshes = "32:1024";
  std::optional<int> iterations; // default: 1 for the paper's scene, a textbook scene's own
  std::string extra;             // MESH@ITERATIONS,...
  std::string report;            // CSV (+ -phases, -native, .json)
  std::string out;               // DIR: DIR/sweep.csv ... and DIR/latency.png
  std::string plot;              // PNG
  std::string traces;            // DIR for the VCDs of the points at --trace-mesh
  std::string trace_mesh = "32"; // meshes traced at --vcd-level: a list, or "all"
  bool phase_traces = false;     // every other point at the phase level
  double traces_budget_mb = 1000.0;
  std::string vcd_level = "bus";
  bool no_native = false;
  bool timing_only = false;
  std::vector<std::string> ops;
  bool quiet = false;
  double clock_ns = 10.0;
  bool verbose = false;
  bool keep_going = false; // a point whose state became non-finite exits 0 (with the warning), not 3
};

std::string scripts_dir() {
  if (const char* env = std::getenv("CLOTHSOC_SCRIPTS_DIR")) {
    return env;
  }
  return CLOTHSOC_SCRIPTS_DIR;
}

using clothsoc::tb::run_program;

constexpr const char* kPython = "/usr/bin/python3";

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

void print_sweep_table(const std::vector<clothsoc::tb::SweepPoint>& points,
                       const std::vector<clothsoc::tb::NativeTiming>& native) {
  // kernel_ms: ap_start to ap_done (the paper's figure); frame_ms: the host's
  // whole frame, with its transfers (what an application waits for). Units in
  // the names as in the CSV (tb/report.hpp); diff is in percent.
  std::printf("%-12s %6s %5s %13s %12s %12s %12s %8s %5s %8s %5s %5s %8s %10s\n", "variant", "mesh", "iters",
              "kernel_cycles", "kernel_ms", "frame_ms", "published_ms", "diff", "fits", "bram18k", "uram", "dsp",
              "wall_s", "ref_max_m");
  for (const auto& p : points) {
    const double ms = p.kernel_ms();
    const double pub = p.published_ms();
    char diff[32] = "-";
    char pubs[32] = "-";
    if (pub > 0.0) {
      std::snprintf(diff, sizeof diff, "%+.2f%%", 100.0 * (ms - pub) / pub);
      std::snprintf(pubs, sizeof pubs, "%.3f", pub);
    }
    char ref[32] = "-";
    if (std::isfinite(p.ref_max_distance)) {
      std::snprintf(ref, sizeof ref, "%.3g", p.ref_max_distance);
    }
    std::printf("%-12s %6u %5u %13llu %12.4f %12.4f %12s %8s %5s %8llu %5llu %5u %8.3f %10s\n", p.variant.c_str(),
                p.mesh, p.iterations, static_cast<unsigned long long>(p.kernel_cycles), ms, p.frame_ms(), pubs, diff,
                p.fits ? "yes" : "no", static_cast<unsigned long long>(p.bram18k),
                static_cast<unsigned long long>(p.uram), p.dsp, p.wall_s, ref);
  }
  for (const auto& p : points) {
    if (!p.fits) {
      std::printf("%s at %ux%u does not fit: %s\n", p.variant.c_str(), p.mesh, p.mesh, p.shortfall.c_str());
    }
  }
  if (!native.empty()) {
    std::printf("\nthe native kernel on this CPU, the same work (median frame):\n%-10s %6s %5s %7s %12s %12s\n",
                "kernel", "mesh", "iters", "threads", "ms_per_frame", "published_c++_ms");
    for (const auto& t : native) {
      double cpp = 0.0;
      for (const auto& f : clothsoc::tb::published_figures()) {
        if (t.kernel == "reference" && f.mesh == t.mesh && f.iterations == t.iterations) {
          cpp = f.cpp_ms;
        }
      }
      char cpps[32] = "-";
      if (cpp > 0.0) {
        std::snprintf(cpps, sizeof cpps, "%.3f", cpp);
      }
      std::printf("%-10s %6u %5u %7d %12.4f %12s\n", t.kernel.c_str(), t.mesh, t.iterations, t.threads, t.ms_per_frame,
                  cpps);
    }
  }
}

// The host writes the scene's time step, relaxation (BIAS) and rest lengths
// (CONSTRAINT_TWO, CONSTRAINT_DIA) into the accelerator's float32 registers,
// which must hold finite positive numbers, and its tolerance and sleep speed,
// finite and not negative: the conditions of Accelerator::check
// (model/accel/accelerator.cpp), which otherwise ends the first frame with
// ERROR bad argument. A scene can be valid and still miss them (a finite
// 'size' whose diagonal rest length overflows float32): refused before
// anything is simulated, naming the key. Empty when the registers hold it.
std::string register_refusal(const clothsoc::kernel::Scene& scene) {
  const clothsoc::kernel::RestLengths rest = clothsoc::kernel::rest_lengths(scene);
  const auto number = [](float v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
    return std::string(buf);
  };
  const auto positive = [](float v) { return std::isfinite(v) && v > 0.0f; };
  // "'KEY' VALUE[ gives DETAIL], which the accelerator's REG register cannot take: ..."
  const auto refusal = [&](const std::string& key, float value, const std::string& detail, const char* reg,
                           const char* need) {
    return "scene '" + scene.name + "': '" + key + "' " + number(value) + (detail.empty() ? "" : " gives " + detail) +
           ", which the accelerator's " + reg + " register cannot take: it holds a " + need + " float32; change '" +
           key + "', or run with --native";
  };
  const std::string mesh = " on the " + std::to_string(scene.n) + "x" + std::to_string(scene.n) + " mesh";
  if (!positive(scene.dt)) {
    return refusal("dt", scene.dt, "", "TIME_STEP", "finite positive");
  }
  if (!positive(scene.relaxation)) {
    return refusal("relaxation", scene.relaxation, "", "BIAS", "finite positive");
  }
  if (!positive(rest.edge)) {
    return refusal("size", scene.size, "an edge rest length of " + number(rest.edge) + mesh, "CONSTRAINT_TWO",
                   "finite positive");
  }
  if (!positive(rest.diagonal)) {
    return refusal("size", scene.size, "a diagonal rest length of " + number(rest.diagonal) + mesh, "CONSTRAINT_DIA",
                   "finite positive");
  }
  if (!std::isfinite(scene.tolerance) || scene.tolerance < 0.0f) {
    return refusal("tolerance", scene.tolerance, "", "TOLERANCE", "finite, not negative,");
  }
  if (!std::isfinite(scene.sleep_speed) || scene.sleep_speed < 0.0f) {
    return refusal("sleep_speed", scene.sleep_speed, "", "SLEEP_SPEED", "finite, not negative,");
  }
  return {};
}

// The names a misspelt one is compared with.
std::vector<std::string> option_names(const CLI::App& cmd) {
  std::vector<std::string> names;
  for (const CLI::Option* o : cmd.get_options()) {
    for (const std::string& l : o->get_lnames()) {
      names.push_back("--" + l);
    }
    for (const std::string& sh : o->get_snames()) {
      names.push_back("-" + sh);
    }
  }
  return names;
}

// A variant as given (NAME or NAME:PARAMETER) against the registry's names,
// keeping the parameter: 'streming:4' -> 'streaming:4'.
std::string variant_suggestion(const std::string& given) {
  std::vector<std::string> names;
  for (const auto& v : clothsoc::hls::variant_list()) {
    names.push_back(v.name.substr(0, v.name.find(':')));
  }
  const std::size_t colon = given.find(':');
  const std::string base = given.substr(0, colon);
  const std::optional<std::string> c = clothsoc::tb::closest(base, names);
  return c ? "; did you mean '" + *c + (colon == std::string::npos ? "" : given.substr(colon)) + "'?" : "";
}

// Runs `check`; an E it throws gets suggest() appended (the suggestion is only
// looked for when the check fails: a scene's needs the scenes folder listed).
template <class E = std::invalid_argument, class S, class F> auto suggesting(S&& suggest, F&& check) {
  try {
    return check();
  } catch (const E& e) {
    const std::string suggestion = suggest();
    if (suggestion.empty()) {
      throw;
    }
    throw E(e.what() + suggestion);
  }
}

// CLI11's "The following arguments were not expected: ..." as one line that
// names the unknown option or command and the one it most likely meant.
std::string unexpected_arguments(const CLI::App& app, const CLI::App* run_cmd, const CLI::App* sweep_cmd,
                                 const std::string& fallback) {
  for (const CLI::App* cmd : {run_cmd, sweep_cmd, &app}) {
    if (cmd != &app && !cmd->parsed()) {
      continue;
    }
    for (const std::string& x : cmd->remaining()) {
      if (x.starts_with("-")) {
        const std::string word = x.substr(0, x.find('='));
        return "unknown option '" + word + "'" + clothsoc::tb::did_you_mean(word, option_names(*cmd));
      }
      if (cmd == &app) {
        return "unknown command '" + x + "'" + clothsoc::tb::did_you_mean(x, {"run", "sweep"});
      }
    }
  }
  return fallback;
}

int sweep(const CLI::App& app, const SweepArgs& a) {
  const auto t_start = std::chrono::steady_clock::now();
  clothsoc::tb::SweepOptions opt;
  try {
    // The points run this scene at their own mesh and iterations.
    opt.scene = suggesting<clothsoc::kernel::SceneError>(
        [&] {
          std::error_code ec;
          return clothsoc::tb::did_you_mean(a.scene, clothsoc::kernel::scene_names(scenes_dir(), ec));
        },
        [&] { return clothsoc::kernel::load_scene(a.scene, scenes_dir()); });
    const bool textbook = opt.scene->model == clothsoc::kernel::Model::Textbook;
    const clothsoc::hls::Datapath datapath = clothsoc::hls::Datapath::of(*opt.scene);
    if (a.variants.empty()) {
      // The default sweep's variants for the paper's scene; every variant that
      // carries a textbook scene's datapath for it.
      const std::vector<std::string> carrying = clothsoc::hls::variants_carrying(datapath);
      for (const auto& v : clothsoc::hls::variant_list()) {
        if (textbook ? std::find(carrying.begin(), carrying.end(), v.name) != carrying.end() &&
                           clothsoc::hls::build_refusal(*clothsoc::tb::make_design(v.name, *opt.scene),
                                                        opt.scene->sleeps(), false)
                               .empty()
                     : v.in_default_sweep) {
          opt.variants.push_back(v.name);
        }
      }
      if (opt.variants.empty()) {
        throw std::invalid_argument("--scene " + a.scene + ": no variant carries its datapath (" + datapath.describe() +
                                    (opt.scene->sleeps() ? ", sleeping" : "") + "); run it with clothsim run --native");
      }
    } else {
      opt.variants = split_list(a.variants);
      for (const std::string& v : opt.variants) {
        (void)named("--variants", [&] {
          return suggesting([&] { return variant_suggestion(v); }, [&] { return clothsoc::hls::make_variant(v); });
        }); // names the known variants
        if (const std::string why = clothsoc::tb::design_refusal(v, *opt.scene); !why.empty()) {
          throw std::invalid_argument("--variants: " + why);
        }
        if (const std::string why =
                clothsoc::hls::build_refusal(*clothsoc::tb::make_design(v, *opt.scene), opt.scene->sleeps(), false);
            !why.empty()) {
          throw std::invalid_argument("--variants: " + why);
        }
      }
    }
    opt.meshes = named("--mesh", [&] { return clothsoc::tb::parse_mesh_list(a.meshes); });
    opt.iterations = static_cast<std::uint32_t>(a.iterations ? *a.iterations : textbook ? opt.scene->iterations : 1);
    if (!a.extra.empty()) {
      opt.extra = named("--extra", [&] { return clothsoc::tb::parse_extra_points(a.extra); });
    }
    for (const std::uint32_t n : opt.meshes) {
      if (const std::string ddr = ddr_refusal("--mesh", n); !ddr.empty()) {
        throw std::invalid_argument(ddr);
      }
    }
    for (const auto& [n, iterations] : opt.extra) {
      if (const std::string ddr = ddr_refusal("--extra mesh", n); !ddr.empty()) {
        throw std::invalid_argument(ddr);
      }
    }
    // Each point must be one the accelerator's registers can take.
    for (const auto& [n, iterations] : clothsoc::tb::sweep_points(opt)) {
      clothsoc::kernel::Scene point = *opt.scene;
      point.n = static_cast<int>(n);
      point.iterations = static_cast<int>(iterations);
      clothsoc::kernel::validate_scene(point, "the sweep's point " + std::to_string(n) + "@" +
                                                  std::to_string(iterations) + " of scene '" + opt.scene->name + "'");
      if (const std::string regs = register_refusal(point); !regs.empty()) {
        throw std::invalid_argument(regs);
      }
    }
    check_op_overrides(a.ops);
    auto ops = clothsoc::hls::OperatorTable::vitis_ultrascale_plus();
    for (const std::string& o : a.ops) {
      named("--op", [&] { ops.apply_override(o); });
    }
    opt.op_overrides = a.ops;
    opt.clock_ns = a.clock_ns;
    opt.trace.level = clothsoc::tb::parse_trace_level(a.vcd_level);
    if (opt.trace.level == clothsoc::tb::TraceLevel::Cycle) {
      throw std::invalid_argument("--vcd-level cycle needs the cycle-stepped mode, which the sweep does not use: "
                                  "trace one point with clothsim run --cycle-accurate --vcd-level cycle");
    }
    if (a.trace_mesh == "all") {
      opt.trace_meshes = opt.meshes;
    } else {
      opt.trace_meshes = named("--trace-mesh", [&] { return clothsoc::tb::parse_mesh_list(a.trace_mesh); });
    }
    opt.phase_traces = a.phase_traces;
    if (!(a.traces_budget_mb > 0.0) || !std::isfinite(a.traces_budget_mb)) {
      throw std::invalid_argument("--traces-budget must be a positive number of MB");
    }
    if (!a.traces.empty()) {
      // The bus-level traces are each capped at --vcd-limit's default (100 MB):
      // their worst case must fit the budget before anything is simulated.
      std::size_t bus = 0;
      for (const auto& [mesh, iterations] : clothsoc::tb::sweep_points(opt)) {
        if (const auto level = clothsoc::tb::traced_level(opt, mesh, iterations);
            level && *level != clothsoc::tb::TraceLevel::Phase) {
          bus += opt.variants.size();
        }
      }
      const double worst_mb = static_cast<double>(bus) * static_cast<double>(opt.trace.limit_bytes) / 1e6;
      if (worst_mb > a.traces_budget_mb) {
        throw std::invalid_argument(
            "--trace-mesh " + a.trace_mesh + ": " + std::to_string(bus) + " bus-level traces of up to " +
            std::to_string(static_cast<long long>(opt.trace.limit_bytes / 1000000)) + " MB each may take " +
            std::to_string(static_cast<long long>(worst_mb)) + " MB, over the --traces-budget of " +
            std::to_string(static_cast<long long>(a.traces_budget_mb)) +
            " MB; trace fewer meshes at the bus level (--phase-traces for the others)");
      }
    }
    opt.progress = !a.quiet;
    opt.timing_only = a.timing_only;
    opt.verbose = a.verbose;
  } catch (const clothsoc::kernel::SceneError& e) {
    return usage_error(app, e.what());
  } catch (const std::invalid_argument& e) {
    return usage_error(app, e.what());
  }
  std::string report = a.report;
  std::string plot = a.plot;
  // Everything the sweep will write is checked before it simulates.
  try {
    if (!a.out.empty()) {
      std::filesystem::create_directories(a.out);
      if (report.empty()) {
        report = a.out + "/sweep.csv";
      }
      if (plot.empty()) {
        plot = a.out + "/latency.png";
      }
    }
    if (!report.empty()) {
      for (const std::string& path : clothsoc::tb::sweep_report_paths(report)) {
        clothsoc::tb::check_writable(path);
      }
    }
    if (!plot.empty()) {
      if (report.empty()) {
        throw std::runtime_error("--plot draws the JSON report: give --report or --out too");
      }
      clothsoc::tb::check_writable(plot, "plot");
      const std::string script = scripts_dir() + "/plot_sweep.py";
      if (!std::filesystem::exists(script)) {
        throw std::runtime_error("the plot script " + script + " is missing (set CLOTHSOC_SCRIPTS_DIR)");
      }
      if (run_program({kPython, "-c", "import matplotlib"}, true) != 0) {
        throw std::runtime_error(std::string("cannot plot: ") + kPython +
                                 " with matplotlib is needed (apt-get install python3-matplotlib; "
                                 "scripts/bootstrap.sh installs it)");
      }
    }
    if (!a.traces.empty()) {
      std::filesystem::create_directories(a.traces);
      opt.traces_dir = a.traces;
      for (const std::string& v : opt.variants) {
        for (const auto& [mesh, iterations] : clothsoc::tb::sweep_points(opt)) {
          if (clothsoc::tb::traced_level(opt, mesh, iterations)) {
            clothsoc::tb::check_trace_path(clothsoc::tb::trace_path(opt, v, mesh, iterations));
          }
        }
      }
      clothsoc::tb::check_writable(a.traces + "/index.csv", "trace index");
    }
  } catch (const std::exception& e) {
    clothsoc::tb::print_error(e);
    return 1;
  }
  try {
    // The points' traces and the report: one set, all written or none.
    clothsoc::tb::OutputSet outputs;
    const auto points = clothsoc::tb::run_sweep(opt);
    std::vector<clothsoc::tb::NativeTiming> native;
    if (!a.no_native) {
      std::vector<int> threads = {1};
      const int hw = static_cast<int>(std::thread::hardware_concurrency());
      if (hw > 1) {
        threads.push_back(hw);
      }
      native = clothsoc::tb::time_native(opt, threads);
    }
    if (!a.quiet) {
      print_sweep_table(points, native);
    }
    if (!report.empty()) {
      clothsoc::tb::write_sweep_report(report, points, native, tool_version(), opt.scene->name, opt.scene->substeps);
    }
    if (opt.traces_dir) {
      // Which file is which point: its level, its kernel latency, its size.
      std::ostringstream index;
      index << "file,variant,mesh,iterations,level,kernel_cycles,kernel_ms,bytes\n";
      for (const auto& p : points) {
        if (!p.trace.empty()) {
          index << std::filesystem::path(p.trace).filename().string() << "," << p.variant << "," << p.mesh << ","
                << p.iterations << "," << p.trace_level << "," << p.kernel_cycles << "," << p.kernel_ms() << ","
                << p.trace_bytes << "\n";
        }
      }
      clothsoc::tb::PendingFile file(*opt.traces_dir + "/index.csv", "trace index");
      file.write(index.str());
      file.commit(); // into the set
    }
    outputs.commit(); // before the plot, which reads the JSON report
    if (!report.empty()) {
      if (!a.quiet) {
        std::printf("\nreport:");
        for (const std::string& path : clothsoc::tb::sweep_report_paths(report)) {
          std::printf(" %s", path.c_str());
        }
        std::printf("\n");
      }
    }
    if (!plot.empty()) {
      const int rc =
          run_program({kPython, scripts_dir() + "/plot_sweep.py", clothsoc::tb::json_path(report), plot}, false);
      if (rc != 0) {
        throw std::runtime_error("the plot failed (" + scripts_dir() + "/plot_sweep.py exited with " +
                                 std::to_string(rc) + "); the reports are written");
      }
      if (!a.quiet) {
        std::printf("plot: %s\n", plot.c_str());
      }
    }
    if (!a.quiet) {
      std::vector<std::string> traces;
      std::size_t bus = 0;
      std::uint64_t bytes = 0;
      for (const auto& p : points) {
        if (!p.trace.empty()) {
          traces.push_back(p.trace);
          bus += p.trace_level == "phase" ? 0 : 1;
          bytes += p.trace_bytes;
        }
      }
      if (!traces.empty()) {
        std::printf("traces: %zu (%zu at the bus level, %zu at the phase level), %.1f MB in all (budget %.0f MB), each "
                    "with a GTKWave save file beside it; which is which: %s/index.csv; open one with: gtkwave %s\n",
                    traces.size(), bus, traces.size() - bus, static_cast<double>(bytes) / 1e6, a.traces_budget_mb,
                    opt.traces_dir->c_str(), (traces.front().substr(0, traces.front().size() - 4) + ".gtkw").c_str());
      }
      std::printf("%zu points in %.1f s\n", points.size(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
    }
    // As for run: the reports are written (the evidence), then the status says it.
    std::size_t bad = 0;
    const clothsoc::tb::SweepPoint* first_bad = nullptr;
    for (const auto& p : points) {
      if (p.non_finite_frame >= 0) {
        bad += 1;
        first_bad = first_bad != nullptr ? first_bad : &p;
      }
    }
    if (first_bad != nullptr) {
      std::fprintf(stderr,
                   "clothsim: %s: the state of %zu point(s) became non-finite, first %s at %ux%u x%u in frame %lld "
                   "at vertex %lld (non_finite_frame in the report; %s)\n",
                   a.keep_going ? "warning" : "error", bad, first_bad->variant.c_str(), first_bad->mesh,
                   first_bad->mesh, first_bad->iterations, static_cast<long long>(first_bad->non_finite_frame),
                   static_cast<long long>(first_bad->non_finite_vertex),
                   a.keep_going ? "--keep-going: status 0" : "--keep-going exits 0");
      if (!a.keep_going) {
        return kNonFinite;
      }
    }
  } catch (const std::exception& e) {
    clothsoc::tb::print_error(e);
    return 1;
  }
  return 0;
}

// The main job's error figure for drape-64x1: natively at 64x64 over its 300
// frames (what every design carrying it computes, bit for bit: soc_textbook_test).
int drape_error() {
  try {
    clothsoc::tb::NativeRunOptions opt;
    opt.scene = clothsoc::kernel::load_scene("drape-64x1", scenes_dir());
    opt.scene.n = 64;
    clothsoc::kernel::validate_scene(opt.scene, "drape-64x1 at 64x64");
    opt.frames = opt.scene.frames;
    const clothsoc::tb::NativeRunResult r = clothsoc::tb::run_native(opt);
    std::printf("its error, natively at 64x64 over %d frames (every design above computes the same bits): stretch "
                "mean %.4f%%, time-averaged max %.4f%%, max %.4f%% (targets 0.3 %% and 4 %%); %.1f ms a frame on "
                "this CPU (kernel %s)\n",
                r.frames, 100 * r.run.mean_stretch(), 100 * r.run.mean_max_stretch(), 100 * r.run.max_stretch(),
                r.frames > 0 ? 1e3 * r.wall_seconds / r.frames : 0.0, r.kernel.c_str());
  } catch (const std::exception& e) {
    clothsoc::tb::print_error(e);
    return 1;
  }
  return 0;
}

// One line naming the problem, and where the options are described (the
// command that was being parsed; the whole usage would bury the message).
int usage_error(const CLI::App& app, const std::string& message) {
  std::string command = "clothsim";
  for (const CLI::App* sub : app.get_subcommands()) {
    command += " " + sub->get_name();
  }
  std::cerr << "clothsim: error: " << message << "\nsee '" << command << " --help'\n";
  return kUsageError;
}

void print_summary(const clothsoc::kernel::Scene& scene, const clothsoc::tb::NativeRunResult& r) {
  using clothsoc::kernel::Family;
  const auto& m = r.last;
  std::printf("scene %s (%s model), %dx%d, %d iteration(s) x %d substep(s) per frame, kernel %s\n", scene.name.c_str(),
              clothsoc::kernel::to_string(scene.model).c_str(), scene.n, scene.n, scene.iterations, scene.substeps,
              r.kernel.c_str());
  const double rate = r.wall_seconds > 0.0 ? r.projections / r.wall_seconds : 0.0;
  std::printf("%d frame(s) in %.3f s native: %.3f ms per frame, %.1f M constraint projections per second\n", r.frames,
              r.wall_seconds, r.frames > 0 ? 1e3 * r.wall_seconds / r.frames : 0.0, rate * 1e-6);
  std::printf("last frame: stretch mean/p99/max edges %.4f%%/%.4f%%/%.4f%%, bend %.4f%%/%.4f%%/%.4f%%, "
              "diagonals %.4f%%/%.4f%%/%.4f%%\n",
              100 * m.of(Family::Edge).mean, 100 * m.of(Family::Edge).p99, 100 * m.of(Family::Edge).max,
              100 * m.of(Family::Bend).mean, 100 * m.of(Family::Bend).p99, 100 * m.of(Family::Bend).max,
              100 * m.of(Family::Diagonal).mean, 100 * m.of(Family::Diagonal).p99, 100 * m.of(Family::Diagonal).max);
  // Units as in the report's names (tb/report.hpp); the stretch in percent here, a fraction in the report.
  std::printf("last frame: penetration %.6g m, energy %.6g J/kg (kinetic %.6g + potential %.6g), non-finite vertices "
              "%zu\n",
              m.penetration, m.energy.total, m.energy.kinetic, m.energy.potential, m.non_finite);
  if (r.frames > 0) {
    std::printf("over the run (%d frames): stretch mean %.4f%% (time average over every constraint), "
                "time-averaged max %.4f%%, max %.4f%%; max penetration %.6g m; max energy growth %.4g%% a frame\n",
                r.frames, 100 * r.run.mean_stretch(), 100 * r.run.mean_max_stretch(), 100 * r.run.max_stretch(),
                r.run.max_penetration(), 100 * r.run.max_energy_growth());
  }
  if (scene.cull_collision || scene.tolerance > 0.0f) {
    std::printf("skipped: %llu of %llu solver iterations run (early exit), collision stage in %llu of them\n",
                static_cast<unsigned long long>(r.iterations_run), static_cast<unsigned long long>(r.iterations_asked),
                static_cast<unsigned long long>(r.collisions_run));
  }
  if (scene.sleeps()) {
    std::printf("sleeping: %llu of %llu vertex integrations skipped (%.2f%%)\n",
                static_cast<unsigned long long>(r.integrations_slept),
                static_cast<unsigned long long>(r.integrations_asked),
                r.integrations_asked > 0
                    ? 100.0 * static_cast<double>(r.integrations_slept) / static_cast<double>(r.integrations_asked)
                    : 0.0);
  }
  if (r.first_non_finite_frame >= 0) {
    std::printf("warning: non-finite values first appeared in frame %lld at vertex %lld\n",
                static_cast<long long>(r.first_non_finite_frame), static_cast<long long>(r.first_non_finite_vertex));
  }
}

void print_soc_summary(const clothsoc::kernel::Scene& scene, const std::string& variant,
                       const clothsoc::tb::SocRunResult& r, const clothsoc::tb::SocConfig& soc) {
  const std::string work =
      scene.model == clothsoc::kernel::Model::Textbook
          ? std::to_string(scene.iterations) + " iteration(s) x " + std::to_string(scene.substeps) + " substep(s)"
          : std::to_string(scene.iterations) + " iteration(s)";
  std::printf("scene %s through the SoC, %dx%d, %s per frame, variant %s, kernel %s, %s%s, %s, %s\n",
              scene.name.c_str(), scene.n, scene.n, work.c_str(), variant.c_str(), soc.accelerator.kernel.c_str(),
              soc.host.style == clothsoc::model::TimingStyle::LooselyTimed ? "loosely timed" : "approximately timed",
              soc.accelerator.cycle_accurate ? ", cycle-stepped" : "", soc.host.use_interrupt ? "interrupt" : "polling",
              soc.host.use_dmi ? "DMI" : "bursts");
  if (r.frames.empty()) {
    return;
  }
  const auto& f = r.frames.back();
  const double period_ns = soc.accelerator.clock.to_seconds() * 1e9;
  std::printf("kernel latency (ap_start to ap_done): %llu cycles = %.6f ms at %.0f MHz (host saw %.6f ms); "
              "frame latency with transfers %.6f ms (the last frame's, with the host's read-back of the result; "
              "every frame's: --report)\n",
              static_cast<unsigned long long>(f.kernel_cycles), static_cast<double>(f.kernel_cycles) * period_ns * 1e-6,
              1e3 / period_ns, f.kernel_seen.to_seconds() * 1e3, f.frame_time.to_seconds() * 1e3);
  std::printf("phases of the last frame:");
  for (const auto& p : r.phases) {
    std::printf(" %s %llu", p.name.c_str(), static_cast<unsigned long long>(p.cycles));
  }
  std::printf("\n%zu frame(s) simulated in %.3f s wall; DDR read %llu bytes, written %llu bytes\n", r.frames.size(),
              r.wall_seconds, static_cast<unsigned long long>(r.ddr_bytes_read),
              static_cast<unsigned long long>(r.ddr_bytes_written));
  if (!soc.accelerator.timing_only) {
    std::printf("last frame: penetration %.6g m, energy %.6g J/kg, non-finite vertices %zu\n", r.last.penetration,
                r.last.energy.total, r.last.non_finite);
    if (r.run.frames() > 0) {
      // As a native run's summary: the same frames give the same figures.
      std::printf("over the run (%zu frames): stretch mean %.4f%% (time average over every constraint), "
                  "time-averaged max %.4f%%, max %.4f%%; max penetration %.6g m\n",
                  r.run.frames(), 100 * r.run.mean_stretch(), 100 * r.run.mean_max_stretch(), 100 * r.run.max_stretch(),
                  r.run.max_penetration());
    }
  } else {
    std::printf("timing only: no physics computed (the latency of this scene does not depend on the data)\n");
  }
  if (r.first_non_finite_frame >= 0) {
    std::printf("warning: non-finite values first appeared in frame %lld at vertex %lld\n",
                static_cast<long long>(r.first_non_finite_frame), static_cast<long long>(r.first_non_finite_vertex));
  }
  if (!r.savings.empty()) {
    std::printf("cycles the skips saved in the last frame:");
    for (const auto& [name, cycles] : r.savings) {
      std::printf(" %s %lld", name.c_str(), static_cast<long long>(cycles));
    }
    std::printf("\n");
  }
}

// Why the accelerator `variant` built for `size`x`size` cannot be placed on the
// VU9P (BRAM, URAM, DSP: hls::Resources), with the variants (their default
// parameters) that can at that size; empty when it fits. `mesh` is the run's.
std::string fit_refusal(const std::string& variant, const clothsoc::kernel::Scene& scene, int size,
                        const std::vector<std::string>& op_overrides) {
  const int mesh = scene.n;
  const bool sleep = scene.sleeps();
  auto ops = clothsoc::hls::OperatorTable::vitis_ultrascale_plus();
  for (const std::string& o : op_overrides) {
    ops.apply_override(o);
  }
  const clothsoc::hls::Device device = clothsoc::hls::vu9p();
  // Each design built for the scene's datapath (one that cannot carry it does not count).
  const auto fits = [&](const std::string& name, int n) {
    if (!clothsoc::tb::design_refusal(name, scene).empty()) {
      return false;
    }
    const auto v = clothsoc::tb::make_design(name, scene, ops);
    return (!sleep || v->can_sleep()) && v->resources(static_cast<std::uint32_t>(n), device, sleep).fits(device);
  };
  const auto chosen = clothsoc::tb::make_design(variant, scene, ops);
  // A design without sleeping hardware is refused before this (hls::build_refusal).
  const bool chosen_sleeps = sleep && chosen->can_sleep();
  const clothsoc::hls::Resources r = chosen->resources(static_cast<std::uint32_t>(size), device, chosen_sleeps);
  if (r.fits(device)) {
    return {};
  }
  const std::string at = std::to_string(size) + "x" + std::to_string(size);
  std::string s = "variant " + chosen->name() + " built for " + at +
                  (chosen_sleeps ? " with its sleeping hardware" : "") + " does not fit the " + device.name + ": " +
                  r.shortfall(device);
  if (size > mesh && fits(variant, mesh)) {
    s += "; built for the run's " + std::to_string(mesh) + "x" + std::to_string(mesh) +
         " it fits: drop --max-mesh or lower it";
    return s;
  }
  std::vector<std::string> others;
  for (const auto& v : clothsoc::hls::variant_list()) {
    if (fits(v.name, size)) {
      others.push_back(v.name);
    }
  }
  if (others.empty()) {
    s += scene.model == clothsoc::kernel::Model::Textbook
             ? "; no variant that carries the scene's datapath fits at " + at +
                   ": run a smaller --mesh (or the scene with --native)"
             : "; no variant fits at " + at + ": run a smaller --mesh";
  } else {
    s += "; at " + at + " these fit (default parameters):";
    for (const std::string& o : others) {
      s += " " + o;
    }
    s += "; choose one with --variant, or run a smaller --mesh";
  }
  return s;
}

int run(const CLI::App& app, RunArgs a) {
  clothsoc::kernel::Scene scene;
  std::set<int> dump_frames;
  try {
    scene = suggesting<clothsoc::kernel::SceneError>(
        [&] {
          std::error_code ec;
          return clothsoc::tb::did_you_mean(a.scene, clothsoc::kernel::scene_names(scenes_dir(), ec));
        },
        [&] { return clothsoc::kernel::load_scene(a.scene, scenes_dir()); });
    std::string origin = a.scene;
    const auto over = [&](const std::optional<int>& v, int& field, const char* flag) {
      if (v) {
        field = *v;
        origin += std::string(" + ") + flag;
      }
    };
    over(a.mesh, scene.n, "--mesh");
    over(a.iterations, scene.iterations, "--iterations");
    over(a.substeps, scene.substeps, "--substeps");
    over(a.frames, scene.frames, "--frames");
    clothsoc::kernel::validate_scene(scene, origin);
    if (!a.kernel.empty()) {
      const auto kernel_suggestion = [&] {
        std::vector<std::string> kernels;
        for (const auto& k : clothsoc::kernel::kernel_list()) {
          kernels.push_back(k.name);
        }
        return clothsoc::tb::did_you_mean(a.kernel, kernels);
      };
      named("--kernel", [&] { suggesting(kernel_suggestion, [&] { clothsoc::kernel::check_kernel_name(a.kernel); }); });
    }
    check_op_overrides(a.ops);
    auto ops = named("--variant", [&] {
      return suggesting([&] { return variant_suggestion(a.variant); },
                        [&] { return clothsoc::hls::make_variant(a.variant)->operators(); });
    });
    for (const std::string& o : a.ops) {
      named("--op", [&] { ops.apply_override(o); });
    }
    if (!a.dump_frames.empty()) {
      dump_frames = named("--dump-frames", [&] { return clothsoc::tb::parse_frame_list(a.dump_frames); });
    }
  } catch (const std::exception& e) {
    return usage_error(app, e.what());
  }
  const int frames = scene.frames;
  std::optional<std::string> dump_path;
  if (!a.dump.empty()) {
    dump_path = a.dump;
    if (dump_frames.empty()) {
      dump_frames.insert(frames); // the final frame unless told otherwise
    }
  } else if (!dump_frames.empty()) {
    return usage_error(app, "--dump-frames needs --dump PATH");
  }
  if (a.native && !a.vcd.empty()) {
    return usage_error(app, "--vcd traces the SoC model: it does not go with --native");
  }
  // Every other option of the SoC model, refused rather than ignored.
  for (const char* soc_only :
       {"--variant", "--op", "--clock", "--cycle-accurate", "--at", "--poll", "--no-dmi", "--no-trains", "--quantum",
        "--max-mesh", "--vcd-level", "--vcd-window", "--vcd-limit"}) {
    if (a.native && app.get_subcommand("run")->count(soc_only) > 0) {
      return usage_error(app, std::string(soc_only) + " is an option of the SoC model: it does not go with --native");
    }
  }
  if (a.timing_only && a.native) {
    return usage_error(app, "--timing-only times the SoC model without the physics: it does not go with --native");
  }
  if (a.timing_only && dump_path) {
    return usage_error(app, "--timing-only computes no physics: there is nothing to --dump");
  }
  clothsoc::tb::TraceOptions trace;
  try {
    trace.level = clothsoc::tb::parse_trace_level(a.vcd_level);
    if (!a.vcd_window.empty()) {
      trace.window = clothsoc::tb::parse_trace_window(a.vcd_window);
    }
  } catch (const std::invalid_argument& e) {
    return usage_error(app, e.what());
  }
  trace.limit_bytes = static_cast<std::uint64_t>(a.vcd_limit_mb * 1e6);
  if (trace.level == clothsoc::tb::TraceLevel::Cycle && !a.vcd.empty() && !a.cycle_accurate) {
    return usage_error(app, "--vcd-level cycle shows the stepped pipelines: add --cycle-accurate");
  }
  try {
    clothsoc::tb::check_dump_frames(dump_frames, frames);
  } catch (const std::invalid_argument& e) {
    return usage_error(app, e.what());
  }
  // The accelerator is built for the run's mesh unless --max-mesh says more;
  // a design that does not fit the device is refused before anything is
  // elaborated or written.
  const int max_mesh = a.max_mesh.value_or(scene.n);
  if (!a.native) {
    if (max_mesh < scene.n) {
      return usage_error(app, "--max-mesh " + std::to_string(max_mesh) + " is smaller than the mesh (" +
                                  std::to_string(scene.n) +
                                  "): the accelerator's buffers must hold it; give --max-mesh " +
                                  std::to_string(scene.n) + " or more, or leave it out");
    }
    // The DDR first: the fit is estimated from the design's loops, which takes
    // long for a mesh far too large.
    const std::string ddr = ddr_refusal(a.mesh ? "--mesh" : "the scene's n =", static_cast<std::uint64_t>(scene.n));
    if (!ddr.empty()) {
      std::cerr << "clothsim: error: " << ddr << "\n";
      return kUsageError;
    }
    if (const std::string regs = register_refusal(scene); !regs.empty()) {
      std::cerr << "clothsim: error: " << regs << "\n";
      return kUsageError;
    }
    // A variant is an architecture; the scene decides its datapath, which the
    // variant carries or refuses, naming what it lacks and the variants that can.
    // Not given, the variant is the paper's design if it carries the scene,
    // else the first design that does.
    if (!a.variant_given && !clothsoc::tb::design_refusal(a.variant, scene).empty()) {
      const auto can = clothsoc::hls::variants_carrying(clothsoc::hls::Datapath::of(scene));
      if (!can.empty()) {
        a.variant = can.front();
      }
    }
    if (const std::string why = clothsoc::tb::design_refusal(a.variant, scene); !why.empty()) {
      std::cerr << "clothsim: error: " << why << "\n";
      return kUsageError;
    }
    // Through the SoC a textbook frame runs the kernel of its order.
    if (scene.model == clothsoc::kernel::Model::Textbook && !a.kernel.empty() &&
        a.kernel != clothsoc::kernel::default_kernel(scene)) {
      return usage_error(
          app, "--kernel " + a.kernel + ": through the SoC a textbook scene runs the kernel of its order (" +
                   clothsoc::kernel::default_kernel(scene) + "); set the scene's solver instead, or run with --native");
    }
    // What the accelerator would refuse at elaboration (status 1 there), refused
    // before anything is built, in its words.
    const std::string build =
        clothsoc::hls::build_refusal(*clothsoc::tb::make_design(a.variant, scene), scene.sleeps(), a.at);
    if (!build.empty()) {
      std::cerr << "clothsim: error: " << build << "\n";
      return kUsageError;
    }
    const std::string refusal = fit_refusal(a.variant, scene, max_mesh, a.ops);
    if (!refusal.empty()) {
      std::cerr << "clothsim: error: " << refusal << "\n";
      return kUsageError;
    }
  }
  if (const std::string memory = memory_refusal(static_cast<std::uint64_t>(scene.n)); !memory.empty()) {
    std::cerr << "clothsim: error: " << memory << "\n";
    return kUsageError;
  }
  std::string report_path = a.report;
  if (!a.out.empty() && report_path.empty()) {
    report_path = a.out + "/run.csv";
  }
  // The outputs are one set, which cannot hold two files for one path: refused
  // here rather than after the run.
  {
    std::vector<std::pair<std::string, std::string>> outputs; // option, file
    if (dump_path) {
      outputs.emplace_back("--dump", *dump_path);
    }
    if (!report_path.empty()) {
      const char* opt = a.report.empty() ? "--out" : "--report";
      for (const std::string& f :
           {report_path, clothsoc::tb::phases_path(report_path), clothsoc::tb::json_path(report_path)}) {
        outputs.emplace_back(opt, f);
      }
    }
    if (!a.vcd.empty() && !a.native) {
      const std::string base = clothsoc::tb::vcd_base(a.vcd);
      outputs.emplace_back("--vcd", base + ".vcd");
      outputs.emplace_back("--vcd", base + ".gtkw");
      outputs.emplace_back("--vcd", base + ".phases.txt");
    }
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        const auto same = std::filesystem::absolute(outputs[i].second).lexically_normal() ==
                          std::filesystem::absolute(outputs[j].second).lexically_normal();
        if (same) {
          return usage_error(app, outputs[j].first + " and " + outputs[i].first + " both write '" + outputs[i].second +
                                      "': give each output its own path");
        }
      }
    }
  }
  if (!report_path.empty()) {
    try {
      if (!a.out.empty()) {
        std::filesystem::create_directories(a.out);
      }
      check_report_paths(report_path);
    } catch (const std::exception& e) {
      clothsoc::tb::print_error(e);
      return 1;
    }
  }
  const std::string kernel = !a.kernel.empty() ? a.kernel
                             : a.native || scene.model == clothsoc::kernel::Model::Textbook
                                 ? clothsoc::kernel::default_kernel(scene)
                                 : clothsoc::hls::make_variant(a.variant)->functional_kernel();
  const Estimate est = estimate_run(scene, a.native, a.timing_only, a.cycle_accurate, kernel, a.threads, a.variant);
  if (!a.quiet) {
    if (est.seconds > 60.0) {
      std::string how = est.projections_per_second > 0.0
                            ? "kernel " + kernel + " at about " +
                                  std::to_string(static_cast<long long>(est.projections_per_second * 1e-6)) +
                                  " M constraint projections per second"
                            : "timing only";
      if (est.stepped_cycles > 0.0) {
        how += ", and " + std::to_string(static_cast<long long>(est.stepped_cycles * 1e-6)) +
               " M kernel cycles stepped at about 10 M a second";
      }
      std::fprintf(stderr,
                   "clothsim: note: this run is estimated to take about %s (%d frame(s) of %dx%d, %d iteration(s) x "
                   "%d substep(s); %s; a rough estimate from this project's machine)\n",
                   format_duration(est.seconds).c_str(), scene.frames, scene.n, scene.n, scene.iterations,
                   scene.substeps, how.c_str());
    }
  }
  // The first frame (counted from 1) and vertex whose state became non-finite; -1: none.
  long long bad_frame = -1, bad_vertex = -1;
  clothsoc::tb::RunReport report;
  report.tool = tool_version();
  report.scene = scene.name;
  report.n = scene.n;
  report.iterations = scene.iterations;
  report.substeps = scene.substeps;
  try {
    // The dump, the trace and the report: one set, all written or none.
    clothsoc::tb::OutputSet outputs;
    if (a.native) {
      clothsoc::tb::NativeRunOptions opt;
      opt.scene = scene;
      opt.kernel = a.kernel;
      opt.frames = frames;
      opt.threads = a.threads;
      opt.dump_path = dump_path;
      opt.dump_frames = dump_frames;
      opt.quiet = a.quiet;
      opt.per_frame = !report_path.empty();
      opt.metrics = !a.quiet; // print_summary's; --quiet without a report computes none
      opt.progress = !a.quiet;
      opt.estimated_seconds = est.seconds;
      clothsoc::tb::NativeRunResult r = clothsoc::tb::run_native(opt);
      if (!a.quiet) {
        print_summary(scene, r);
      }
      // Found with or without the metrics (a quiet run without a report computes none).
      if (r.first_non_finite_frame >= 0) {
        bad_frame = static_cast<long long>(r.first_non_finite_frame);
        bad_vertex = static_cast<long long>(r.first_non_finite_vertex);
      }
      report.mode = "native";
      report.kernel = r.kernel;
      report.frames = std::move(r.per_frame);
    } else {
      clothsoc::tb::SocRunOptions opt;
      opt.scene = scene;
      opt.variant = a.variant;
      opt.op_overrides = a.ops;
      opt.frames = frames;
      opt.dump_path = dump_path;
      opt.dump_frames = dump_frames;
      opt.soc.accelerator.kernel = kernel;
      opt.soc.accelerator.max_resolution = static_cast<std::uint32_t>(max_mesh);
      opt.soc.accelerator.cycle_accurate = a.cycle_accurate;
      opt.soc.accelerator.timing_only = a.timing_only;
      opt.soc.accelerator.clock = sc_core::sc_time(a.clock_ns, sc_core::SC_NS);
      if (!a.vcd.empty()) {
        opt.vcd_path = a.vcd;
        opt.trace = trace;
      }
      const auto style =
          a.at ? clothsoc::model::TimingStyle::ApproximatelyTimed : clothsoc::model::TimingStyle::LooselyTimed;
      opt.soc.accelerator.style = style;
      opt.soc.host.style = style;
      opt.soc.host.use_interrupt = !a.poll;
      opt.soc.host.use_dmi = !a.no_dmi;
      opt.soc.trains = !a.no_trains;
      opt.soc.host.quantum = sc_core::sc_time(a.quantum_ns, sc_core::SC_NS);
      opt.per_frame = !report_path.empty();
      opt.metrics = !a.quiet; // the run summary's stretch
      opt.progress = !a.quiet;
      opt.estimated_seconds = est.seconds;
      clothsoc::tb::SocRunResult r = clothsoc::tb::run_soc(opt);
      if (!a.quiet) {
        print_soc_summary(scene, opt.variant, r, opt.soc);
      }
      if (r.first_non_finite_frame >= 0) {
        bad_frame = static_cast<long long>(r.first_non_finite_frame);
        bad_vertex = static_cast<long long>(r.first_non_finite_vertex);
      }
      report.mode = "soc";
      report.kernel = opt.soc.accelerator.kernel;
      report.variant = opt.variant;
      report.clock_ns = a.clock_ns;
      report.frames = std::move(r.per_frame);
    }
    if (!report_path.empty()) {
      clothsoc::tb::write_run_report(report_path, report);
    }
    outputs.commit();
    if (dump_path && !a.quiet) {
      std::printf("dump: %zu frame(s) written to %s\n", dump_frames.size(), dump_path->c_str());
    }
    if (!report_path.empty() && !a.quiet) {
      std::printf("report: %s, %s and %s (per frame: cycles, times, metrics; per phase)\n", report_path.c_str(),
                  clothsoc::tb::phases_path(report_path).c_str(), clothsoc::tb::json_path(report_path).c_str());
    }
    if (!a.native && !a.vcd.empty() && !a.quiet) {
      const std::string gtkw = clothsoc::tb::vcd_base(a.vcd) + ".gtkw";
      std::printf("trace: %s, with its GTKWave save file %s (open it with: gtkwave %s)\n", a.vcd.c_str(), gtkw.c_str(),
                  gtkw.c_str());
    }
  } catch (const std::invalid_argument& e) {
    return usage_error(app, e.what());
  } catch (const std::exception& e) {
    clothsoc::tb::print_error(e);
    return 1;
  }
  if (bad_frame >= 0 && !a.keep_going) {
    std::fprintf(stderr,
                 "clothsim: error: the state became non-finite in frame %lld at vertex %lld (the outputs asked for "
                 "are written; --keep-going exits 0)\n",
                 bad_frame, bad_vertex);
    return kNonFinite;
  }
  return 0;
}

} // namespace

int sc_main(int argc, char* argv[]) {
  CLI::App app{"clothsim: SystemC TLM-2.0 model of a PBD cloth accelerator SoC"};
  app.set_version_flag("--version", tool_version());
  bool list_scenes = false;
  bool list_kernels = false;
  app.add_flag("--list-scenes", list_scenes, "list the scenes in the scenes folder and exit");
  app.add_flag("--list-kernels", list_kernels, "list the functional kernels and exit");
  bool list_variants = false;
  app.add_flag("--list-variants", list_variants, "list the accelerator's kernel variants and exit");

  RunArgs a;
  CLI::App* run_cmd = app.add_subcommand("run", "run a scene frame by frame");
  run_cmd->add_flag("--native", a.native, "run the kernel natively on this CPU (default: through the SoC model)");
  run_cmd->add_option("--scene", a.scene, "scene name (scenes/NAME.json) or path to a scene file")
      ->capture_default_str();
  run_cmd->add_option("--mesh", a.mesh, "vertices per side N (overrides the scene's n)")->check(CLI::Range(2, 46340));
  run_cmd->add_option("--iterations", a.iterations, "solver iterations per step (overrides the scene)")
      ->check(CLI::Range(0, clothsoc::kernel::kMaxIterations));
  run_cmd->add_option("--substeps", a.substeps, "steps per frame (overrides the scene; 1 in the reference model)")
      ->check(CLI::Range(1, clothsoc::kernel::kMaxSubsteps));
  run_cmd->add_option("--frames", a.frames, "frames to run (overrides the scene)")->check(CLI::Range(0, 1000000000));
  run_cmd->add_option("--kernel", a.kernel, "functional kernel (see --list-kernels); default: the scene's own");
  run_cmd->add_option("--threads", a.threads, "threads for the kernels that use them (results do not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  run_cmd->add_option("--dump", a.dump, "write the listed frames as CSV (frame,index,x,y,z,vx,vy,vz) to PATH");
  run_cmd->add_option("--dump-frames", a.dump_frames, "comma-separated frames to dump; 0 is the initial state")
      ->check(kNoDuplicates);
  run_cmd->add_flag("--quiet,-q", a.quiet, "print nothing but errors (and no status line)");
  run_cmd->add_option("--report", a.report,
                      "write per-frame figures (cycles, simulated and wall times, error metrics) to PATH as CSV, "
                      "PATH-phases (per phase) and PATH.json");
  run_cmd->add_option("--out", a.out, "write the report to DIR/run.csv (and DIR/run-phases.csv, DIR/run.json)");
  run_cmd->add_flag("--poll", a.poll, "SoC: the host polls ap_done instead of waiting for the interrupt");
  run_cmd->add_flag("--no-dmi", a.no_dmi, "SoC: the host moves bulk data in bursts, not through DMI");
  run_cmd->add_flag("--no-trains", a.no_trains,
                    "SoC: every DMA burst a TLM transaction of its own, no burst trains or replayed DDR epochs "
                    "(slower; the same times to the picosecond, docs/bench-soc.md)");
  run_cmd->add_flag("--at", a.at, "SoC: approximately timed bus transactions instead of loosely timed");
  run_cmd->add_option("--quantum", a.quantum_ns, "SoC: the host's temporal-decoupling quantum in ns")
      ->check(kFinite)
      ->check(CLI::Range(0.001, 1e9))
      ->capture_default_str();
  run_cmd
      ->add_option("--max-mesh", a.max_mesh,
                   "SoC: the largest N the accelerator's buffers are built for (default: the run's mesh); a "
                   "design that does not fit the VU9P is refused before simulating")
      ->check(CLI::Range(2, 46340));
  run_cmd
      ->add_option("--variant", a.variant,
                   "SoC: the accelerator's kernel variant (see --list-variants; default: paper, or for a "
                   "scene the paper's design cannot run, the first variant that can)")
      ->capture_default_str();
  run_cmd->add_option("--op", a.ops, "SoC: an operator latency, e.g. --op fdiv=12 (repeatable)");
  run_cmd->add_option("--clock", a.clock_ns, "SoC: the accelerator's clock period in ns (default 10 = 100 MHz)")
      ->check(kFinite)
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  run_cmd->add_option("--vcd", a.vcd, "SoC: write a VCD trace to PATH (traces/README.md lists the signals)");
  run_cmd
      ->add_option("--vcd-level", a.vcd_level,
                   "SoC: what the trace shows: phase (handshake, phase, iteration), bus (+ AXI bursts, DDR, "
                   "busy BRAM ports) or cycle (+ ports cycle by cycle; needs --cycle-accurate)")
      ->capture_default_str();
  run_cmd->add_option("--vcd-window", a.vcd_window,
                      "SoC: trace the bus detail only from FROM to TO microseconds of simulated time (FROM:TO)");
  run_cmd
      ->add_option("--vcd-limit", a.vcd_limit_mb,
                   "SoC: stop the bus detail (with a warning) when the trace reaches this many MB; 0: no limit")
      ->check(kFinite)
      ->check(CLI::Range(0.0, 1e9))
      ->capture_default_str();
  run_cmd->add_flag("--timing-only", a.timing_only,
                    "SoC: time the frames without computing the physics (refused for a scene whose latency "
                    "depends on the data: cull_collision, tolerance, sleep_speed)");
  run_cmd->add_flag("--cycle-accurate", a.cycle_accurate,
                    "SoC: step the pipelines cycle by cycle (slow; same totals as the default closed form)");
  run_cmd->add_flag("--verbose,-v", a.verbose,
                    "on an error or warning, print SystemC's full report (source file, process, simulated time) "
                    "after its one-line message");
  run_cmd->add_flag("--keep-going", a.keep_going,
                    "exit with status 0 when the state becomes non-finite (NaN or infinity; without it: status 3 "
                    "after the outputs are written)");

  SweepArgs sw;
  CLI::App* sweep_cmd = app.add_subcommand(
      "sweep", "kernel latency of every variant at every mesh size (SoC model), the reference kernel timed natively, "
               "reports, plot and traces");
  sweep_cmd
      ->add_option("--variants,--variant", sw.variants,
                   "comma-separated variants (default: every variant of the default sweep, --list-variants)")
      ->check(kNoDuplicates);
  sweep_cmd
      ->add_option("--mesh", sw.meshes,
                   "mesh sizes: LO:HI (powers of two from LO, itself a power of two, to HI) or a comma list")
      ->check(kNoDuplicates)
      ->capture_default_str();
  sweep_cmd
      ->add_option("--scene", sw.scene,
                   "the points' scene: a name (scenes/NAME.json) or a scene file; a textbook scene runs on every "
                   "variant that carries its datapath (default: every one that does)")
      ->capture_default_str();
  sweep_cmd
      ->add_option("--iterations", sw.iterations,
                   "solver iterations per frame, a textbook scene's per step (default: 1 for the paper's scene, a "
                   "textbook scene's own)")
      ->check(CLI::Range(0, 100000));
  sweep_cmd
      ->add_option("--extra", sw.extra,
                   "more points for every variant, MESH@ITERATIONS,... (e.g. 32@96, the paper's 96 iterations)")
      ->check(kNoDuplicates);
  sweep_cmd->add_option("--report", sw.report,
                        "write the report to PATH (CSV) and PATH-phases, PATH-native, PATH.json");
  sweep_cmd->add_option("--out", sw.out, "write the report (DIR/sweep.csv ...) and the plot (DIR/latency.png) to DIR");
  sweep_cmd->add_option("--plot", sw.plot, "draw the latency plot (PNG) from the JSON report");
  sweep_cmd->add_option("--traces", sw.traces,
                        "write a VCD trace of every variant at --trace-mesh to DIR (and DIR/index.csv: which file is "
                        "which point)");
  sweep_cmd
      ->add_option("--trace-mesh", sw.trace_mesh,
                   "the meshes traced at --vcd-level with --traces: a list (32,64 or 32:256) or all")
      ->capture_default_str();
  sweep_cmd->add_flag("--phase-traces", sw.phase_traces,
                      "with --traces: a phase-level trace (handshake, phases, iterations; small at any mesh) of every "
                      "point not traced at --vcd-level");
  sweep_cmd
      ->add_option("--traces-budget", sw.traces_budget_mb,
                   "MB the traces may take at most (the bus-level ones' worst case, at --vcd-limit's 100 MB "
                   "each, is checked before simulating)")
      ->check(CLI::Range(0.001, 1e9))
      ->capture_default_str();
  sweep_cmd->add_option("--vcd-level", sw.vcd_level, "what the traces show: phase or bus")->capture_default_str();
  sweep_cmd->add_flag("--no-native", sw.no_native, "do not time the reference kernel on this CPU");
  sweep_cmd->add_flag("--timing-only", sw.timing_only,
                      "time the points without computing the physics (the paper scene's latency does not depend on "
                      "its data); no distance to the reference then");
  sweep_cmd->add_option("--op", sw.ops, "an operator latency, e.g. --op fdiv=12 (repeatable)");
  sweep_cmd->add_flag("--quiet,-q", sw.quiet, "print nothing but errors (and no status line)");
  sweep_cmd->add_option("--clock", sw.clock_ns, "the accelerator's clock period in ns (the paper's 10 = 100 MHz)")
      ->check(kFinite)
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  sweep_cmd->add_flag("--verbose,-v", sw.verbose,
                      "on an error or warning, print SystemC's full report (source file, process, simulated time) "
                      "after its one-line message; the points' processes too");
  sweep_cmd->add_flag("--keep-going", sw.keep_going,
                      "exit with status 0 when the state of a point becomes non-finite (NaN or infinity; without "
                      "it: status 3 after the reports are written)");
  app.footer("With no subcommand, clothsim runs the paper's sweep: every variant from 32x32 to 1024x1024 at one "
             "iteration and at the paper's 96 iterations at 32x32, with the reference kernel timed natively, the "
             "reports and the plot in out/, a bus-level trace of every variant at 32x32 and a phase-level trace of "
             "every other point in traces/ (the same as: clothsim sweep --extra 32@96 --out out --traces traces "
             "--phase-traces).");
  app.require_subcommand(0, 1);
  // --op repeats (each operator at most once: check_op_overrides); nothing else does.
  const std::set<std::string> repeatable = {"--op"};
  options_checked(app, repeatable);
  options_checked(*run_cmd, repeatable);
  options_checked(*sweep_cmd, repeatable);

  // Ctrl-C (or SIGTERM, SIGHUP) leaves no half-written dump, trace or report.
  clothsoc::tb::install_output_signal_cleanup();
  clothsoc::tb::say_on_interrupt(true);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ExtrasError& e) {
    return usage_error(app, unexpected_arguments(app, run_cmd, sweep_cmd, e.what()));
  } catch (const CLI::ParseError& e) {
    return usage_error(app, e.what());
  }
  for (const CLI::App* cmd : std::vector<const CLI::App*>{&app, run_cmd, sweep_cmd}) {
    if (const std::string twice = repeated_option(*cmd, repeatable); !twice.empty()) {
      return usage_error(app, twice);
    }
  }
  // One line per SystemC error or warning; the full report with --verbose.
  clothsoc::tb::install_report_handler("clothsim",
                                       (run_cmd->parsed() && a.verbose) || (sweep_cmd->parsed() && sw.verbose));

  if (list_scenes || list_kernels || list_variants) {
    if (list_variants) {
      for (const auto& v : clothsoc::hls::variant_list()) {
        std::printf("%-12s %s%s\n", v.name.c_str(), v.summary.c_str(),
                    v.in_default_sweep ? "" : " (not in the default sweep)");
      }
    }
    if (list_kernels) {
      for (const auto& k : clothsoc::kernel::kernel_list()) {
        std::printf("%-14s %s\n", k.name.c_str(), k.summary.c_str());
      }
    }
    if (list_scenes) {
      std::error_code ec;
      const std::vector<std::string> names = clothsoc::kernel::scene_names(scenes_dir(), ec);
      if (ec) {
        std::fprintf(stderr, "clothsim: error: cannot read the scenes folder '%s': %s\n", scenes_dir().c_str(),
                     ec.message().c_str());
        return 1;
      }
      for (const std::string& name : names) {
        try {
          const auto s = clothsoc::kernel::load_scene(name, scenes_dir());
          std::printf("%-10s %s model, %dx%d, %d iteration(s) x %d substep(s), %d frames\n", name.c_str(),
                      clothsoc::kernel::to_string(s.model).c_str(), s.n, s.n, s.iterations, s.substeps, s.frames);
        } catch (const std::exception& e) {
          std::fprintf(stderr, "clothsim: error: %s\n", e.what());
          return 1;
        }
      }
    }
    return 0;
  }
  if (run_cmd->parsed()) {
    a.variant_given = run_cmd->count("--variant") > 0;
    return run(app, a);
  }
  if (sweep_cmd->parsed()) {
    return sweep(app, sw);
  }
  // No subcommand: the paper's sweep, the project's main job; then the
  // physically meaningful comparison, drape with 64 steps of one iteration a
  // frame on every design that carries it, beside the CPU kernel on the same work.
  SweepArgs paper;
  paper.extra = "32@96";
  paper.out = "out";
  paper.traces = "traces";
  paper.phase_traces = true;
  if (const int rc = sweep(app, paper); rc != 0) {
    return rc;
  }
  std::printf("\nscene drape-64x1 (the textbook model, 64 steps of 1 iteration a frame) on every design that carries "
              "it, timed without its physics (its latency does not depend on the data):\n");
  SweepArgs drape;
  drape.scene = "drape-64x1";
  drape.out = "out/drape-64x1";
  drape.timing_only = true;
  if (const int rc = sweep(app, drape); rc != 0) {
    return rc;
  }
  return drape_error();
}
