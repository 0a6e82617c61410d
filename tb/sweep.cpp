#include "tb/sweep.hpp"

#include "kernel/grid.hpp"
#include "kernel/metrics.hpp"
#include "kernel/scene.hpp"
#include "kernel/variants.hpp"
#include "model/variants.hpp"
#include "tb/output.hpp"
#include "tb/soc_run.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <sys/wait.h>
#include <unistd.h>

namespace clothsoc::tb {

namespace {

// The child's side: simulate one point and print its figures, one per line.
[[noreturn]] void run_point_child(const SweepOptions& opt, const std::string& variant, std::uint32_t mesh, int fd) {
  std::ostringstream out;
  int status = 0;
  try {
    SocRunOptions run;
    run.scene.name = "paper";
    run.scene.n = static_cast<int>(mesh);
    run.scene.iterations = static_cast<int>(opt.iterations);
    run.scene.sphere = kernel::SphereCollider{};
    kernel::validate_scene(run.scene);
    run.frames = 1;
    run.variant = variant;
    run.op_overrides = opt.op_overrides;
    run.soc.accelerator.max_resolution = mesh;
    run.soc.accelerator.clock = sc_core::sc_time(opt.clock_ns, sc_core::SC_NS);
    run.soc.accelerator.refuse_unfit = false; // reported as not fitting, still timed
    run.soc.accelerator.kernel = model::make_variant(variant)->functional_kernel();
    const SocRunResult r = run_soc(run);
    out << "kernel_cycles " << r.frames.back().kernel_cycles << "\n";
    out << "frame_cycles "
        << static_cast<std::uint64_t>(r.frames.back().frame_time.to_seconds() * 1e9 / opt.clock_ns + 0.5) << "\n";
    out << "wall_s " << r.wall_seconds << "\n";
    // Distance from the reference kernel's frame (the paper's Jacobi order).
    kernel::State ref = kernel::make_grid(run.scene);
    kernel::make_kernel("reference", run.scene, ref)->frame(ref);
    const kernel::Distance d = kernel::distance(ref, r.last_state);
    out << "ref_distance " << d.max << " " << d.rms << "\n";
    for (const auto& p : r.phases) {
      out << "phase " << p.name << " " << p.cycles << "\n";
    }
  } catch (const std::exception& e) {
    out << "error " << e.what() << "\n";
    status = 1;
  }
  const std::string text = out.str();
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
    if (w <= 0) {
      break;
    }
    done += static_cast<std::size_t>(w);
  }
  ::close(fd);
  std::fflush(nullptr);
  ::_exit(status);
}

SweepPoint run_point(const SweepOptions& opt, const std::string& variant, std::uint32_t mesh) {
  int fds[2];
  if (::pipe(fds) != 0) {
    throw std::runtime_error(std::string("sweep: pipe failed: ") + std::strerror(errno));
  }
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    throw std::runtime_error(std::string("sweep: fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::close(fds[0]);
    run_point_child(opt, variant, mesh, fds[1]);
  }
  ::close(fds[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) {
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);

  SweepPoint p;
  p.variant = variant;
  p.mesh = mesh;
  p.iterations = opt.iterations;
  p.clock_ns = opt.clock_ns;
  std::istringstream in(text);
  std::string key;
  std::string error;
  while (in >> key) {
    if (key == "kernel_cycles") {
      in >> p.kernel_cycles;
    } else if (key == "frame_cycles") {
      in >> p.frame_cycles;
    } else if (key == "wall_s") {
      in >> p.wall_s;
    } else if (key == "ref_distance") {
      in >> p.ref_max_distance >> p.ref_rms_distance;
    } else if (key == "phase") {
      std::string name;
      std::uint64_t cycles = 0;
      in >> name >> cycles;
      p.phases.emplace_back(name, cycles);
    } else if (key == "error") {
      std::getline(in, error);
    }
  }
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0) || !error.empty()) {
    throw std::runtime_error("sweep point " + variant + " at " + std::to_string(mesh) + "x" + std::to_string(mesh) +
                             " failed:" + (error.empty() ? " the simulation process died" : error));
  }
  model::OperatorTable ops = model::OperatorTable::vitis_ultrascale_plus();
  for (const std::string& o : opt.op_overrides) {
    ops.apply_override(o);
  }
  const model::Resources res = model::make_variant(variant, ops)->resources(mesh);
  p.fits = res.fits(model::vu9p());
  p.shortfall = res.shortfall(model::vu9p());
  p.bram18k = res.memory.bram18k;
  p.uram = res.memory.uram;
  p.dsp = res.dsp;
  return p;
}

} // namespace

