// pareto: run time against error (fast-and-accurate.md, "Run time against
// error"). For each scene, every kernel variant at every solver budget of a
// grid: the modelled accelerator cycles of the hardware variants (from their
// loop structure, hls/registry.hpp), the native wall time of the functional
// kernel on this CPU, and the error metrics of kernel/metrics.hpp, including the
// vertex distance to a converged double-precision run (kernel/converged.hpp)
// over a short horizon after the first contact. Writes DIR/pareto-SCENE.csv,
// .json and .png (scripts/plot_pareto.py); see docs/pareto.md.
//
// Bad options print the problem and the usage and exit with status 2; a
// failure while running exits with status 1.
#include "hls/registry.hpp"
#include "kernel/converged.hpp"
#include "kernel/grid.hpp"
#include "kernel/metrics.hpp"
#include "kernel/scene.hpp"
#include "kernel/variants.hpp"
#include "tb/output.hpp"
#include "tb/process.hpp"
#include "tb/report.hpp"
#include "tb/soc_run.hpp"
#include "tb/sweep.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace {

namespace k = clothsoc::kernel;
namespace h = clothsoc::hls;
using Json = nlohmann::ordered_json;

constexpr int kUsageError = 2;
constexpr const char* kPython = "/usr/bin/python3";
constexpr double kClockNs = 10.0;
// The first contact (frame 42 of drape, 57 of paper) and about 100 frames of
// draping after it: the part of the run where the solvers differ. Later the
// drape slides off the sphere into free fall, which would only dilute the
// time averages.
constexpr int kDefaultFrames = 150;
// The paper's design: the `paper` variant, one step of 96 iterations a frame.
constexpr int kPaperIterations = 96;
const std::vector<std::string> kCpuKernels{"jacobi", "gauss-seidel"};

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? v : fallback;
}

// ------------------------------------------------------------------ options

struct Budget {
  int substeps = 1;
  int iterations = 1;
  k::Rsqrt rsqrt = k::Rsqrt::Exact;
  bool operator<(const Budget& o) const {
    return std::tie(substeps, iterations, rsqrt) < std::tie(o.substeps, o.iterations, o.rsqrt);
  }
  bool operator==(const Budget& o) const {
    return substeps == o.substeps && iterations == o.iterations && rsqrt == o.rsqrt;
  }
};

struct Options {
  std::vector<std::string> scenes{"drape", "paper"};
  int mesh = 0;    // 0: the scene's
  int frames = -1; // -1: kDefaultFrames (quick: just past the contact and the horizon)
  std::string out = "out/pareto";
  bool quick = false;
  std::vector<std::string> variants; // empty: all
  std::vector<std::string> budgets;  // SxI; empty: the default grid
  std::vector<std::string> rsqrt;    // textbook: run every budget with each of these
  std::string converged;             // SxI; empty: per model
  int horizon = 10;
  std::string damping = "per-frame";
  bool no_plot = false;
  bool quiet = false;
};

std::vector<std::string> split_list(const std::vector<std::string>& items) {
  std::vector<std::string> out;
  for (const std::string& item : items) {
    std::size_t start = 0;
    while (start <= item.size()) {
      const std::size_t end = std::min(item.find(',', start), item.size());
      const std::string part = item.substr(start, end - start);
      if (part.empty()) {
        throw std::invalid_argument("empty item in the list '" + item + "'");
      }
      out.push_back(part);
      start = end + 1;
    }
  }
  return out;
}

int parse_positive(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  long value = 0;
  try {
    value = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || value < 1 || value > 1'000'000) {
    throw std::invalid_argument(what + " '" + text + "' is not a whole number from 1 to 1000000");
  }
  return static_cast<int>(value);
}

// "SxI": substeps x iterations per step.
std::pair<int, int> parse_budget(const std::string& text) {
  const std::size_t x = text.find('x');
  if (x == std::string::npos) {
    throw std::invalid_argument("budget '" + text + "' is not SUBSTEPSxITERATIONS (e.g. 64x1)");
  }
  return {parse_positive(text.substr(0, x), "substeps in budget '" + text + "'"),
          parse_positive(text.substr(x + 1), "iterations in budget '" + text + "'")};
}

k::Rsqrt parse_rsqrt(const std::string& text) {
  for (const k::Rsqrt r : {k::Rsqrt::Exact, k::Rsqrt::Quake0, k::Rsqrt::Quake1, k::Rsqrt::Quake2}) {
    if (k::to_string(r) == text) {
      return r;
    }
  }
  throw std::invalid_argument("unknown rsqrt '" + text + "' (known: exact, quake0, quake1, quake2)");
}

