// bench/stress: the long numerical-stability cases of the kernels (docs/stress.md;
// shared/spec/fast-and-accurate.md, "Numerical stability stress cases"). For every
// functional kernel on every scene it runs the long runs (10^4 frames), searches the
// largest time step, relaxation factor and cloth scale each kernel survives, and
// measures how far a NaN spreads, the free-fall deformation, the substep limit and
// determinism. It prints tables (and --json PATH); it reports figures and asserts
// nothing (tb/tests/kernel/stress_test.cpp asserts the fast cases).
#include "kernel/grid.hpp"
#include "kernel/metrics.hpp"
#include "kernel/scene.hpp"
#include "kernel/stress_cases.hpp"
#include "kernel/topology.hpp"
#include "kernel/variants.hpp"
#include "tb/output.hpp"
#include "tb/report.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#ifndef CLOTHSOC_SCENES_DIR
#define CLOTHSOC_SCENES_DIR "scenes"
#endif

namespace {

using namespace clothsoc::kernel;
using json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

// A cloth whose constraint is stretched to twice (or squeezed to nothing of) its
// rest length is torn: the run has failed even if it is still finite.
constexpr double kTornStretch = 1.0;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ------------------------------------------------------------------ tables

struct Column {
  std::string key;
  std::string title;
};

// Rows are JSON objects; printing renders numbers with 3-4 significant digits,
// null as "-", booleans as yes/no.
class Table {
public:
  Table(std::string name, std::string title, std::vector<Column> cols)
      : name_(std::move(name)), title_(std::move(title)), cols_(std::move(cols)) {}

  void add(json row) { rows_.push_back(std::move(row)); }

  void print(std::ostream& os) const {
    std::vector<std::vector<std::string>> cells;
    std::vector<std::size_t> width(cols_.size());
    for (std::size_t c = 0; c < cols_.size(); ++c) {
      width[c] = cols_[c].title.size();
    }
    for (const json& row : rows_) {
      std::vector<std::string> line;
      for (std::size_t c = 0; c < cols_.size(); ++c) {
        line.push_back(render(row.contains(cols_[c].key) ? row.at(cols_[c].key) : json()));
        width[c] = std::max(width[c], line.back().size());
      }
      cells.push_back(std::move(line));
    }
    os << "\n## " << title_ << "\n\n";
    const auto emit = [&](const std::vector<std::string>& line) {
      os << "|";
      for (std::size_t c = 0; c < line.size(); ++c) {
        os << " " << line[c] << std::string(width[c] - line[c].size(), ' ') << " |";
      }
      os << "\n";
    };
    std::vector<std::string> head;
    std::vector<std::string> rule;
    for (std::size_t c = 0; c < cols_.size(); ++c) {
      head.push_back(cols_[c].title);
      rule.push_back(std::string(width[c], '-'));
    }
    emit(head);
    emit(rule);
    for (const auto& line : cells) {
      emit(line);
    }
    os.flush();
  }

  json to_json() const { return json{{"name", name_}, {"title", title_}, {"rows", rows_}}; }

private:
  static std::string render(const json& v) {
    if (v.is_null()) {
      return "-";
    }
    if (v.is_boolean()) {
      return v.get<bool>() ? "yes" : "no";
    }
    if (v.is_number_integer()) {
      return std::to_string(v.get<long long>());
    }
    if (v.is_number()) {
      const double d = v.get<double>();
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.4g", d);
      return buf;
    }
    if (v.is_string()) {
      return v.get<std::string>();
    }
    return v.dump();
  }

