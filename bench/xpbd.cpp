// bench/xpbd: the XPBD effect (docs/xpbd.md). A scene with a compliance is run
// at a range of iteration counts twice, as XPBD (its compliance) and as PBD (the
// same scene with every compliance 0), and against its converged double
// reference (kernel/converged.hpp, with the compliance); it prints each constraint
// family's stretch, time-averaged over the run. XPBD's claim (Macklin et al.
// 2016) is that a compliant constraint's stiffness no longer depends on the
// iteration count, where PBD's grows with it. It reports; the claim is asserted
// by KernelPbd.XpbdStiffnessDoesNotDependOnTheIterationCount.
#include "kernel/converged.hpp"
#include "kernel/grid.hpp"
#include "kernel/metrics.hpp"
#include "kernel/scene.hpp"
#include "kernel/topology.hpp"
#include "kernel/variants.hpp"
#include "tb/output.hpp"
#include "tb/report.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#ifndef CLOTHSOC_SCENES_DIR
#define CLOTHSOC_SCENES_DIR "scenes"
#endif

namespace {

using namespace clothsoc::kernel;
using json = nlohmann::ordered_json;

constexpr std::array<Family, kFamilies> kOrder{Family::Edge, Family::Diagonal, Family::Bend};
constexpr std::array<const char*, kFamilies> kNames{"stretch", "shear", "bend"}; // the compliance keys, in kOrder

struct Options {
  std::string scene = "drape-xpbd";
  int mesh = 0; // 0: the scene's
  int frames = 150;
  std::vector<int> iterations{1, 2, 4, 8, 16, 32};
  int converged = 256;
  std::vector<float> compliance; // empty: the scene's; else stretch, shear, bend
  std::string json_path;
};

// Each family's stretch mean, time-averaged over the run's frames (in kOrder).
struct Result {
  std::array<double, kFamilies> mean{};
  double wall_s = 0.0;
};

template <class Kernel> Result run(const Scene& s, Kernel&& frame, int frames) {
  State st = make_grid(s);
  FrameMeter meter(s);
  RunMetrics rm;
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) {
    frame(st);
    rm.add(meter(st));
  }
  Result r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (std::size_t k = 0; k < kOrder.size(); ++k) {
    r.mean[k] = rm.mean_mean_stretch(kOrder[k]);
  }
  return r;
}

Result run_float(Scene s, int iterations, int frames) {
  s.iterations = iterations;
  const auto kernel = make_kernel(default_kernel(s), s, make_grid(s));
  return run(
      s, [&](State& st) { kernel->frame(st); }, frames);
}

Result run_converged(const Scene& s, int iterations, int frames) {
  ConvergedKernel kernel(s, make_grid(s), ConvergedBudget{s.substeps, iterations, s.solver});
  return run(
      s, [&](State& st) { kernel.frame(st); }, frames);
}