// ------------------------------------------------------------------ the grid

// Textbook scenes: every power-of-two split of a budget of at most 64
// projections per constraint and frame (the equal-budget lines S x I = 1, 2,
// ..., 64), one step of 96 and 128 iterations (the paper's budget and the
// largest), and the Quake rsqrt variants on the S x I = 64 line.
// Reference model: one step a frame by definition, iterations 1..128 with 96.
std::vector<Budget> default_grid(const k::Scene& s, bool quick) {
  std::vector<Budget> grid;
  if (s.model == k::Model::Reference) {
    const std::vector<int> its =
        quick ? std::vector<int>{1, 2, 4, 8, 16, 96} : std::vector<int>{1, 2, 4, 8, 16, 32, 64, 96, 128};
    for (int i : its) {
      grid.push_back({1, i, s.rsqrt});
    }
    return grid;
  }
  if (quick) {
    for (auto [sub, it] : std::vector<std::pair<int, int>>{{1, 1}, {1, 2}, {1, 4}, {2, 1}, {2, 2}, {4, 1}}) {
      grid.push_back({sub, it, s.rsqrt});
    }
    grid.push_back({1, 4, k::Rsqrt::Quake1});
    grid.push_back({4, 1, k::Rsqrt::Quake1});
    return grid;
  }
  for (int sub = 1; sub <= 64; sub *= 2) {
    for (int it = 1; sub * it <= 64; it *= 2) {
      grid.push_back({sub, it, s.rsqrt});
    }
  }
  grid.push_back({1, kPaperIterations, s.rsqrt});
  grid.push_back({1, 128, s.rsqrt});
  for (const k::Rsqrt r : {k::Rsqrt::Exact, k::Rsqrt::Quake0, k::Rsqrt::Quake1, k::Rsqrt::Quake2}) {
    if (r == s.rsqrt) {
      continue;
    }
    for (int sub = 1; sub <= 64; sub *= 2) {
      grid.push_back({sub, 64 / sub, r});
    }
  }
  return grid;
}

std::vector<Budget> make_grid_for(const k::Scene& s, const Options& opt) {
  if (opt.budgets.empty() && opt.rsqrt.empty()) {
    return default_grid(s, opt.quick);
  }
  std::vector<std::pair<int, int>> pairs;
  if (!opt.budgets.empty()) {
    for (const std::string& b : opt.budgets) {
      pairs.push_back(parse_budget(b));
    }
  } else {
    std::set<std::pair<int, int>> seen;
    for (const Budget& b : default_grid(s, opt.quick)) {
      if (seen.insert({b.substeps, b.iterations}).second) {
        pairs.push_back({b.substeps, b.iterations});
      }
    }
  }
  std::vector<k::Rsqrt> kinds{s.rsqrt};
  if (!opt.rsqrt.empty()) {
    kinds.clear();
    for (const std::string& r : opt.rsqrt) {
      kinds.push_back(parse_rsqrt(r));
    }
  }
  std::vector<Budget> grid;
  std::set<Budget> seen;
  for (const auto& [sub, it] : pairs) {
    if (s.model == k::Model::Reference && sub != 1) {
      throw std::invalid_argument("scene '" + s.name + "' is the reference model, which has exactly one step a " +
                                  "frame: budget " + std::to_string(sub) + "x" + std::to_string(it) + " has " +
                                  std::to_string(sub) + " substeps");
    }
    for (const k::Rsqrt r : kinds) {
      const Budget b{sub, it, r};
      if (seen.insert(b).second) {
        grid.push_back(b);
      }
    }
  }
  return grid;
}

// ------------------------------------------------------------------ runs

// The scene of one run. With per-frame damping the fraction of velocity a
// frame removes is the scene file's at its own substeps, whatever the run's:
// the textbook loop applies `damping` once per substep, so without this a run
// of 64 substeps would remove 8x the damping of the file's 8 and fall through
// the air at a few dm/s, a different scene rather than a finer solve of it.
k::Scene run_scene(const k::Scene& base, const Budget& b, bool per_frame_damping) {
  k::Scene s = base;
  s.substeps = b.substeps;
  s.iterations = b.iterations;
  s.rsqrt = b.rsqrt;
  if (s.model == k::Model::Textbook && per_frame_damping && b.substeps != base.substeps) {
    const double keep_per_frame = std::pow(1.0 - static_cast<double>(base.damping), base.substeps);
    s.damping = static_cast<float>(1.0 - std::pow(keep_per_frame, 1.0 / b.substeps));
  }
  k::validate_scene(s,
                    "scene '" + base.name + "' at " + std::to_string(b.substeps) + "x" + std::to_string(b.iterations));
  return s;
}