  std::string name_;
  std::string title_;
  std::vector<Column> cols_;
  std::vector<json> rows_;
};

json opt_int(std::int64_t v) {
  return v < 0 ? json() : json(v);
}

// A double that JSON can hold (NaN and Inf become null).
json num(double v) {
  return std::isfinite(v) ? json(v) : json();
}

// ------------------------------------------------------------------ runs

struct Outcome {
  int frames = 0;        // frames computed (fewer than asked when stopped)
  RunMetrics metrics;    // frame 0 of the metrics is the initial (perturbed) state
  int failed_frame = -1; // first frame that is non-finite or torn; -1 when none
  bool failed_torn = false;
  std::string failure;     // set by the threshold search
  double e0 = 0.0;         // energy of the initial state
  double e_max = 0.0;      // the largest energy of a frame
  int growth_frame = -1;   // the frame with the largest energy growth
  double tail_stretch = 0; // the largest max stretch over the last tenth of the frames
  double min_clearance = std::numeric_limits<double>::infinity(); // nearest approach to a collider surface
  bool pins_intact = true; // pinned vertices bit-identical to the start in every frame
  double wall_s = 0.0;
  State final;
};

enum class Stop { Never, AllNonFinite, Failure };

Outcome simulate(const Scene& scene, const std::string& kernel, int frames, const Perturb& perturb = {},
                 Stop stop = Stop::AllNonFinite, int threads = 1) {
  Outcome o;
  const State grid = make_grid(scene);
  State st = grid;
  if (perturb) {
    perturb(st);
  }
  const std::vector<int> pins = scene.model == Model::Textbook ? pinned_indices(scene) : std::vector<int>{};
  const State start = st;
  const auto k = make_kernel(kernel, scene, grid, threads);
  const FrameMetrics m0 = compute_metrics(scene, st);
  o.metrics.add(m0);
  o.e0 = m0.energy.total;
  o.e_max = o.e0;
  const int tail_from = frames - std::max(1, frames / 10);
  const auto t0 = Clock::now();
  for (int f = 1; f <= frames; ++f) {
    k->frame(st);
    const FrameMetrics m = compute_metrics(scene, st);
    const double growth_before = o.metrics.max_energy_growth();
    o.metrics.add(m);
    o.frames = f;
    if (o.metrics.max_energy_growth() > growth_before) {
      o.growth_frame = f; // the frame of RunMetrics::max_energy_growth, by its own definition
    }
    const double e = m.energy.total;
    if (std::isfinite(e)) {
      o.e_max = std::max(o.e_max, e);
    }
    if (f > tail_from) {
      o.tail_stretch = std::max(o.tail_stretch, m.max_stretch());
    }
    if (scene.sphere || scene.plane) {
      o.min_clearance = std::min(o.min_clearance, clearance(scene, st));
    }
    for (int i : pins) {
      const auto bits = [](float v) { return std::bit_cast<std::uint32_t>(v); };
      if (bits(st.x[i]) != bits(start.x[i]) || bits(st.y[i]) != bits(start.y[i]) || bits(st.z[i]) != bits(start.z[i])) {
        o.pins_intact = false;
      }
    }
    const bool bad = m.non_finite > 0 || m.max_stretch() > kTornStretch;
    if (bad && o.failed_frame < 0) {
      o.failed_frame = f;
      o.failed_torn = m.non_finite == 0;
    }
    if ((stop == Stop::Failure && bad) || (stop == Stop::AllNonFinite && m.non_finite == st.size())) {
      break;
    }
  }
  o.wall_s = seconds_since(t0);
  o.final = std::move(st);
  return o;
}

// ------------------------------------------------------------------ options

struct Options {
  int frames = 10000;     // long runs
  int mesh = 32;          // n of every scene
  int limit_frames = 200; // frames a threshold candidate must survive
  int refine = 6;         // bisection steps of a threshold
  bool quick = false;
  std::string json_path;
  std::string scenes_dir = CLOTHSOC_SCENES_DIR;
  std::vector<std::string> scenes{"paper", "drape", "hanging", "freefall", "ground"};
  std::vector<std::string> kernels;
  std::vector<std::string> sections{"coincident", "nan",       "freefall", "substeps", "determinism",
                                    "inside",     "stiffness", "limits",   "long"};
};

bool wants(const Options& o, const std::string& section) {
  return std::find(o.sections.begin(), o.sections.end(), section) != o.sections.end();
}

Scene load(const Options& o, const std::string& name) {
  Scene s = load_scene(name, o.scenes_dir);
  s.n = o.mesh;
  validate_scene(s, "scene '" + name + "' + --mesh");
  return s;
}

bool valid(const Scene& s) {
  try {
    validate_scene(s);
    return true;
  } catch (const SceneError&) {
    return false;
  }
}

// ------------------------------------------------------------------ sections

Table long_runs(const Options& o) {
  Table t("long", "Long runs: " + std::to_string(o.frames) + " frames per kernel and scene",
          {{"scene", "scene"},
           {"kernel", "kernel"},
           {"frames", "frames"},
           {"ms_per_frame", "ms/frame"},
           {"first_non_finite_frame", "first non-finite"},
           {"max_energy_growth_frac", "max energy growth (fraction a frame)"},
           {"growth_frame", "at frame"},
           {"e0_j_per_kg", "E0 (J/kg)"},
           {"e_max_j_per_kg", "E max (J/kg)"},
           {"max_stretch_frac", "max stretch (fraction)"},
           {"tail_stretch_frac", "max stretch, last 10 % (fraction)"},
           {"max_penetration_m", "max penetration (m)"},
           {"final_mean_z_m", "final mean z (m)"},
           {"final_mean_vz_m_per_s", "final mean vz (m/s)"},
           {"pins_intact", "pins intact"}});
  std::vector<std::pair<std::string, Scene>> scenes;
  for (const std::string& sn : o.scenes) {
    scenes.emplace_back(sn, load(o, sn));
    if (sn == "hanging") {
      Scene undamped = scenes.back().second;
      undamped.damping = 0.0f; // an undamped pendulum: its energy must not grow
      scenes.emplace_back("hanging, damping 0", undamped);
    }
  }
  for (const auto& [sn, s] : scenes) {
    for (const std::string& k : o.kernels) {
      const Outcome r = simulate(s, k, o.frames, {}, Stop::AllNonFinite);
      t.add({{"scene", sn},
             {"kernel", k},
             {"frames", r.frames},
             {"ms_per_frame", 1e3 * r.wall_s / std::max(1, r.frames)},
             {"first_non_finite_frame", opt_int(r.metrics.first_non_finite_frame())},
             {"max_energy_growth_frac", num(r.metrics.max_energy_growth())},
             {"growth_frame", opt_int(r.growth_frame)},
             {"e0_j_per_kg", num(r.e0)},
             {"e_max_j_per_kg", num(r.e_max)},
             {"max_stretch_frac", num(r.metrics.max_stretch())},
             {"tail_stretch_frac", num(r.tail_stretch)},
             {"max_penetration_m", num(r.metrics.max_penetration())},
             {"final_mean_z_m", num(static_cast<double>(r.final.z.cast<double>().mean()))},
             {"final_mean_vz_m_per_s", num(static_cast<double>(r.final.vz.cast<double>().mean()))},
             {"pins_intact", s.pinned.empty() ? json() : json(r.pins_intact)}});
      std::fprintf(stderr, "long %s %s: %.1f s\n", sn.c_str(), k.c_str(), r.wall_s);
    }
  }
  return t;
}

struct Param {
  std::string name;
  double start;  // the scene's own value (or where the scan starts)
  double factor; // the scan multiplies by this until a value fails
  double cap;    // and stops here
  std::function<void(Scene&, double)> set;
  bool torn_fails = true;    // false: only a non-finite value fails (a tiny cloth under full gravity is
                             // stretched by the physics, not by rounding)
  int frames = 0;            // frames a candidate must survive; 0: Options::limit_frames
  bool tunnel_fails = false; // a cloth that never comes near the scene's sphere has passed through it
};

// How close (in scene units) a cloth must come to the sphere's surface to count as
// caught by it; the reference model's projection leaves it 0.0017 inside.
constexpr double kContact = 0.01;

struct Limit {
  double last_pass = std::numeric_limits<double>::quiet_NaN();
  double first_fail = std::numeric_limits<double>::quiet_NaN(); // NaN: nothing failed up to the cap
  int fail_frame = -1;
  std::string failure; // "non-finite", "torn" (stretched beyond 100 %, still finite) or "tunnelled"
  double pass_clearance = std::numeric_limits<double>::quiet_NaN(); // nearest approach to the collider at last_pass
  double pass_stretch = std::numeric_limits<double>::quiet_NaN();   // max stretch at last_pass
  json points = json::array();
};

// Scans value = start * factor^k until a value fails (non-finite or torn within
// limit_frames), then bisects (geometrically) between the last pass and the first
// failure. The result is "the largest value before the first failure".
Limit search(const Options& o, const Scene& base, const std::string& kernel, const Param& p) {
  Limit lim;
  const auto attempt = [&](double v) -> std::optional<Outcome> {
    Scene s = base;
    p.set(s, v);
    if (!valid(s)) {
      lim.points.push_back({{"value", v}, {"valid", false}});
      return std::nullopt;
    }
    const int frames = p.frames > 0 ? p.frames : o.limit_frames;
    Outcome r = simulate(s, kernel, frames, {}, p.torn_fails ? Stop::Failure : Stop::AllNonFinite);
    std::string failure = r.failed_frame < 0 ? "" : r.failed_torn ? "torn" : "non-finite";
    if (!p.torn_fails) {
      r.failed_frame = static_cast<int>(r.metrics.first_non_finite_frame());
      failure = r.failed_frame < 0 ? "" : "non-finite";
    }
    if (failure.empty() && p.tunnel_fails && s.sphere && r.min_clearance > kContact) {
      failure = "tunnelled";
    }
    r.failure = failure;
    lim.points.push_back({{"value", v},
                          {"failure", failure.empty() ? json() : json(failure)},
                          {"failed_frame", opt_int(r.failed_frame)},
                          {"max_stretch_frac", num(r.metrics.max_stretch())},
                          {"max_energy_growth_frac", num(r.metrics.max_energy_growth())},
                          {"min_clearance_m", num(r.min_clearance)}});
    return r;
  };
  double pass = std::numeric_limits<double>::quiet_NaN();
  double fail = std::numeric_limits<double>::quiet_NaN();
  Outcome fail_run;
  Outcome pass_run;
  for (double v = p.start;; v *= p.factor) {
    const bool beyond = p.factor > 1.0 ? v > p.cap : v < p.cap;
    if (beyond) {
      break;
    }
    std::optional<Outcome> r = attempt(v);
    if (!r) {
      break; // the scene refuses the value: the scan ends there
    }
    if (!r->failure.empty()) {
      fail = v;
      fail_run = std::move(*r);
      break;
    }
    pass = v;
    pass_run = std::move(*r);
  }
  if (std::isfinite(pass) && std::isfinite(fail)) {
    for (int i = 0; i < o.refine; ++i) {
      const double mid = std::sqrt(pass * fail);
      std::optional<Outcome> r = attempt(mid);
      if (!r) {
        break;
      }
      if (!r->failure.empty()) {
        fail = mid;
        fail_run = std::move(*r);
      } else {
        pass = mid;
        pass_run = std::move(*r);
      }
    }
  }
  lim.last_pass = pass;
  lim.first_fail = fail;
  if (std::isfinite(fail)) {
    lim.fail_frame = fail_run.failed_frame;
    lim.failure = fail_run.failure;
  }
  if (std::isfinite(pass)) {
    lim.pass_clearance = pass_run.min_clearance;
    lim.pass_stretch = pass_run.metrics.max_stretch();
  }
  return lim;
}

Table limits(const Options& o) {
  Table t("limits",
          "Blow-up thresholds: the largest value each kernel survives (dt: finite, no constraint stretched "
          "beyond 100 % and not passing through the sphere; relaxation: finite and not torn, or only finite; "
          "size: finite)",
          {{"scene", "scene"},
           {"kernel", "kernel"},
           {"parameter", "parameter"},
           {"scene_value", "scene's value"},
           {"last_pass", "largest passing"},
           {"first_fail", "first failing"},
           {"fail_frame", "fails at frame"},
           {"unit", "unit"},
           {"failure", "failure"},
           {"pass_stretch_frac", "max stretch at largest passing (fraction)"},
           {"frames", "frames"}});
  for (const std::string& sn : o.scenes) {
    const Scene s = load(o, sn);
    const int size_frames = std::min(o.limit_frames, 50);
    const auto set_size = [](Scene& x, double v) { x.size = static_cast<float>(v); };
    const auto set_relaxation = [](Scene& x, double v) { x.relaxation = static_cast<float>(v); };
    const std::vector<Param> params{
        {"dt", s.dt, 2.0, 1e4, [](Scene& x, double v) { x.dt = static_cast<float>(v); }, true, 0, true},
        {"relaxation", s.relaxation, 2.0, 64.0, set_relaxation},
        {"relaxation (finite)", s.relaxation, 2.0, 64.0, set_relaxation, false},
        {"size (up)", s.size, 100.0, 3e38, set_size, false, size_frames},
        {"size (down)", s.size, 0.01, 1e-45, set_size, false, size_frames},
    };
    for (const std::string& k : o.kernels) {
      for (const Param& p : params) {
        const auto t0 = Clock::now();
        Limit lim = search(o, s, k, p);
        json row{{"scene", sn},
                 {"kernel", k},
                 {"parameter", p.name},
                 {"scene_value", p.start},
                 {"last_pass", num(lim.last_pass)},
                 {"first_fail", num(lim.first_fail)},
                 {"fail_frame", opt_int(lim.fail_frame)},
                 // The unit of scene_value, last_pass, first_fail and the points' values.
                 {"unit", p.name == "dt"                 ? "s"
                          : p.name.rfind("size", 0) == 0 ? "m"
                                                         : "1"},
                 {"failure", lim.failure.empty() ? json() : json(lim.failure)},
                 {"pass_stretch_frac", num(lim.pass_stretch)},
                 {"frames", p.frames > 0 ? p.frames : o.limit_frames},
                 {"pass_clearance_m", num(lim.pass_clearance)},
                 {"points", lim.points}};
        t.add(std::move(row));
        std::fprintf(stderr, "limits %s %s %s: %.1f s\n", sn.c_str(), k.c_str(), p.name.c_str(), seconds_since(t0));
      }
    }
  }
  return t;
}

Table nan_spread(const Options& o) {
  constexpr int kFrames = 5;
  Table t("nan",
          "One NaN injected into x of the centre vertex: the report and the non-finite vertices after frames 1-5",
          {{"scene", "scene"},
           {"kernel", "kernel"},
           {"n", "n"},
           {"sweeps", "sweeps/frame"},
           {"injected_vertex", "injected vertex"},
           {"reported_frame", "reported frame"},
           {"reported_vertex", "reported vertex"},
           {"after_1_vertices", "frame 1"},
           {"after_2_vertices", "frame 2"},
           {"after_3_vertices", "frame 3"},
           {"after_4_vertices", "frame 4"},
           {"after_5_vertices", "frame 5"},
           {"never_shrinks", "never shrinks"}});
  for (const bool one_sweep : {true, false}) {
    for (const std::string& sn : o.scenes) {
      Scene s = load(o, sn);
      if (one_sweep) {
        s.n = 64; // the spec's figure is for a 64x64 grid
        s.iterations = 1;
        s.substeps = 1;
      }
      const int n = s.n;
      const int v = (n / 2) * n + n / 2;
      for (const std::string& k : o.kernels) {
        State st = make_grid(s);
        inject(st, v, Component::X, std::numeric_limits<float>::quiet_NaN());
        const auto kern = make_kernel(k, s, make_grid(s));
        RunMetrics rm;
        rm.add(compute_metrics(s, st)); // frame 0: the input state
        std::vector<std::size_t> counts;
        bool never_shrinks = true;
        std::size_t last = rm.non_finite_total();
        for (int f = 1; f <= kFrames; ++f) {
          kern->frame(st);
          const FrameMetrics m = compute_metrics(s, st);
          rm.add(m);
          never_shrinks = never_shrinks && m.non_finite >= last;
          last = m.non_finite;
          counts.push_back(m.non_finite);
        }
        t.add({{"scene", sn},
               {"kernel", k},
               {"n", n},
               {"sweeps", s.iterations * s.substeps},
               {"injected_vertex", v},
               {"reported_frame", opt_int(rm.first_non_finite_frame())},
               {"reported_vertex", opt_int(rm.first_non_finite_vertex())},
               {"after_1_vertices", counts[0]},
               {"after_2_vertices", counts[1]},
               {"after_3_vertices", counts[2]},
               {"after_4_vertices", counts[3]},
               {"after_5_vertices", counts[4]},
               {"never_shrinks", never_shrinks}});
      }
    }
  }
  return t;
}

Table coincident(const Options& o) {
  const int frames = std::min(o.limit_frames, 200);
  Table t("coincident", "Coincident vertices (d = 0), " + std::to_string(frames) + " frames: first non-finite frame",
          {{"scene", "scene"},
           {"kernel", "kernel"},
           {"rsqrt", "rsqrt"},
           {"guard_on_frame", "guard on"},
           {"guard_off_frame", "guard off"},
           {"exact_rsqrt_frame", "exact rsqrt, guard on"},
           {"guard_changes_nothing", "guard on = off, no coincident pair (bit for bit)"}});
  for (const std::string& sn : o.scenes) {
    const Scene s = load(o, sn);
    for (const std::string& k : o.kernels) {
      Scene off = s;
      off.zero_length_guard = false;
      Scene exact = s;
      exact.rsqrt = Rsqrt::Exact;
      const Outcome on_run = simulate(s, k, frames, make_coincident);
      const Outcome off_run = simulate(off, k, frames, make_coincident);
      const Outcome exact_run = simulate(exact, k, frames, make_coincident);
      const Outcome plain_on = simulate(s, k, frames);
      const Outcome plain_off = simulate(off, k, frames);
      t.add({{"scene", sn},
             {"kernel", k},
             {"rsqrt", to_string(s.rsqrt)},
             {"guard_on_frame", opt_int(on_run.metrics.first_non_finite_frame())},
             {"guard_off_frame", opt_int(off_run.metrics.first_non_finite_frame())},
             {"exact_rsqrt_frame", opt_int(exact_run.metrics.first_non_finite_frame())},
             {"guard_changes_nothing", plain_on.final == plain_off.final}});
    }
  }
  return t;
}

// A cloth that starts inside the sphere (height below the radius): the colliders
// push it out; an odd n puts a vertex exactly at the centre at height 0.
Table inside(const Options& o) {
  Table t("inside",
          "A cloth starting inside the sphere, " + std::to_string(o.limit_frames) +
              " frames: penetration after frame 1, the first frame with none left, stretch",
          {{"scene", "scene"},
           {"kernel", "kernel"},
           {"n", "n"},
           {"height_m", "height (m)"},
           {"first_non_finite_frame", "first non-finite"},
           {"penetration_0_m", "penetration, start (m)"},
           {"penetration_1_m", "after frame 1 (m)"},
           {"out_frame", "out at frame"},
           {"max_stretch_frac", "max stretch (fraction)"}});
  for (const std::string& sn : o.scenes) {
    const Scene base = load(o, sn);
    if (!base.sphere) {
      continue;
    }
    // What "out" means: the reference's projection lands up to the Quake bias
    // (0.175 % of the radius) inside; the textbook one on the surface.
    const double out_tol = base.model == Model::Reference ? 0.002 : 1e-5;
    for (const std::string& k : o.kernels) {
      for (const auto& [n, height] : std::vector<std::pair<int, float>>{
               {o.mesh, 0.9f}, {o.mesh, 0.5f}, {o.mesh, 0.0f}, {o.mesh + 1 - o.mesh % 2, 0.0f}, {o.mesh, -0.5f}}) {
        Scene s = base;
        s.n = n;
        s.height = height;
        if (!valid(s)) {
          continue;
        }
        State st = make_grid(s);
        const auto kern = make_kernel(k, s, st);
        RunMetrics rm;
        const FrameMetrics m0 = compute_metrics(s, st);
        rm.add(m0);
        double pen1 = 0.0;
        int out = -1;
        for (int f = 1; f <= o.limit_frames; ++f) {
          kern->frame(st);
          const FrameMetrics m = compute_metrics(s, st);
          rm.add(m);
          if (f == 1) {
            pen1 = m.non_finite > 0 ? std::numeric_limits<double>::quiet_NaN() : m.penetration;
          }
          if (out < 0 && m.non_finite == 0 && m.penetration <= out_tol) {
            out = f;
          }
        }
        t.add({{"scene", sn},
               {"kernel", k},
               {"n", n},
               {"height_m", height},
               {"first_non_finite_frame", opt_int(rm.first_non_finite_frame())},
               {"penetration_0_m", num(m0.penetration)},
               {"penetration_1_m", num(pen1)},
               {"out_frame", opt_int(out)},
               {"max_stretch_frac", num(rm.max_stretch())}});
      }
    }
  }
  return t;
}

// Very stiff and very soft settings: no, one or 256 solver iterations per step,
// and a relaxation factor of 0.01.
Table stiffness(const Options& o) {
  const int frames = std::min(o.limit_frames, 100) / (o.quick ? 4 : 1);
  Table t("stiffness", "Very stiff and very soft settings, " + std::to_string(frames) + " frames",
          {{"scene", "scene"},
           {"kernel", "kernel"},
           {"setting", "setting"},
           {"first_non_finite_frame", "first non-finite"},
           {"max_stretch_frac", "max stretch (fraction)"},
           {"tail_stretch_frac", "max stretch, last 10 % (fraction)"},
           {"max_energy_growth_frac", "max energy growth (fraction a frame)"},
           {"max_penetration_m", "max penetration (m)"}});
  const std::vector<std::pair<std::string, std::function<void(Scene&)>>> settings{
      {"iterations 0", [](Scene& s) { s.iterations = 0; }},
      {"iterations 1", [](Scene& s) { s.iterations = 1; }},
      {"iterations 256", [](Scene& s) { s.iterations = 256; }},
      {"relaxation 0.01", [](Scene& s) { s.relaxation = 0.01f; }},
  };
  for (const std::string& sn : o.scenes) {
    const Scene base = load(o, sn);
    for (const std::string& k : o.kernels) {
      for (const auto& [label, set] : settings) {
        Scene s = base;
        set(s);
        const Outcome r = simulate(s, k, frames);
        t.add({{"scene", sn},
               {"kernel", k},
               {"setting", label},
               {"first_non_finite_frame", opt_int(r.metrics.first_non_finite_frame())},
               {"max_stretch_frac", num(r.metrics.max_stretch())},
               {"tail_stretch_frac", num(r.tail_stretch)},
               {"max_energy_growth_frac", num(r.metrics.max_energy_growth())},
               {"max_penetration_m", num(r.metrics.max_penetration())}});
      }
    }
  }
  return t;
}

Table freefall(const Options& o) {
  Table t("freefall",
          "Free fall: the largest stretch over the run, against the rsqrt's bias (Quake1 0.175 %, exact ~1e-7)",
          {{"scene", "scene"},
           {"kernel", "kernel"},
           {"rsqrt", "rsqrt"},
           {"frames", "frames"},
           {"max_stretch_frac", "max stretch (fraction)"},
           {"final_mean_stretch_frac", "mean edge stretch, last frame (fraction)"},
           {"first_non_finite_frame", "first non-finite"}});
  std::vector<std::pair<std::string, Scene>> scenes;
  for (const std::string& sn : o.scenes) {
    Scene s = load(o, sn);
    if (sn == "freefall") {
      scenes.emplace_back(sn, s);
    } else if (sn == "paper") {
      // The reference model's gravity acts only outside the unit ball (with or
      // without the sphere collider), so a cloth falling through it deforms. Below
      // the ball the paper's cloth only falls.
      s.height = -2.0f;
      s.frames = 200;
      scenes.emplace_back("paper, below the sphere", s);
    }
  }
  for (auto& [label, base] : scenes) {
    for (const std::string& k : o.kernels) {
      for (const Rsqrt r : {Rsqrt::Exact, Rsqrt::Quake0, Rsqrt::Quake1, Rsqrt::Quake2}) {
        Scene s = base;
        s.rsqrt = r;
        const Outcome run = simulate(s, k, s.frames);
        t.add({{"scene", label},
               {"kernel", k},
               {"rsqrt", to_string(r)},
               {"frames", run.frames},
               {"max_stretch_frac", num(run.metrics.max_stretch())},
               {"final_mean_stretch_frac", num(compute_metrics(s, run.final).of(Family::Edge).mean)},
               {"first_non_finite_frame", opt_int(run.metrics.first_non_finite_frame())}});
      }
    }
  }
  return t;
}

// fp32 and the textbook velocity v = (p - x) / h: below some h, h^2 |g| is less
// than half an ulp of z and the cloth stops moving.
Table substeps(const Options& o) {
  constexpr int kFrames = 3;
  Table t("substeps",
          "Many substeps (freefall scene, " + std::to_string(kFrames) +
              " frames): the fall against the closed form, and the energy growth",
          {{"kernel", "kernel"},
           {"substeps", "substeps"},
           {"h_s", "h (s)"},
           {"fall_ratio", "fall / closed form"},
           {"max_energy_growth_frac", "max energy growth (fraction a frame)"},
           {"max_stretch_frac", "max stretch (fraction)"}});
  if (std::find(o.scenes.begin(), o.scenes.end(), "freefall") == o.scenes.end()) {
    return t;
  }
  const Scene base = load(o, "freefall");
  const int top = o.quick ? 1024 : 4096;
  for (const std::string& k : o.kernels) {
    for (int sub = 1; sub <= top; sub *= 2) {
      Scene s = base;
      s.substeps = sub;
      s.iterations = 1; // nothing to correct in free fall; keeps 4096 substeps affordable
      const Outcome r = simulate(s, k, kFrames);
      const double h = static_cast<double>(s.dt) / sub;
      const double steps = static_cast<double>(kFrames) * sub;
      const double expected = -static_cast<double>(s.gravity[2]) * h * h * steps * (steps + 1) / 2.0;
      const double fell = static_cast<double>(s.height) - r.final.z.cast<double>().mean();
      t.add({{"kernel", k},
             {"substeps", sub},
             {"h_s", h},
             {"fall_ratio", num(fell / expected)},
             {"max_energy_growth_frac", num(r.metrics.max_energy_growth())},
             {"max_stretch_frac", num(r.metrics.max_stretch())}});
    }
  }
  return t;
}

Table determinism(const Options& o) {
  const int frames = o.quick ? 50 : 200;
  Table t(
      "determinism",
      "Determinism: " + std::to_string(frames) + " frames, bit-identical across runs and thread counts 1, 2, 3, 4",
      {{"scene", "scene"}, {"kernel", "kernel"}, {"across_runs", "across runs"}, {"across_threads", "across threads"}});
  for (const std::string& sn : o.scenes) {
    const Scene s = load(o, sn);
    for (const std::string& k : o.kernels) {
      const State a = simulate(s, k, frames, {}, Stop::Never, 1).final;
      const State b = simulate(s, k, frames, {}, Stop::Never, 1).final;
      bool threads_same = true;
      for (int th : {2, 3, 4}) {
        threads_same = threads_same && simulate(s, k, frames, {}, Stop::Never, th).final == a;
      }
      t.add({{"scene", sn}, {"kernel", k}, {"across_runs", a == b}, {"across_threads", threads_same}});
    }
  }
  return t;
}

} // namespace

