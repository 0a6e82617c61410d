#include "tb/sweep.hpp"

#include "hls/registry.hpp"
#include "kernel/grid.hpp"
#include "kernel/metrics.hpp"
#include "kernel/scene.hpp"
#include "kernel/variants.hpp"
#include "tb/messages.hpp"
#include "tb/output.hpp"
#include "tb/progress.hpp"
#include "tb/report.hpp"
#include "tb/soc_run.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace clothsoc::tb {

namespace {

// The kernel a point is compared with and the CPU is timed on.
std::string native_kernel(const kernel::Scene& scene) {
  return scene.model == kernel::Model::Textbook ? kernel::default_kernel(scene) : std::string("reference");
}

// The scene of the point (mesh, iterations) of a sweep.
kernel::Scene point_scene(const SweepOptions& opt, std::uint32_t mesh, std::uint32_t iterations) {
  kernel::Scene scene;
  if (opt.scene) {
    scene = *opt.scene;
  } else {
    scene.name = "paper";
    scene.sphere = kernel::SphereCollider{};
  }
  scene.n = static_cast<int>(mesh);
  scene.iterations = static_cast<int>(iterations);
  kernel::validate_scene(scene);
  return scene;
}

// The child's side: simulate one point and print its figures, one per line.
[[noreturn]] void run_point_child(const SweepOptions& opt, const std::string& variant, std::uint32_t mesh,
                                  std::uint32_t iterations, int fd) {
  std::ostringstream out;
  int status = 0;
  try {
    SocRunOptions run;
    run.scene = point_scene(opt, mesh, iterations);
    run.frames = 1;
    run.variant = variant;
    run.op_overrides = opt.op_overrides;
    run.soc.accelerator.max_resolution = mesh;
    run.soc.accelerator.clock = sc_core::sc_time(opt.clock_ns, sc_core::SC_NS);
    run.soc.accelerator.refuse_unfit = false; // reported as not fitting, still timed
    run.soc.accelerator.kernel = hls::make_variant(variant)->functional_kernel();
    run.soc.accelerator.timing_only = opt.timing_only;
    if (const std::optional<TraceLevel> level = opt.traces_dir ? traced_level(opt, mesh, iterations) : std::nullopt) {
      run.vcd_path = trace_path(opt, variant, mesh, iterations);
      run.trace = opt.trace;
      run.trace.level = *level;
      out << "trace " << *run.vcd_path << "\n";
      out << "trace_level " << to_string(*level) << "\n";
    }
    // The trace is handed to the sweep, which commits it with its report.
    OutputSet traces;
    const SocRunResult r = run_soc(run);
    for (const OutputSet::Handed& h : traces.release()) {
      out << "pending\t" << h.what << "\t" << h.target << "\t" << h.tmp << "\n";
      if (run.vcd_path && h.target == *run.vcd_path) {
        std::error_code ec;
        const auto bytes = std::filesystem::file_size(h.tmp, ec);
        out << "trace_bytes " << (ec ? 0 : bytes) << "\n";
      }
    }
    out << "kernel_cycles " << r.frames.back().kernel_cycles << "\n";
    out << "frame_cycles "
        << static_cast<std::uint64_t>(r.frames.back().frame_time.to_seconds() * 1e9 / opt.clock_ns + 0.5) << "\n";
    out << "wall_s " << r.wall_seconds << "\n";
    if (r.first_non_finite_frame >= 0) {
      out << "non_finite " << r.first_non_finite_frame << " " << r.first_non_finite_vertex << "\n";
    }
    // Distance from the native kernel's frame: the reference kernel (the
    // paper's Jacobi order) for the paper's scene, the kernel of a textbook
    // scene's order for it (which every design carrying it computes: 0).
    if (!opt.timing_only) {
      kernel::State ref = kernel::make_grid(run.scene);
      kernel::make_kernel(native_kernel(run.scene), run.scene, ref)->frame(ref);
      const kernel::Distance d = kernel::distance(ref, r.last_state);
      out << "ref_distance " << d.max << " " << d.rms << "\n";
    }
    for (const auto& p : r.phases) {
      out << "phase " << p.name << " " << p.cycles << "\n";
    }
  } catch (const std::exception& e) {
    // One line for the sweep's message; with verbose, the full report here.
    out << "error " << short_message(e) << "\n";
    if (opt.verbose) {
      const std::string full = full_report(e);
      if (!full.empty()) {
        std::fprintf(stderr, "sweep point %s at %ux%u:\n%s\n", variant.c_str(), mesh, mesh, full.c_str());
      }
    }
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

SweepPoint run_point(const SweepOptions& opt, const std::string& variant, std::uint32_t mesh,
                     std::uint32_t iterations) {
  int fds[2];
  if (::pipe(fds) != 0) {
    throw std::runtime_error(std::string("sweep: pipe failed: ") + std::strerror(errno));
  }
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    throw std::runtime_error(std::string("sweep: fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // The point dies with the sweep (SIGTERM: its handler removes its half-written trace).
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) {
      ::raise(SIGTERM); // the sweep ended before the prctl took effect
    }
    ::close(fds[0]);
    forget_inherited_temporaries(); // the traces the sweep holds are its to remove
    run_point_child(opt, variant, mesh, iterations, fds[1]);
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
  p.iterations = iterations;
  if (opt.timing_only) {
    p.ref_max_distance = p.ref_rms_distance = std::numeric_limits<double>::quiet_NaN();
  }
  p.clock_ns = opt.clock_ns;
  std::istringstream in(text);
  std::string key;
  std::string error;
  std::vector<OutputSet::Handed> handed;
  while (in >> key) {
    if (key == "pending") {
      std::string line;
      std::getline(in, line);
      std::istringstream fields(line.substr(line.empty() ? 0 : 1));
      OutputSet::Handed h;
      std::getline(fields, h.what, '\t');
      std::getline(fields, h.target, '\t');
      std::getline(fields, h.tmp);
      handed.push_back(std::move(h));
      continue;
    }
    if (key == "kernel_cycles") {
      in >> p.kernel_cycles;
    } else if (key == "frame_cycles") {
      in >> p.frame_cycles;
    } else if (key == "wall_s") {
      in >> p.wall_s;
    } else if (key == "non_finite") {
      in >> p.non_finite_frame >> p.non_finite_vertex;
    } else if (key == "ref_distance") {
      // strtod, not >>: a non-finite state's distance is "nan", which >> would
      // fail on, losing the lines after it.
      std::string max, rms;
      in >> max >> rms;
      p.ref_max_distance = std::strtod(max.c_str(), nullptr);
      p.ref_rms_distance = std::strtod(rms.c_str(), nullptr);
    } else if (key == "phase") {
      std::string name;
      std::uint64_t cycles = 0;
      in >> name >> cycles;
      p.phases.emplace_back(name, cycles);
    } else if (key == "trace") {
      in >> p.trace;
    } else if (key == "trace_level") {
      in >> p.trace_level;
    } else if (key == "trace_bytes") {
      in >> p.trace_bytes;
    } else if (key == "error") {
      std::getline(in, error);
    }
  }
  // Taken over at once, so that a failure from here on removes them too; without
  // an open set (a sweep writing no report) committed at once.
  {
    std::optional<OutputSet> own;
    if (OutputSet::current() == nullptr) {
      own.emplace();
    }
    for (const OutputSet::Handed& h : handed) {
      OutputSet::current()->adopt(h);
    }
    if (own) {
      own->commit();
    }
  }
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0) || !error.empty()) {
    throw std::runtime_error("sweep point " + variant + " at " + std::to_string(mesh) + "x" + std::to_string(mesh) +
                             " failed:" + (error.empty() ? " the simulation process died" : error));
  }
  hls::OperatorTable ops = hls::OperatorTable::vitis_ultrascale_plus();
  for (const std::string& o : opt.op_overrides) {
    ops.apply_override(o);
  }
  const kernel::Scene scene = point_scene(opt, mesh, iterations);
  p.reference_model = scene.model == kernel::Model::Reference;
  // The design as built for the scene's datapath (a textbook one holds its velocities too).
  const hls::Resources res = make_design(variant, scene, ops)->resources(mesh);
  p.fits = res.fits(hls::vu9p());
  p.shortfall = res.shortfall(hls::vu9p());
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
    for (const std::uint32_t end : {lo, hi}) {
      if ((end & (end - 1)) != 0) {
        throw std::invalid_argument("mesh range '" + text + "': " + std::to_string(end) +
                                    " is not a power of two (LO:HI runs the powers of two from LO to HI; list other "
                                    "sizes with commas)");
      }
    }
    for (std::uint64_t n = lo; n <= hi; n *= 2) {
      out.push_back(static_cast<std::uint32_t>(n));
    }
    return out;
  }
  // Items split by hand: getline drops a trailing empty item ("32,").
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::uint32_t n = number(text.substr(start, end - start));
    if (std::find(out.begin(), out.end(), n) != out.end()) {
      throw std::invalid_argument("mesh list '" + text + "' lists " + std::to_string(n) + " twice");
    }
    out.push_back(n);
    start = end + 1;
  }
  return out;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> parse_extra_points(const std::string& text) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const auto at = item.find('@');
    const auto bad = [&] {
      return std::invalid_argument("bad point '" + item + "' in '" + text +
                                   "' (expected MESH@ITERATIONS, e.g. 32@96, mesh 2 to 46340, iterations 0 to 100000)");
    };
    if (at == std::string::npos) {
      throw bad();
    }
    std::uint32_t mesh = 0;
    try {
      mesh = parse_mesh_list(item.substr(0, at)).at(0);
    } catch (const std::exception&) {
      throw bad();
    }
    const std::string it = item.substr(at + 1);
    std::size_t used = 0;
    unsigned long iterations = 0;
    try {
      iterations = std::stoul(it, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (it.empty() || used != it.size() || iterations > 100000 ||
        item.substr(0, at).find_first_of(",:") != std::string::npos) {
      throw bad();
    }
    out.emplace_back(mesh, static_cast<std::uint32_t>(iterations));
  }
  if (out.empty()) {
    throw std::invalid_argument("empty list of extra points");
  }
  return out;
}

std::string trace_path(const SweepOptions& opt, const std::string& variant, std::uint32_t mesh,
                       std::uint32_t iterations) {
  std::string name = variant;
  std::replace(name.begin(), name.end(), ':', '-');
  const std::string it = iterations == 0 || iterations == opt.iterations ? "" : "-" + std::to_string(iterations) + "it";
  return opt.traces_dir.value_or(".") + "/" + name + "-" + std::to_string(mesh) + "x" + std::to_string(mesh) + it +
         ".vcd";
}

std::optional<TraceLevel> traced_level(const SweepOptions& opt, std::uint32_t mesh, std::uint32_t iterations) {
  if (iterations == opt.iterations &&
      std::find(opt.trace_meshes.begin(), opt.trace_meshes.end(), mesh) != opt.trace_meshes.end()) {
    return opt.trace.level;
  }
  if (opt.phase_traces) {
    return TraceLevel::Phase;
  }
  return std::nullopt;
}

const std::vector<PublishedFigure>& published_figures() {
  // shared/spec/hls-timing.md (the paper's Table 2 and its sweep); 42.004 ms is
  // the paper's "36x36" at 96 iterations, which is the 32x32 mesh.
  static const std::vector<PublishedFigure> figures = {
      {32, 1, 0.499, 0.946},  {64, 1, 1.998, 3.546},      {128, 1, 8.006, 15.3},   {256, 1, 32.065, 65.5},
      {512, 1, 128.0, 264.5}, {1024, 1, 514.0, 1196.083}, {32, 96, 42.004, 129.2},
  };
  return figures;
}

double published_hls_ms(std::uint32_t mesh, std::uint32_t iterations) {
  for (const PublishedFigure& f : published_figures()) {
    if (f.mesh == mesh && f.iterations == iterations) {
      return f.hls_ms;
    }
  }
  return 0.0;
}

double SweepPoint::published_ms() const {
  return clock_ns == 10.0 && variant == "paper" && reference_model ? published_hls_ms(mesh, iterations) : 0.0;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> sweep_points(const SweepOptions& opt) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> grid;
  for (std::uint32_t n : opt.meshes) {
    grid.emplace_back(n, opt.iterations);
  }
  for (const auto& e : opt.extra) {
    if (std::find(grid.begin(), grid.end(), e) == grid.end()) {
      grid.push_back(e);
    }
  }
  return grid;
}

std::vector<SweepPoint> run_sweep(const SweepOptions& opt) {
  const auto grid = sweep_points(opt);
  Progress progress("sweep", opt.variants.size() * grid.size(), opt.progress);
  std::vector<SweepPoint> points;
  for (const std::string& v : opt.variants) {
    for (const auto& [n, it] : grid) {
      progress.update(points.size(), v + " " + std::to_string(n) + "x" + std::to_string(n) + " x" + std::to_string(it));
      points.push_back(run_point(opt, v, n, it));
    }
  }
  progress.finish();
  return points;
}

std::vector<NativeTiming> time_native(const SweepOptions& opt, const std::vector<int>& thread_counts) {
  const auto grid = sweep_points(opt);
  Progress progress("native timing", grid.size() * thread_counts.size(), opt.progress);
  std::vector<NativeTiming> out;
  for (const auto& [n, it] : grid) {
    for (int threads : thread_counts) {
      progress.update(out.size(),
                      std::to_string(n) + "x" + std::to_string(n) + ", " + std::to_string(threads) + " thread(s)");
      const kernel::Scene scene = point_scene(opt, n, it);
      kernel::State state = kernel::make_grid(scene);
      const auto k = kernel::make_kernel(native_kernel(scene), scene, state, threads);
      k->frame(state); // warm-up: caches, pages, thread start
      std::vector<double> ms;
      double total = 0.0;
      while (ms.size() < 3 || (total < 0.2 && ms.size() < 50)) {
        const auto t0 = std::chrono::steady_clock::now();
        k->frame(state);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ms.push_back(s * 1e3);
        total += s;
      }
      std::sort(ms.begin(), ms.end());
      NativeTiming t;
      t.kernel = native_kernel(scene);
      t.mesh = n;
      t.iterations = it;
      t.threads = threads;
      t.ms_per_frame = ms[ms.size() / 2];
      t.frames = static_cast<int>(ms.size());
      out.push_back(t);
    }
  }
  progress.finish();
  return out;
}

namespace {
nlohmann::ordered_json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}
} // namespace