// The frames over which positions are compared: from the converged run's first
// contact (a vertex within 1e-5 of a collider's surface, which float rounding
// of a projected vertex stays well inside) for `length` frames. Trajectories
// part chaotically soon after the cloth drapes (fast-and-accurate.md).
struct Horizon {
  int contact = -1; // frame of the first contact, -1 if none in the run
  int first = 1;    // frames first..last (1-based), empty if last < first
  int last = 0;
  std::vector<k::State> states;   // the converged run at those frames
  std::optional<k::State> before; // the converged run at frame contact - 1
  bool holds(int frame) const { return frame >= first && frame <= last; }
};

struct Errors {
  double stretch_mean = 0.0;    // time average of the mean over all constraints
  double stretch_max_avg = 0.0; // time average of the frame's largest stretch
  double stretch_max = 0.0;     // largest over the run
  std::array<double, k::kFamilies> family_mean{};
  std::array<double, k::kFamilies> family_max_avg{};
  double max_penetration = 0.0;
  double max_energy_growth = 0.0;
  std::size_t non_finite = 0;
  double dist_max = std::numeric_limits<double>::quiet_NaN(); // over the horizon
  double dist_rms = std::numeric_limits<double>::quiet_NaN();
  // At the last frame before the first contact: the free fall's integration
  // and precision error alone, before the contact's timing and the drape
  // amplify every difference (NaN without a contact after frame 1).
  double dist_before_contact = std::numeric_limits<double>::quiet_NaN();
};

class ErrorAccumulator {
public:
  ErrorAccumulator(const k::Scene& scene, const Horizon* horizon) : scene_(scene), horizon_(horizon) {}

  void add(int frame, const k::State& st) {
    const k::FrameMetrics fm = k::compute_metrics(scene_, st);
    run_.add(fm);
    double weighted = 0.0;
    std::size_t count = 0;
    for (const k::StretchStats& s : fm.stretch) {
      weighted += s.mean * static_cast<double>(s.count);
      count += s.count;
    }
    sum_mean_ += count > 0 ? weighted / static_cast<double>(count) : 0.0;
    sum_max_ += fm.max_stretch();
    if (horizon_ != nullptr && horizon_->before && frame == horizon_->contact - 1) {
      dist_before_contact_ = k::distance(st, *horizon_->before).max;
    }
    if (horizon_ != nullptr && horizon_->holds(frame)) {
      const k::Distance d = k::distance(st, horizon_->states[static_cast<std::size_t>(frame - horizon_->first)]);
      if (!(d.max <= dist_max_)) { // a NaN wins, so a blow-up is not hidden
        dist_max_ = d.max;
      }
      sum_sq_ += d.rms * d.rms;
      ++dist_frames_;
    }
  }

