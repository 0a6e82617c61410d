// clothsim: the simulation binary.
//   clothsim run --native --scene paper --frames 1000 --dump out.csv --dump-frames 1,10,100,1000
// Bad options and values print a message and the usage and exit with status 2;
// failures while running exit with status 1.
#include "kernel/scene.hpp"
#include "kernel/variants.hpp"
#include "tb/dump.hpp"
#include "tb/native_run.hpp"

#include <CLI/CLI.hpp>
#include <systemc>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace {

constexpr int kUsageError = 2;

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
};

int usage_error(const CLI::App& app, const std::string& message) {
  std::cerr << "clothsim: error: " << message << "\n\n" << app.help();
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
  std::printf("last frame: penetration %.6g, energy %.6g (kinetic %.6g + potential %.6g), non-finite vertices %zu\n",
              m.penetration, m.energy.total, m.energy.kinetic, m.energy.potential, m.non_finite);
  if (r.run.non_finite_total() > 0) {
    std::printf("warning: non-finite values first appeared in frame %lld at vertex %lld\n",
                static_cast<long long>(r.run.first_non_finite_frame()),
                static_cast<long long>(r.run.first_non_finite_vertex()));
  }
}

int run(const CLI::App& app, const RunArgs& a) {
  if (!a.native) {
    return usage_error(app, "only --native is available in this build: the SoC model path of 'run' is not built "
                            "yet (see the project's issues); add --native to run the kernel on this CPU");
  }
  clothsoc::tb::NativeRunOptions opt;
  try {
    opt.scene = clothsoc::kernel::load_scene(a.scene, scenes_dir());
    std::string origin = a.scene;
    const auto over = [&](const std::optional<int>& v, int& field, const char* flag) {
      if (v) {
        field = *v;
        origin += std::string(" + ") + flag;
      }
    };
    over(a.mesh, opt.scene.n, "--mesh");
    over(a.iterations, opt.scene.iterations, "--iterations");
    over(a.substeps, opt.scene.substeps, "--substeps");
    over(a.frames, opt.scene.frames, "--frames");
    clothsoc::kernel::validate_scene(opt.scene, origin);
    if (!a.kernel.empty()) {
      clothsoc::kernel::check_kernel_name(a.kernel);
    }
    opt.kernel = a.kernel;
    opt.frames = opt.scene.frames;
    opt.threads = a.threads;
    if (!a.dump_frames.empty()) {
      opt.dump_frames = clothsoc::tb::parse_frame_list(a.dump_frames);
    }
  } catch (const std::exception& e) {
    return usage_error(app, e.what());
  }
  if (!a.dump.empty()) {
    opt.dump_path = a.dump;
    if (opt.dump_frames.empty()) {
      opt.dump_frames.insert(opt.frames); // the final frame unless told otherwise
    }
  } else if (!opt.dump_frames.empty()) {
    return usage_error(app, "--dump-frames needs --dump PATH");
  }
  for (int f : opt.dump_frames) {
    if (f > opt.frames) {
      return usage_error(app, "--dump-frames lists frame " + std::to_string(f) + " but the run has only " +
                                  std::to_string(opt.frames) + " frames");
    }
  }
  opt.quiet = a.quiet;
  if (opt.dump_path) {
    clothsoc::tb::install_dump_signal_cleanup(); // Ctrl-C leaves no temporary dump file
  }
  try {
    const clothsoc::tb::NativeRunResult r = clothsoc::tb::run_native(opt);
    if (!a.quiet) {
      print_summary(opt.scene, r);
      if (opt.dump_path) {
        std::printf("dump: %zu frame(s) written to %s\n", opt.dump_frames.size(), opt.dump_path->c_str());
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "clothsim: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

} // namespace

int sc_main(int argc, char* argv[]) {
  CLI::App app{"clothsim: SystemC TLM-2.0 model of a PBD cloth accelerator SoC"};
  app.set_version_flag("--version",
                       std::string("clothsim ") + CLOTHSOC_VERSION + " (SystemC " + sc_core::sc_release() + ")");
  bool list_scenes = false;
  bool list_kernels = false;
  app.add_flag("--list-scenes", list_scenes, "list the scenes in the scenes folder and exit");
  app.add_flag("--list-kernels", list_kernels, "list the functional kernels and exit");

  RunArgs a;
  CLI::App* run_cmd = app.add_subcommand("run", "run a scene frame by frame");
  run_cmd->add_flag("--native", a.native, "run the kernel natively on this CPU (no SoC model)");
  run_cmd->add_option("--scene", a.scene, "scene name (scenes/NAME.json) or path to a scene file")
      ->capture_default_str();
  run_cmd->add_option("--mesh", a.mesh, "vertices per side N (overrides the scene's n)");
  run_cmd->add_option("--iterations", a.iterations, "solver iterations per step (overrides the scene)");
  run_cmd->add_option("--substeps", a.substeps, "steps per frame (overrides the scene; 1 in the reference model)");
  run_cmd->add_option("--frames", a.frames, "frames to run (overrides the scene)");
  run_cmd->add_option("--kernel", a.kernel, "functional kernel (see --list-kernels); default: the scene's own");
  run_cmd->add_option("--threads", a.threads, "threads for the kernels that use them (results do not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  run_cmd->add_option("--dump", a.dump, "write the listed frames as CSV (frame,index,x,y,z,vx,vy,vz) to PATH");
  run_cmd->add_option("--dump-frames", a.dump_frames, "comma-separated frames to dump; 0 is the initial state");
  run_cmd->add_flag("--quiet,-q", a.quiet, "print nothing but errors");
  app.require_subcommand(0, 1);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return usage_error(app, e.what());
  }

  if (list_scenes || list_kernels) {
    if (list_kernels) {
      for (const auto& k : clothsoc::kernel::kernel_list()) {
        std::printf("%-14s %s\n", k.name.c_str(), k.summary.c_str());
      }
    }
    if (list_scenes) {
      std::vector<std::string> names;
      for (const auto& entry : std::filesystem::directory_iterator(scenes_dir())) {
        if (entry.path().extension() == ".json") {
          names.push_back(entry.path().stem().string());
        }
      }
      std::sort(names.begin(), names.end());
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
    return run(app, a);
  }
  std::cout << app.help();
  return 0;
}