std::vector<std::string> sweep_report_paths(const std::string& path) {
  const std::string dot_less = json_path(path).substr(0, json_path(path).size() - 5);
  const std::string ext = path.substr(dot_less.size());
  return {path, phases_path(path), dot_less + "-native" + ext, json_path(path)};
}

void write_sweep_report(const std::string& path, const std::vector<SweepPoint>& points,
                        const std::vector<NativeTiming>& native, const std::string& tool, const std::string& scene,
                        int substeps) {
  std::ostringstream s;
  s << "variant,mesh,iterations,kernel_cycles,kernel_ms,published_ms,frame_cycles,frame_ms,fits,bram18k,uram,dsp,"
       "wall_s,ref_max_distance_m,ref_rms_distance_m,non_finite_frame,non_finite_vertex\n";
  nlohmann::ordered_json jp = nlohmann::ordered_json::array();
  char line[512];
  for (const SweepPoint& p : points) {
    const double pub = p.published_ms();
    char pubs[32] = "";
    if (pub > 0.0) {
      std::snprintf(pubs, sizeof pubs, "%.9g", pub);
    }
    char refs[64] = ",";
    if (std::isfinite(p.ref_max_distance)) {
      std::snprintf(refs, sizeof refs, "%.9g,%.9g", p.ref_max_distance, p.ref_rms_distance);
    }
    char bad[64] = ",";
    if (p.non_finite_frame >= 0) {
      std::snprintf(bad, sizeof bad, "%lld,%lld", static_cast<long long>(p.non_finite_frame),
                    static_cast<long long>(p.non_finite_vertex));
    }
    std::snprintf(line, sizeof line, "%s,%u,%u,%llu,%.9g,%s,%llu,%.9g,%s,%llu,%llu,%u,%.9g,%s,%s\n", p.variant.c_str(),
                  p.mesh, p.iterations, static_cast<unsigned long long>(p.kernel_cycles), p.kernel_ms(), pubs,
                  static_cast<unsigned long long>(p.frame_cycles), p.frame_ms(), p.fits ? "yes" : "no",
                  static_cast<unsigned long long>(p.bram18k), static_cast<unsigned long long>(p.uram), p.dsp, p.wall_s,
                  refs, bad);
    s << line;
    nlohmann::ordered_json phases = nlohmann::ordered_json::array();
    for (const auto& [name, cycles] : p.phases) {
      phases.push_back({{"name", name}, {"cycles", cycles}});
    }
    jp.push_back({{"variant", p.variant},
                  {"mesh", p.mesh},
                  {"iterations", p.iterations},
                  {"kernel_cycles", p.kernel_cycles},
                  {"kernel_ms", p.kernel_ms()},
                  {"published_ms", pub > 0.0 ? nlohmann::ordered_json(pub) : nlohmann::ordered_json(nullptr)},
                  {"frame_cycles", p.frame_cycles},
                  {"frame_ms", p.frame_ms()},
                  {"fits", p.fits},
                  {"shortfall", p.shortfall},
                  {"bram18k", p.bram18k},
                  {"uram", p.uram},
                  {"dsp", p.dsp},
                  {"wall_s", p.wall_s},
                  {"ref_max_distance_m", finite_or_null(p.ref_max_distance)},
                  {"ref_rms_distance_m", finite_or_null(p.ref_rms_distance)},
                  {"non_finite_frame", p.non_finite_frame >= 0 ? nlohmann::ordered_json(p.non_finite_frame)
                                                               : nlohmann::ordered_json(nullptr)},
                  {"non_finite_vertex", p.non_finite_frame >= 0 ? nlohmann::ordered_json(p.non_finite_vertex)
                                                                : nlohmann::ordered_json(nullptr)},
                  {"trace", p.trace.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(p.trace)},
                  {"phases", phases}});
  }
  std::ostringstream ph;
  ph << "variant,mesh,iterations,phase,cycles\n";
  for (const SweepPoint& p : points) {
    for (const auto& [name, cycles] : p.phases) {
      ph << p.variant << "," << p.mesh << "," << p.iterations << "," << name << "," << cycles << "\n";
    }
  }
  std::ostringstream nat;
  nat << "kernel,mesh,iterations,threads,ms_per_frame,frames\n";
  nlohmann::ordered_json jn = nlohmann::ordered_json::array();
  for (const NativeTiming& t : native) {
    std::snprintf(line, sizeof line, "%s,%u,%u,%d,%.9g,%d\n", t.kernel.c_str(), t.mesh, t.iterations, t.threads,
                  t.ms_per_frame, t.frames);
    nat << line;
    jn.push_back({{"kernel", t.kernel},
                  {"mesh", t.mesh},
                  {"iterations", t.iterations},
                  {"threads", t.threads},
                  {"ms_per_frame", t.ms_per_frame},
                  {"frames", t.frames}});
  }
  // The paper's figures beside the paper's model only (a textbook scene's
  // frame is other work).
  const bool reference =
      std::all_of(points.begin(), points.end(), [](const SweepPoint& p) { return p.reference_model; });
  nlohmann::ordered_json jpub = nlohmann::ordered_json::array();
  for (const PublishedFigure& f : reference ? published_figures() : std::vector<PublishedFigure>{}) {
    jpub.push_back({{"mesh", f.mesh}, {"iterations", f.iterations}, {"hls_ms", f.hls_ms}, {"cpp_ms", f.cpp_ms}});
  }
  const nlohmann::ordered_json j = {{"tool", tool},
                                    {"scene", scene},
                                    {"substeps", substeps},
                                    {"clock_ns", points.empty() ? 10.0 : points.front().clock_ns},
                                    {"units", nlohmann::ordered_json::parse(units_json())},
                                    {"points", jp},
                                    {"native", jn},
                                    {"published", jpub}};
  const auto paths = sweep_report_paths(path);
  // One set: all four replaced or none (tb/output.hpp).
  write_files_together({{paths[0], s.str(), "report"},
                        {paths[1], ph.str(), "report"},
                        {paths[2], nat.str(), "report"},
                        {paths[3], j.dump(1) + "\n", "report"}});
}

} // namespace clothsoc::tb
