#include "tb/report.hpp"

#include "tb/output.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace clothsoc::tb {

namespace {

constexpr const char* kFamilyNames[kernel::kFamilies] = {"edge", "bend", "diagonal"};

// JSON has no NaN or Inf: a non-finite metric (a run that blew up) is null.
nlohmann::ordered_json number(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

std::string g(double v) {
  if (std::isnan(v)) {
    return "nan"; // printf may say -nan
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

} // namespace

const std::vector<std::pair<std::string, std::string>>& unit_suffixes() {
  static const std::vector<std::pair<std::string, std::string>> units{
      {"_cycles", "accelerator clock cycles (clock_ns each)"},
      {"_ns", "nanoseconds"},
      {"_ms", "milliseconds"},
      {"_s", "seconds"},
      {"_m", "metres"},
      {"_frac", "a fraction, 0.01 = 1 % (stretch: |l - l0| / l0 of the rest length l0; energy growth: of the energy's "
                "scale, kernel/metrics.hpp)"},
      {"_j_per_kg", "joules per kilogram of vertex mass (every vertex has the same mass: the sums over the vertices of "
                    "0.5 |v|^2 and of -dot(gravity, p), the potential measured from z = 0)"},
      {"_m_per_s", "metres per second"},
      {"_m_per_n", "metres per newton (a compliance, the inverse of a stiffness)"},
      {"_frame", "a frame number"},
      {"_vertex", "a vertex index"},
      {"_vertices", "a count of vertices"},
      {"_ratio", "a ratio of two quantities of the same unit"},
  };
  return units;
}

std::string units_json() {
  nlohmann::ordered_json u = nlohmann::ordered_json::object();
  u["rule"] = kUnitsRule;
  for (const auto& [suffix, meaning] : unit_suffixes()) {
    u[suffix] = meaning;
  }
  return u.dump();
}

std::string phases_path(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) {
    return path + "-phases";
  }
  return path.substr(0, dot) + "-phases" + path.substr(dot);
}

std::string json_path(const std::string& csv_path) {
  const auto slash = csv_path.find_last_of('/');
  const auto dot = csv_path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) {
    return csv_path + ".json";
  }
  return csv_path.substr(0, dot) + ".json";
}

void write_run_report(const std::string& path, const RunReport& r) {
  std::ostringstream csv;
  csv << "frame,kernel_cycles,kernel_ms,host_seen_ms,frame_ms,wall_ms";
  for (const char* f : kFamilyNames) {
    csv << "," << f << "_mean_frac," << f << "_p99_frac," << f << "_max_frac";
  }
  csv << ",penetration_m,kinetic_j_per_kg,potential_j_per_kg,energy_j_per_kg,non_finite,saved_early_exit_cycles,"
         "saved_collision_cycles,saved_sleep_cycles\n";
  std::ostringstream ph;
  ph << "frame,phase,cycles,ms\n";
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (const FrameReport& f : r.frames) {
    const kernel::FrameMetrics& m = f.metrics;
    csv << f.frame << "," << f.kernel_cycles << "," << g(f.kernel_ms) << "," << g(f.host_seen_ms) << ","
        << g(f.frame_ms) << "," << g(f.wall_ms);
    // A timing-only frame has no metrics: empty CSV fields, null in the JSON.
    const auto metric = [&](double v) { return f.has_metrics ? g(v) : std::string(); };
    const auto jmetric = [&](double v) { return f.has_metrics ? number(v) : nlohmann::ordered_json(nullptr); };
    nlohmann::ordered_json stretch = nlohmann::ordered_json::object();
    for (int k = 0; k < kernel::kFamilies; ++k) {
      const kernel::StretchStats& s = m.stretch[static_cast<std::size_t>(k)];
      csv << "," << metric(s.mean) << "," << metric(s.p99) << "," << metric(s.max);
      stretch[kFamilyNames[k]] = {{"mean", jmetric(s.mean)}, {"p99", jmetric(s.p99)}, {"max", jmetric(s.max)}};
    }
    std::string saved_early, saved_collision, saved_sleep;
    nlohmann::ordered_json savings = nlohmann::ordered_json::object();
    for (const auto& [name, cycles] : f.savings) {
      (name == "early_exit" ? saved_early : name == "sleep" ? saved_sleep : saved_collision) = std::to_string(cycles);
      savings[name] = cycles;
    }
    csv << "," << metric(m.penetration) << "," << metric(m.energy.kinetic) << "," << metric(m.energy.potential) << ","
        << metric(m.energy.total) << "," << (f.has_metrics ? std::to_string(m.non_finite) : std::string()) << ","
        << saved_early << "," << saved_collision << "," << saved_sleep << "\n";
    nlohmann::ordered_json phases = nlohmann::ordered_json::array();
    for (const auto& [name, cycles] : f.phases) {
      const double ms = static_cast<double>(cycles) * r.clock_ns * 1e-6;
      ph << f.frame << "," << name << "," << cycles << "," << g(ms) << "\n";
      phases.push_back({{"name", name}, {"cycles", cycles}, {"ms", ms}});
    }
    frames.push_back(
        {{"frame", f.frame},
         {"kernel_cycles", f.kernel_cycles},
         {"kernel_ms", f.kernel_ms},
         {"host_seen_ms", f.host_seen_ms},
         {"frame_ms", f.frame_ms},
         {"wall_ms", f.wall_ms},
         {"stretch_frac", stretch},
         {"penetration_m", jmetric(m.penetration)},
         {"energy_j_per_kg",
          {{"kinetic", jmetric(m.energy.kinetic)},
           {"potential", jmetric(m.energy.potential)},
           {"total", jmetric(m.energy.total)}}},
         {"non_finite", f.has_metrics ? nlohmann::ordered_json(m.non_finite) : nlohmann::ordered_json(nullptr)},
         {"saved_cycles", savings},
         {"phases", phases}});
  }
  nlohmann::ordered_json j = {{"tool", r.tool},
                              {"mode", r.mode},
                              {"scene", r.scene},
                              {"kernel", r.kernel},
                              {"variant", r.variant},
                              {"n", r.n},
                              {"iterations", r.iterations},
                              {"substeps", r.substeps},
                              {"clock_ns", r.clock_ns},
                              {"units", nlohmann::ordered_json::parse(units_json())},
                              {"frames", frames}};
  // One set: all three replaced or none (tb/output.hpp).
  write_files_together({{path, csv.str(), "report"},
                        {phases_path(path), ph.str(), "report"},
                        {json_path(path), j.dump(1) + "\n", "report"}});
}

} // namespace clothsoc::tb