std::vector<std::uint32_t> parse_mesh_list(const std::string& text) {
  std::vector<std::uint32_t> out;
  const auto number = [&](const std::string& s) {
    std::size_t used = 0;
    unsigned long v = 0;
    try {
      v = std::stoul(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (s.empty() || used != s.size() || v < 2 || v > 46340) {
      throw std::invalid_argument("bad mesh size '" + s + "' in '" + text + "' (expected N from 2 to 46340)");
    }
    return static_cast<std::uint32_t>(v);
  };
  const auto colon = text.find(':');
  if (colon != std::string::npos) {
    const std::uint32_t lo = number(text.substr(0, colon));
    const std::uint32_t hi = number(text.substr(colon + 1));
    if (hi < lo) {
      throw std::invalid_argument("mesh range '" + text + "' runs backwards");
    }
    for (std::uint64_t n = lo; n <= hi; n *= 2) {
      out.push_back(static_cast<std::uint32_t>(n));
    }
    return out;
  }
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    out.push_back(number(item));
  }
  if (out.empty()) {
    throw std::invalid_argument("empty mesh list");
  }
  return out;
}

std::vector<SweepPoint> run_sweep(const SweepOptions& opt) {
  std::vector<SweepPoint> points;
  for (const std::string& v : opt.variants) {
    for (std::uint32_t n : opt.meshes) {
      points.push_back(run_point(opt, v, n));
    }
  }
  return points;
}

std::string phases_path(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) {
    return path + "-phases";
  }
  return path.substr(0, dot) + "-phases" + path.substr(dot);
}

void write_sweep_csv(const std::string& path, const std::vector<SweepPoint>& points) {
  std::ostringstream s;
  s << "variant,mesh,iterations,kernel_cycles,kernel_ms,frame_cycles,frame_ms,fits,bram18k,uram,dsp,wall_s,"
       "ref_max_distance,ref_rms_distance\n";
  char line[512];
  for (const SweepPoint& p : points) {
    std::snprintf(line, sizeof line, "%s,%u,%u,%llu,%.6f,%llu,%.6f,%s,%llu,%llu,%u,%.6f,%.9g,%.9g\n", p.variant.c_str(),
                  p.mesh, p.iterations, static_cast<unsigned long long>(p.kernel_cycles),
                  static_cast<double>(p.kernel_cycles) * p.clock_ns * 1e-6,
                  static_cast<unsigned long long>(p.frame_cycles),
                  static_cast<double>(p.frame_cycles) * p.clock_ns * 1e-6, p.fits ? "yes" : "no",
                  static_cast<unsigned long long>(p.bram18k), static_cast<unsigned long long>(p.uram), p.dsp, p.wall_s,
                  p.ref_max_distance, p.ref_rms_distance);
    s << line;
  }
  std::ostringstream ph;
  ph << "variant,mesh,iterations,phase,cycles\n";
  for (const SweepPoint& p : points) {
    for (const auto& [name, cycles] : p.phases) {
      ph << p.variant << "," << p.mesh << "," << p.iterations << "," << name << "," << cycles << "\n";
    }
  }
  write_file_atomically(path, s.str());
  write_file_atomically(phases_path(path), ph.str());
}

} // namespace clothsoc::tb