  Errors result() const {
    Errors e;
    const double frames = static_cast<double>(std::max<std::size_t>(run_.frames(), 1));
    e.stretch_mean = sum_mean_ / frames;
    e.stretch_max_avg = sum_max_ / frames;
    e.stretch_max = run_.max_stretch();
    for (int f = 0; f < k::kFamilies; ++f) {
      e.family_mean[static_cast<std::size_t>(f)] = run_.mean_mean_stretch(static_cast<k::Family>(f));
      e.family_max_avg[static_cast<std::size_t>(f)] = run_.mean_max_stretch(static_cast<k::Family>(f));
    }
    e.max_penetration = run_.max_penetration();
    e.max_energy_growth = run_.max_energy_growth();
    e.non_finite = run_.non_finite_total();
    if (dist_frames_ > 0) {
      e.dist_max = dist_max_;
      e.dist_rms = std::sqrt(sum_sq_ / static_cast<double>(dist_frames_));
      e.dist_before_contact = dist_before_contact_;
    }
    return e;
  }

private:
  const k::Scene& scene_;
  const Horizon* horizon_;
  k::RunMetrics run_;
  double sum_mean_ = 0.0, sum_max_ = 0.0;
  double dist_max_ = 0.0, sum_sq_ = 0.0;
  double dist_before_contact_ = std::numeric_limits<double>::quiet_NaN();
  std::size_t dist_frames_ = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double value = v[mid];
  if (v.size() % 2 == 0) {
    value = 0.5 * (value + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
  }
  return value;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct RunResult {
  double native_ms = 0.0;     // median frame
  double native_min_ms = 0.0; // fastest frame: what is left when the machine is busy with others
  Errors errors;
};

struct ConvergedRun {
  k::ConvergedBudget budget;
  double native_ms = 0.0;
  Errors errors;
  Horizon horizon;
};

ConvergedRun run_converged(const k::Scene& base, const k::ConvergedBudget& budget, int frames, int horizon_length,
                           bool per_frame_damping) {
  const k::Scene s = run_scene(base, Budget{budget.substeps, budget.iterations, k::Rsqrt::Exact}, per_frame_damping);
  ConvergedRun out;
  out.budget = budget;
  k::State st = k::make_grid(s);
  k::ConvergedKernel kernel(s, st, budget);
  ErrorAccumulator acc(s, nullptr);
  std::vector<double> times;
  std::vector<k::State> opening; // the first frames, in case the cloth never touches a collider
  k::State previous = st;
  const bool colliders = s.sphere.has_value() || s.plane.has_value();
  for (int f = 1; f <= frames; ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    kernel.frame(st);
    times.push_back(ms_since(t0));
    acc.add(f, st);
    Horizon& h = out.horizon;
    if (h.contact < 0 && colliders && k::clearance(s, st) <= 1e-5) {
      h.contact = f;
      if (f > 1) {
        h.before = previous;
      }
    }
    if (h.contact < 0) {
      previous = st;
    }
    if (h.contact > 0 && f < h.contact + horizon_length) {
      h.states.push_back(st);
    } else if (h.contact < 0 && f <= horizon_length) {
      opening.push_back(st);
    }
  }
  // No contact in the run (or no collider): the first frames are all there is
  // to compare.
  Horizon& h = out.horizon;
  if (h.contact < 0) {
    h.states = std::move(opening);
  }
  h.first = h.contact > 0 ? h.contact : 1;
  h.last = h.first + static_cast<int>(h.states.size()) - 1;
  out.native_ms = median(times);
  out.errors = acc.result();
  return out;
}

RunResult run_kernel(const std::string& kernel, const k::Scene& s, int frames, const Horizon& horizon) {
  k::State st = k::make_grid(s);
  const auto kern = k::make_kernel(kernel, s, st, 1);
  ErrorAccumulator acc(s, &horizon);
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(frames));
  for (int f = 1; f <= frames; ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    kern->frame(st);
    times.push_back(ms_since(t0));
    acc.add(f, st);
  }
  RunResult r;
  r.native_ms = median(times);
  r.native_min_ms =
      times.empty() ? std::numeric_limits<double>::quiet_NaN() : *std::min_element(times.begin(), times.end());
  r.errors = acc.result();
  return r;
}

// ------------------------------------------------------------------ variants

struct Variant {
  std::string name;
  std::string kernel;                      // functional kernel (kernel::make_kernel)
  std::unique_ptr<h::TimedVariant> timing; // null for a CPU-only kernel
};

std::vector<Variant> make_variants(const std::vector<std::string>& filter) {
  // Known: every design by its default name; the default grid: those of the
  // default sweep (the registry's in_default_sweep), then the CPU kernels.
  std::vector<std::string> known, grid;
  for (const h::VariantInfo& info : h::variant_list()) {
    known.push_back(info.name);
    if (info.in_default_sweep) {
      grid.push_back(info.name);
    }
  }
  known.insert(known.end(), kCpuKernels.begin(), kCpuKernels.end());
  grid.insert(grid.end(), kCpuKernels.begin(), kCpuKernels.end());
  std::vector<std::string> names;
  for (const std::string& name : filter.empty() ? grid : filter) {
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string list;
      for (const std::string& k : known) {
        list += (list.empty() ? "" : ", ") + k;
      }
      throw std::invalid_argument("unknown variant '" + name + "' (known: " + list + ")");
    }
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      names.push_back(name);
    }
  }
  std::vector<Variant> out;
  for (const std::string& name : names) {
    if (std::find(kCpuKernels.begin(), kCpuKernels.end(), name) != kCpuKernels.end()) {
      out.push_back(Variant{name, name, nullptr});
    } else {
      auto v = h::make_variant(name);
      const std::string kernel = v->functional_kernel();
      out.push_back(Variant{name, kernel, std::move(v)});
    }
  }
  return out;
}

// The kernel a variant runs on a scene: a CPU kernel its own; a design on the
// paper's model its functional kernel; a design on a textbook scene the kernel
// of the order it carries (the scene's own if it can, else the first it
// carries), or none when it carries no order of the scene.
std::optional<std::string> kernel_on(const Variant& v, const k::Scene& scene) {
  if (!v.timing || scene.model == k::Model::Reference) {
    return v.kernel;
  }
  std::vector<k::Solver> orders{scene.solver};
  for (const k::Solver o : {k::Solver::ColoredGaussSeidel, k::Solver::GaussSeidel, k::Solver::Jacobi}) {
    if (o != scene.solver) {
      orders.push_back(o);
    }
  }
  for (const k::Solver o : orders) {
    k::Scene s = scene;
    s.solver = o;
    if (clothsoc::tb::design_refusal(v.name, s).empty()) {
      return k::default_kernel(s);
    }
  }
  return std::nullopt;
}