int main(int argc, char** argv) {
  Options o;
  for (const KernelInfo& k : kernel_list()) {
    o.kernels.push_back(k.name);
  }
  CLI::App app{"stress: the long numerical-stability cases of the cloth kernels (docs/stress.md)"};
  app.add_option("--frames", o.frames, "frames of each long run (default 10000)")->check(CLI::PositiveNumber);
  app.add_option("--mesh", o.mesh, "vertices per side of every scene (default 32)")->check(CLI::Range(4, 4096));
  app.add_option("--limit-frames", o.limit_frames, "frames a threshold candidate must survive (default 200)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--quick", o.quick,
               "1000-frame long runs, 100-frame thresholds with 3 bisection steps, 25-frame stiffness runs");
  app.add_option("--json", o.json_path, "also write every table (and each threshold's evaluated points) as JSON");
  app.add_option("--scenes-dir", o.scenes_dir, "folder of the scene files");
  app.add_option("--scenes", o.scenes, "scenes to run (default: paper, drape, hanging, freefall, ground)")
      ->delimiter(',');
  app.add_option("--kernels", o.kernels, "kernels to run (default: all)")->delimiter(',');
  app.add_option("--sections", o.sections,
                 "sections to run: coincident, nan, freefall, substeps, determinism, inside, stiffness, limits, long "
                 "(default: all)")
      ->delimiter(',');
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e); // prints the help, or the problem and the usage
    return rc == 0 ? 0 : 2;
  }
  if (o.quick) {
    if (app.count("--frames") == 0) {
      o.frames = 1000;
    }
    if (app.count("--limit-frames") == 0) {
      o.limit_frames = 100;
    }
    o.refine = 3;
  }
  try {
    for (const std::string& k : o.kernels) {
      check_kernel_name(k);
    }
    for (const std::string& sn : o.scenes) {
      (void)load(o, sn);
    }
    const std::vector<std::string> known{"coincident", "nan",       "freefall", "substeps", "determinism",
                                         "inside",     "stiffness", "limits",   "long"};
    for (const std::string& sec : o.sections) {
      if (std::find(known.begin(), known.end(), sec) == known.end()) {
        throw std::invalid_argument("unknown section '" + sec +
                                    "' (known: coincident, nan, freefall, substeps, determinism, inside, "
                                    "stiffness, limits, long)");
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "stress: " << e.what() << "\n";
    return 2;
  }
  // Refused now rather than after minutes of runs.
  if (!o.json_path.empty()) {
    try {
      clothsoc::tb::check_writable(o.json_path, "JSON report");
    } catch (const std::exception& e) {
      std::cerr << "stress: " << e.what() << "\n";
      return 1;
    }
  }

  const auto t0 = Clock::now();
  std::cout << "# stress: mesh " << o.mesh << "x" << o.mesh << ", long runs " << o.frames << " frames, thresholds over "
            << o.limit_frames << " frames" << (o.quick ? " (--quick)" : "") << "\n";
  json out{{"mesh", o.mesh},
           {"frames", o.frames},
           {"limit_frames", o.limit_frames},
           {"quick", o.quick},
           {"units", json::parse(clothsoc::tb::units_json())}};
  json tables = json::array();
  const std::vector<std::pair<std::string, std::function<Table(const Options&)>>> sections{
      {"coincident", coincident}, {"nan", nan_spread},          {"freefall", freefall},
      {"substeps", substeps},     {"determinism", determinism}, {"inside", inside},
      {"stiffness", stiffness},   {"limits", limits},           {"long", long_runs}};
  try {
    for (const auto& [name, fn] : sections) {
      if (!wants(o, name)) {
        continue;
      }
      const auto ts = Clock::now();
      const Table t = fn(o);
      t.print(std::cout);
      const double wall = seconds_since(ts);
      std::cout << "\n(" << name << ": " << wall << " s)\n";
      json tj = t.to_json();
      tj["wall_s"] = wall;
      tables.push_back(std::move(tj));
    }
  } catch (const std::exception& e) {
    std::cerr << "stress: " << e.what() << "\n";
    return 1;
  }
  const double total = seconds_since(t0);
  std::cout << "\ntotal wall time: " << total << " s\n";
  out["tables"] = std::move(tables);
  out["wall_s"] = total;
  if (!o.json_path.empty()) {
    try {
      clothsoc::tb::write_file_atomically(o.json_path, out.dump(2) + "\n", "JSON report");
    } catch (const std::exception& e) {
      std::cerr << "stress: " << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}