std::string pct(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", 100.0 * v);
  return buf;
}

} // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"xpbd: a compliant scene's stretch per constraint family against the iteration count, XPBD and PBD "
               "(docs/xpbd.md)"};
  app.add_option("--scene", o.scene, "scene name or path, with a compliance (default drape-xpbd)");
  app.add_option("--mesh", o.mesh, "vertices per side (default: the scene's)")->check(CLI::Range(2, 4096));
  app.add_option("--frames", o.frames, "frames per run (default 150)")->check(CLI::Range(1, 100000));
  app.add_option("--iterations", o.iterations, "iteration counts a step, a comma list (default 1,2,4,8,16,32)")
      ->delimiter(',')
      ->check(CLI::Range(1, kMaxIterations));
  app.add_option("--converged", o.converged, "the converged reference's iterations a step (default 256)")
      ->check(CLI::Range(1, kMaxIterations));
  app.add_option("--compliance", o.compliance, "STRETCH,SHEAR,BEND in m/N instead of the scene's")
      ->delimiter(',')
      ->expected(3);
  app.add_option("--json", o.json_path, "also write the table as JSON");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  Scene xpbd;
  try {
    if (std::set<int>(o.iterations.begin(), o.iterations.end()).size() != o.iterations.size()) {
      throw std::invalid_argument("--iterations names a count twice");
    }
    xpbd = load_scene(o.scene, CLOTHSOC_SCENES_DIR);
    if (o.mesh != 0 || !o.compliance.empty()) {
      xpbd.n = o.mesh != 0 ? o.mesh : xpbd.n;
      if (!o.compliance.empty()) {
        xpbd.compliance = Compliance{o.compliance[0], o.compliance[1], o.compliance[2]};
      }
      validate_scene(xpbd, o.scene + " + the command line");
    }
    if (!xpbd.compliance.any()) {
      throw std::invalid_argument("scene '" + xpbd.name +
                                  "' has no compliance: XPBD and PBD would be the same run (give a scene with a "
                                  "'compliance' key, e.g. drape-xpbd)");
    }
  } catch (const std::exception& e) {
    std::cerr << "xpbd: " << e.what() << "\n";
    return 2;
  }
  // Refused now rather than after the runs.
  if (!o.json_path.empty()) {
    try {
      clothsoc::tb::check_writable(o.json_path, "JSON report");
    } catch (const std::exception& e) {
      std::cerr << "xpbd: " << e.what() << "\n";
      return 1;
    }
  }
  Scene pbd = xpbd;
  pbd.compliance = Compliance{};
  const Compliance& c = xpbd.compliance;
  std::cout << "# xpbd: " << xpbd.name << ", " << xpbd.n << "x" << xpbd.n << ", " << o.frames << " frames, "
            << xpbd.substeps << " substeps, " << to_string(xpbd.solver) << "; compliance stretch " << c.stretch
            << ", shear " << c.shear << ", bend " << c.bend << " m/N\n";
  std::cout << "# mean stretch per family (%, time-averaged over the run)\n\n";
  std::cout << "| iterations | PBD stretch | PBD shear | PBD bend | XPBD stretch | XPBD shear | XPBD bend |\n";
  std::cout << "| ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  json rows = json::array();
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const auto row = [&](const std::string& label, int iterations, const Result& p, const Result& x) {
      std::cout << "| " << label;
      for (const Result* r : {&p, &x}) {
        for (double v : r->mean) {
          std::cout << " | " << pct(v);
        }
      }
      std::cout << " |" << std::endl;
      json j{{"iterations", iterations}, {"converged", label.find("converged") != std::string::npos}};
      for (std::size_t k = 0; k < kNames.size(); ++k) {
        j[std::string("pbd_") + kNames[k] + "_mean_frac"] = p.mean[k];
        j[std::string("xpbd_") + kNames[k] + "_mean_frac"] = x.mean[k];
      }
      j["wall_s"] = p.wall_s + x.wall_s;
      rows.push_back(std::move(j));
    };
    for (const int it : o.iterations) {
      row(std::to_string(it), it, run_float(pbd, it, o.frames), run_float(xpbd, it, o.frames));
    }
    row(std::to_string(o.converged) + " (converged, double)", o.converged, run_converged(pbd, o.converged, o.frames),
        run_converged(xpbd, o.converged, o.frames));
  } catch (const std::exception& e) {
    std::cerr << "xpbd: " << e.what() << "\n";
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "\ntotal wall time: " << wall << " s\n";
  if (!o.json_path.empty()) {
    const json out{{"tool", "xpbd"},
                   {"scene", xpbd.name},
                   {"n", xpbd.n},
                   {"frames", o.frames},
                   {"substeps", xpbd.substeps},
                   {"solver", to_string(xpbd.solver)},
                   {"compliance_m_per_n", {{"stretch", c.stretch}, {"shear", c.shear}, {"bend", c.bend}}},
                   {"rows", rows},
                   {"wall_s", wall},
                   {"units", json::parse(clothsoc::tb::units_json())}};
    try {
      clothsoc::tb::write_file_atomically(o.json_path, out.dump(2) + "\n", "JSON report");
    } catch (const std::exception& e) {
      std::cerr << "xpbd: " << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}