k::Solver order_of(const std::string& kernel) {
  if (kernel == "reference" || kernel == "jacobi") {
    return k::Solver::Jacobi;
  }
  if (kernel == "gauss-seidel") {
    return k::Solver::GaussSeidel;
  }
  return k::Solver::ColoredGaussSeidel;
}

// Kernel cycles of one frame (ap_start to ap_done, the copies in and out with
// it), by the code path that times `clothsim run` and `clothsim sweep`: one
// frame of the design built for the scene's datapath through the SoC model, in
// a process of its own (tb::run_sweep). Data-independent scenes are timed
// without their physics (the same cycles).
std::uint64_t frame_cycles(const Variant& v, const k::Scene& scene) {
  clothsoc::tb::SweepOptions o;
  o.scene = scene;
  o.variants = {v.name};
  o.meshes = {static_cast<std::uint32_t>(scene.n)};
  o.iterations = static_cast<std::uint32_t>(scene.iterations);
  o.clock_ns = kClockNs;
  o.timing_only = !(scene.cull_collision || scene.tolerance > 0.0f || scene.sleeps());
  const std::vector<clothsoc::tb::SweepPoint> points = clothsoc::tb::run_sweep(o);
  return points.at(0).kernel_cycles;
}

std::string solver_of(const std::string& kernel) {
  if (kernel == "reference" || kernel == "jacobi") {
    return k::to_string(k::Solver::Jacobi);
  }
  if (kernel == "gauss-seidel") {
    return k::to_string(k::Solver::GaussSeidel);
  }
  return k::to_string(k::Solver::ColoredGaussSeidel);
}

// ------------------------------------------------------------------ output

const std::vector<std::string> kColumns{"variant",
                                        "kernel",
                                        "solver",
                                        "rsqrt",
                                        "substeps",
                                        "iterations",
                                        "cycles_per_frame",
                                        "modelled_ms",
                                        "native_ms",
                                        "native_min_ms",
                                        "stretch_mean_frac",
                                        "stretch_max_avg_frac",
                                        "stretch_max_frac",
                                        "edge_mean_frac",
                                        "bend_mean_frac",
                                        "diagonal_mean_frac",
                                        "edge_max_avg_frac",
                                        "bend_max_avg_frac",
                                        "diagonal_max_avg_frac",
                                        "max_penetration_m",
                                        "max_energy_growth_frac",
                                        "non_finite",
                                        "dist_max_m",
                                        "dist_rms_m",
                                        "dist_before_contact_m"};

// NaN and infinity have no JSON spelling: null (an empty CSV field).
Json number(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

void put_errors(Json& row, const Errors& e) {
  row["stretch_mean_frac"] = number(e.stretch_mean);
  row["stretch_max_avg_frac"] = number(e.stretch_max_avg);
  row["stretch_max_frac"] = number(e.stretch_max);
  const char* families[] = {"edge", "bend", "diagonal"};
  for (std::size_t f = 0; f < 3; ++f) {
    row[std::string(families[f]) + "_mean_frac"] = number(e.family_mean[f]);
  }
  for (std::size_t f = 0; f < 3; ++f) {
    row[std::string(families[f]) + "_max_avg_frac"] = number(e.family_max_avg[f]);
  }
  row["max_penetration_m"] = number(e.max_penetration);
  row["max_energy_growth_frac"] = number(e.max_energy_growth);
  row["non_finite"] = e.non_finite;
  row["dist_max_m"] = number(e.dist_max);
  row["dist_rms_m"] = number(e.dist_rms);
  row["dist_before_contact_m"] = number(e.dist_before_contact);
}

std::string csv_field(const Json& v) {
  if (v.is_null()) {
    return "";
  }
  if (v.is_string()) {
    return v.get<std::string>();
  }
  if (v.is_number_float()) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v.get<double>());
    return buf;
  }
  return v.dump();
}

std::string to_csv(const Json& rows) {
  std::ostringstream out;
  for (std::size_t c = 0; c < kColumns.size(); ++c) {
    out << (c ? "," : "") << kColumns[c];
  }
  out << "\n";
  for (const Json& row : rows) {
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
      out << (c ? "," : "") << csv_field(row.at(kColumns[c]));
    }
    out << "\n";
  }
  return out.str();
}

// A stretch as a percentage; a run whose stretch is not finite or beyond
// 1000 % (the cloth more than eleven times its rest lengths) has blown up:
// "diverged", not a 20-digit percentage.
std::string pct(double v) {
  if (!std::isfinite(v) || v > 10.0) {
    return "diverged";
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f%%", 100.0 * v);
  return buf;
}

// ------------------------------------------------------------------ one scene

struct SceneJob {
  k::Scene base;
  int frames = 0;
  std::vector<Budget> grid;
  k::ConvergedBudget converged;
  std::string csv, json, png;
};

k::ConvergedBudget default_converged(const k::Scene& s, bool quick) {
  // Textbook: 4x the study's finest substeps (the time step is most of what is
  // left), 8 iterations each: 2048 projections a frame, 16x the study's most.
  // Reference: one step; the paper's own Jacobi order for 16x the study's most.
  if (s.model == k::Model::Reference) {
    return k::ConvergedBudget{1, quick ? 256 : 2048, k::Solver::Jacobi};
  }
  return k::ConvergedBudget{quick ? 32 : 256, 8, k::Solver::GaussSeidel};
}

void run_scene_job(const SceneJob& job, const std::vector<Variant>& variants, const Options& opt) {
  const k::Scene& base = job.base;
  const bool per_frame = opt.damping == "per-frame";
  const auto t_scene = std::chrono::steady_clock::now();
  if (!opt.quiet) {
    std::printf("scene %s (%s model), %dx%d, %d frames, %zu budgets; converged: %dx%d %s in double\n",
                base.name.c_str(), k::to_string(base.model).c_str(), base.n, base.n, job.frames, job.grid.size(),
                job.converged.substeps, job.converged.iterations, k::to_string(job.converged.solver).c_str());
    std::fflush(stdout);
  }
  const ConvergedRun conv = run_converged(base, job.converged, job.frames, opt.horizon, per_frame);
  const Horizon& horizon = conv.horizon;
  if (!opt.quiet) {
    std::printf("  converged: %.1f ms a frame, stretch mean %s, time-averaged max %s; contact at frame %d, "
                "positions compared over frames %d..%d\n",
                conv.native_ms, pct(conv.errors.stretch_mean).c_str(), pct(conv.errors.stretch_max_avg).c_str(),
                horizon.contact, horizon.first, horizon.last);
  }

  // Each functional kernel runs once per budget; variants sharing it share the run.
  std::map<std::pair<std::string, Budget>, RunResult> runs;
  std::vector<std::pair<const Variant*, std::string>> rows_of; // each variant with the kernel it runs here
  for (const Variant& v : variants) {
    const std::optional<std::string> kernel = kernel_on(v, base);
    if (!kernel) {
      if (!opt.quiet) {
        std::printf("  %-12s carries no solver order of scene %s: left out\n", v.name.c_str(), base.name.c_str());
      }
      continue;
    }
    rows_of.emplace_back(&v, *kernel);
    for (const Budget& b : job.grid) {
      const auto key = std::make_pair(*kernel, b);
      if (runs.count(key) != 0) {
        continue;
      }
      const k::Scene s = run_scene(base, b, per_frame);
      const RunResult r = run_kernel(*kernel, s, job.frames, horizon);
      runs.emplace(key, r);
      if (!opt.quiet) {
        std::printf("  %-12s %3dx%-3d %-6s native %8.4f ms  stretch mean %8s  max(avg) %8s  dist max %.3g, before "
                    "contact %.3g\n",
                    kernel->c_str(), b.substeps, b.iterations, k::to_string(b.rsqrt).c_str(), r.native_ms,
                    pct(r.errors.stretch_mean).c_str(), pct(r.errors.stretch_max_avg).c_str(), r.errors.dist_max,
                    r.errors.dist_before_contact);
        std::fflush(stdout);
      }
    }
  }

  Json rows = Json::array();
  for (const auto& [vp, kernel] : rows_of) {
    const Variant& v = *vp;
    for (const Budget& b : job.grid) {
      const RunResult& r = runs.at(std::make_pair(kernel, b));
      Json row;
      row["variant"] = v.name;
      row["kernel"] = kernel;
      row["solver"] = solver_of(kernel);
      row["rsqrt"] = k::to_string(b.rsqrt);
      row["substeps"] = b.substeps;
      row["iterations"] = b.iterations;
      if (v.timing) {
        k::Scene s = run_scene(base, b, per_frame);
        if (s.model == k::Model::Textbook) {
          s.solver = order_of(kernel);
        }
        const std::uint64_t cycles = frame_cycles(v, s);
        row["cycles_per_frame"] = cycles;
        row["modelled_ms"] = static_cast<double>(cycles) * kClockNs * 1e-6;
      } else {
        row["cycles_per_frame"] = nullptr;
        row["modelled_ms"] = nullptr;
      }
      row["native_ms"] = number(r.native_ms);
      row["native_min_ms"] = number(r.native_min_ms);
      put_errors(row, r.errors);
      rows.push_back(row);
    }
  }

  // The paper's design: `paper` at one step of 96 iterations with the scene's
  // rsqrt, or the nearest budget the grid has (in log of the total).
  Json paper = nullptr;
  double best = std::numeric_limits<double>::infinity();
  for (const Json& row : rows) {
    if (row["variant"] != "paper" || row["rsqrt"] != k::to_string(base.rsqrt)) {
      continue;
    }
    const int sub = row["substeps"].get<int>();
    const int it = row["iterations"].get<int>();
    const double miss = std::abs(std::log(static_cast<double>(sub * it) / kPaperIterations)) + (sub == 1 ? 0 : 100);
    if (miss < best) {
      best = miss;
      paper = Json{{"variant", "paper"}, {"substeps", sub}, {"iterations", it}, {"rsqrt", row["rsqrt"]}};
    }
  }

  Json doc;
  doc["tool"] = "pareto";
  doc["scene"] = base.name;
  doc["model"] = k::to_string(base.model);
  doc["mesh"] = base.n;
  doc["frames"] = job.frames;
  doc["clock_ns"] = kClockNs;
  doc["scene_rsqrt"] = k::to_string(base.rsqrt);
  doc["damping"] = per_frame ? "per-frame" : "per-step";
  doc["scene_damping"] = base.damping;
  doc["scene_substeps"] = base.substeps;
  Json conv_json;
  conv_json["substeps"] = conv.budget.substeps;
  conv_json["iterations"] = conv.budget.iterations;
  conv_json["solver"] = k::to_string(conv.budget.solver);
  conv_json["precision"] = "double";
  conv_json["rsqrt"] = "exact";
  conv_json["native_ms"] = number(conv.native_ms);
  put_errors(conv_json, conv.errors);
  conv_json.erase("dist_max_m");
  conv_json.erase("dist_rms_m");
  conv_json.erase("dist_before_contact_m");
  doc["converged"] = conv_json;
  doc["horizon"] = Json{{"contact_frame", horizon.contact > 0 ? Json(horizon.contact) : Json(nullptr)},
                        {"first_frame", horizon.first},
                        {"last_frame", horizon.last}};
  doc["units"] = Json::parse(clothsoc::tb::units_json());
  doc["paper_design"] = paper;
  doc["columns"] = kColumns;
  doc["rows"] = rows;

  // One set: the CSV and the JSON describe the same rows.
  clothsoc::tb::write_files_together(
      {{job.csv, to_csv(rows), "CSV report"}, {job.json, doc.dump(1) + "\n", "JSON report"}});
  if (!opt.no_plot) {
    const std::string script = env_or("CLOTHSOC_SCRIPTS_DIR", CLOTHSOC_SCRIPTS_DIR) + std::string("/plot_pareto.py");
    if (!std::filesystem::exists(script)) {
      throw std::runtime_error("the plot script " + script + " is missing (set CLOTHSOC_SCRIPTS_DIR, or --no-plot)");
    }
    const int status = clothsoc::tb::run_program({kPython, script, job.json, job.png});
    if (status != 0) {
      throw std::runtime_error(script + " exited with status " + std::to_string(status) + " drawing " + job.png);
    }
  }
  if (!opt.quiet) {
    std::printf("  wrote %s, %s%s%s (%zu rows, %.1f s)\n", job.csv.c_str(), job.json.c_str(), opt.no_plot ? "" : ", ",
                opt.no_plot ? "" : job.png.c_str(), rows.size(), ms_since(t_scene) / 1000.0);
    std::fflush(stdout);
  }
}

int usage_error(const CLI::App& app, const std::string& message) {
  std::cerr << "pareto: error: " << message << "\n\n" << app.help();
  return kUsageError;
}

} // namespace

int sc_main(int argc, char* argv[]) {
  CLI::App app{"pareto: run time against error for every kernel variant and solver budget (docs/pareto.md)"};
  Options opt;
  std::vector<std::string> scenes_arg;
  app.add_option("--scene", scenes_arg, "scene name or path, repeatable or a comma list (default: drape,paper)");
  app.add_option("--mesh", opt.mesh, "vertices per side N (default: the scene's)")->check(CLI::Range(2, 4096));
  app.add_option("--frames", opt.frames, "frames per run (default 150; --quick: 60, 70 for paper)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--out", opt.out, "output folder for pareto-SCENE.csv, .json and .png")->capture_default_str();
  app.add_flag("--quick", opt.quick, "a tiny grid, a small converged budget and few frames (for the tests)");
  app.add_option(
      "--variants", opt.variants,
      "variants to run, a comma list (default: those of the default sweep and the CPU kernels; see docs/pareto.md)");
  app.add_option("--budgets", opt.budgets, "SUBSTEPSxITERATIONS budgets, a comma list (replaces the grid)");
  app.add_option("--rsqrt", opt.rsqrt, "run every budget with each of these rsqrt (exact, quake0, quake1, quake2)");
  app.add_option("--converged", opt.converged,
                 "the converged run's SUBSTEPSxITERATIONS (default: 256x8 textbook, 1x2048 reference)");
  app.add_option("--horizon", opt.horizon, "frames after first contact over which positions are compared")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--damping", opt.damping,
                 "per-frame: a run's damping per substep removes the scene's fraction per frame; per-step: the "
                 "scene's damping per substep, as the kernels read it")
      ->check(CLI::IsMember({"per-frame", "per-step"}))
      ->capture_default_str();
  app.add_flag("--no-plot", opt.no_plot, "write the CSV and JSON only");
  app.add_flag("--quiet,-q", opt.quiet, "print nothing but errors");

  clothsoc::tb::install_output_signal_cleanup();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(app, e.what());
  }

  std::vector<SceneJob> jobs;
  std::vector<Variant> variants;
  try {
    if (!scenes_arg.empty()) {
      opt.scenes = split_list(scenes_arg);
    }
    opt.variants = split_list(opt.variants);
    opt.budgets = split_list(opt.budgets);
    opt.rsqrt = split_list(opt.rsqrt);
    variants = make_variants(opt.variants);
    std::optional<std::pair<int, int>> conv;
    if (!opt.converged.empty()) {
      conv = parse_budget(opt.converged);
    }
    const std::string scenes_dir = env_or("CLOTHSOC_SCENES_DIR", CLOTHSOC_SCENES_DIR);
    std::set<std::string> names;
    for (const std::string& name : opt.scenes) {
      SceneJob job;
      job.base = k::load_scene(name, scenes_dir);
      if (!names.insert(job.base.name).second) {
        throw std::invalid_argument("scene '" + job.base.name + "' given twice");
      }
      if (opt.mesh > 0) {
        job.base.n = opt.mesh;
        k::validate_scene(job.base, "scene '" + job.base.name + "' + --mesh");
      }
      const bool reference = job.base.model == k::Model::Reference;
      job.frames = opt.frames > 0 ? opt.frames : opt.quick ? (reference ? 70 : 60) : kDefaultFrames;
      job.grid = make_grid_for(job.base, opt);
      if (!opt.rsqrt.empty() && reference) {
        for (const Budget& b : job.grid) {
          if (b.rsqrt != job.base.rsqrt) {
            // The fused reference kernel is the paper's Quake rsqrt only; the
            // study keeps the reference model's rsqrt fixed.
            throw std::invalid_argument("--rsqrt applies to textbook scenes; '" + job.base.name +
                                        "' is the reference model (rsqrt " + k::to_string(job.base.rsqrt) + ")");
          }
        }
      }
      job.converged = default_converged(job.base, opt.quick);
      if (conv) {
        job.converged.substeps = conv->first;
        job.converged.iterations = conv->second;
        if (reference && conv->first != 1) {
          throw std::invalid_argument("--converged " + opt.converged + ": the reference model has one step a frame");
        }
      }
      const std::string stem = opt.out + "/pareto-" + job.base.name;
      job.csv = stem + ".csv";
      job.json = stem + ".json";
      job.png = stem + ".png";
      jobs.push_back(std::move(job));
    }
  } catch (const std::exception& e) {
    return usage_error(app, e.what());
  }

  try {
    std::filesystem::create_directories(opt.out);
    for (const SceneJob& job : jobs) {
      clothsoc::tb::check_writable(job.csv, "CSV report");
      clothsoc::tb::check_writable(job.json, "JSON report");
      if (!opt.no_plot) {
        clothsoc::tb::check_writable(job.png, "plot");
      }
    }
    for (const SceneJob& job : jobs) {
      run_scene_job(job, variants, opt);
    }
  } catch (const std::exception& e) {
    std::cerr << "pareto: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
