#include "tb/soc_run.hpp"

#include "hls/registry.hpp"
#include "kernel/grid.hpp"
#include "tb/dump.hpp"
#include "tb/progress.hpp"
#include "tb/trace.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>

namespace clothsoc::tb {

namespace {

// Watches the accelerator's ap_done: per frame, the cycles and phases it
// reports, the wall time since the previous frame, and (per_frame) the metrics
// of the result it left in DDR, read directly (no bus traffic, no time).
class FrameWatch : public sc_core::sc_module {
public:
  std::vector<FrameReport> frames;
  std::int64_t first_non_finite_frame = -1, first_non_finite_vertex = -1;
  kernel::RunMetrics run; // the frames measured, in order

  FrameWatch(sc_core::sc_module_name name, Soc& soc, const kernel::Scene& scene, bool metrics, Progress* progress)
      : sc_core::sc_module(name), soc_(soc), scene_(scene), metrics_(metrics), progress_(progress),
        last_(std::chrono::steady_clock::now()) {
    SC_METHOD(on_done);
    sensitive << soc.accelerator.ap_done_port.posedge_event();
    dont_initialize();
  }

private:
  void start_of_simulation() override { last_ = std::chrono::steady_clock::now(); }

  void on_done() {
    const auto now = std::chrono::steady_clock::now();
    FrameReport f;
    f.frame = static_cast<int>(frames.size()) + 1;
    const model::Accelerator& a = soc_.accelerator;
    f.kernel_cycles = a.last_cycles();
    f.kernel_ms = static_cast<double>(f.kernel_cycles) * a.config().clock.to_seconds() * 1e3;
    for (const model::PhaseRecord& p : a.last_phases()) {
      f.phases.emplace_back(p.name, p.cycles);
    }
    f.wall_ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    f.savings = a.last_savings();
    f.has_metrics = metrics_ && !a.config().timing_only;
    const std::uint64_t out = a.last_args().vertices_out - kDdrBase;
    const std::uint64_t count = std::uint64_t{a.last_args().resolution} * a.last_args().resolution;
    const bool readable = a.last_args().resolution == static_cast<std::uint32_t>(scene_.n) &&
                          out + count * sizeof(kernel::PackedVertex) <= soc_.ddr.config().capacity_bytes;
    if (readable && !a.config().timing_only && (f.has_metrics || first_non_finite_frame < 0)) {
      // One state and one meter for the run: a frame allocates nothing.
      const auto* v = reinterpret_cast<const kernel::PackedVertex*>(soc_.ddr.data() + out);
      kernel::unpack_into(state_, scene_.n, v, count);
      if (f.has_metrics) {
        if (!meter_) {
          meter_.emplace(scene_);
        }
        f.metrics = (*meter_)(state_);
        run.add(f.metrics);
      }
      // Always: the first non-finite value is reported with its frame and vertex.
      if (first_non_finite_frame < 0) {
        if (const std::int64_t bad = kernel::first_non_finite(state_); bad >= 0) {
          first_non_finite_frame = f.frame;
          first_non_finite_vertex = bad;
        }
      }
    }
    frames.push_back(std::move(f));
    if (progress_ != nullptr) {
      progress_->update(frames.size(), "frames");
    }
  }

  Soc& soc_;
  const kernel::Scene& scene_;
  kernel::State state_;
  std::optional<kernel::FrameMeter> meter_; // made at the first frame that wants metrics
  bool metrics_;
  Progress* progress_;
  std::chrono::steady_clock::time_point last_;
};

} // namespace

std::string design_refusal(const std::string& variant, const kernel::Scene& scene) {
  if (scene.model == kernel::Model::Reference && scene.sphere &&
      (scene.sphere->radius != 1.0f || scene.sphere->center != std::array<float, 3>{0.0f, 0.0f, 0.0f})) {
    return "scene '" + scene.name +
           "': the paper's datapath collides with the unit sphere at the origin only (a textbook scene takes any "
           "sphere); run this scene with --native";
  }
  const std::unique_ptr<hls::TimedVariant> design = hls::make_variant(variant);
  const hls::Datapath datapath = hls::Datapath::of(scene);
  const std::string why = design->datapath_refusal(datapath);
  if (why.empty()) {
    return {};
  }
  const std::vector<std::string> can = hls::variants_carrying(datapath);
  std::string offer = "no variant carries it: run this scene with --native";
  if (!can.empty()) {
    offer = "variants that can: ";
    for (std::size_t k = 0; k < can.size(); ++k) {
      offer += (k == 0 ? "" : ", ") + can[k];
    }
  }
  return "scene '" + scene.name + "' needs " + datapath.describe() + "; variant " + design->name() +
         " cannot run it: " + why + " (" + offer + ")";
}

std::unique_ptr<hls::TimedVariant> make_design(const std::string& variant, const kernel::Scene& scene,
                                               const hls::OperatorTable& ops) {
  if (const std::string why = design_refusal(variant, scene); !why.empty()) {
    throw std::invalid_argument(why);
  }
  std::unique_ptr<hls::TimedVariant> design = hls::make_variant(variant, ops);
  design->set_datapath(hls::Datapath::of(scene));
  return design;
}

host::HostJob host_job(const kernel::Scene& scene, const kernel::State& initial, int frames) {
  const kernel::RestLengths rest = kernel::rest_lengths(initial);
  const auto packed = kernel::pack(initial);
  host::HostJob job;
  job.resolution = static_cast<std::uint32_t>(scene.n);
  job.initial_image.resize(packed.size() * sizeof(kernel::PackedVertex));
  std::memcpy(job.initial_image.data(), packed.data(), job.initial_image.size());
  job.time_step = scene.dt;
  job.iterations = static_cast<std::uint32_t>(scene.iterations);
  job.bias = scene.relaxation;
  job.constraint_two = rest.edge;
  job.constraint_dia = rest.diagonal;
  job.frames = frames;
  job.flags = (scene.sphere ? 0u : model::reg::kFlagNoCollider) | (scene.cull_collision ? model::reg::kFlagCull : 0u);
  job.tolerance = scene.tolerance;
  job.sleep_speed = scene.sleep_speed;
  job.sleep_steps = static_cast<std::uint32_t>(scene.sleep_steps);
  if (scene.model == kernel::Model::Textbook) {
    job.model = model::model_word(scene);
    job.substeps = static_cast<std::uint32_t>(scene.substeps);
    for (int k = 0; k < 3; ++k) {
      job.gravity[k] = scene.gravity[static_cast<std::size_t>(k)];
    }
    job.damping = scene.damping_per_frame ? *scene.damping_per_frame : scene.damping;
    job.compliance[0] = scene.compliance.stretch;
    job.compliance[1] = scene.compliance.shear;
    job.compliance[2] = scene.compliance.bend;
    if (scene.sphere) {
      for (int k = 0; k < 3; ++k) {
        job.sphere[k] = scene.sphere->center[static_cast<std::size_t>(k)];
      }
      job.sphere[3] = scene.sphere->radius;
    }
    if (scene.plane) {
      for (int k = 0; k < 3; ++k) {
        job.plane[k] = scene.plane->normal[static_cast<std::size_t>(k)];
      }
      job.plane[3] = scene.plane->offset;
    }
    if (!scene.pinned.empty()) {
      job.pins = host::pin_bitmap(job.resolution, kernel::pinned_indices(scene));
    }
    job.flags &= ~model::reg::kFlagNoCollider; // the textbook frame names its colliders in MODEL
  }
  return job;
}

SocRunResult run_soc(const SocRunOptions& opt) {
  const kernel::Scene& scene = opt.scene;
  hls::OperatorTable ops = hls::OperatorTable::vitis_ultrascale_plus();
  for (const std::string& o : opt.op_overrides) {
    ops.apply_override(o);
  }
  std::unique_ptr<hls::TimedVariant> design = make_design(opt.variant, scene, ops);
  if (opt.soc.accelerator.timing_only && (scene.cull_collision || scene.tolerance > 0.0f || scene.sleeps())) {
    throw std::invalid_argument("--timing-only: scene '" + scene.name +
                                "' culls collisions, exits early or lets vertices sleep, so its latency depends on "
                                "the data; run it without --timing-only");
  }
  check_dump_frames(opt.dump_frames, opt.frames);
  std::unique_ptr<DumpWriter> dump;
  if (opt.dump_path) {
    dump = std::make_unique<DumpWriter>(*opt.dump_path);
  }
  const kernel::State initial = kernel::make_grid(scene);
  if (dump && opt.dump_frames.count(0) != 0) {
    dump->write_frame(0, initial);
  }
  host::HostJob job = host_job(scene, initial, opt.frames);
  job.read_back = opt.dump_frames;
  job.read_back.insert(opt.frames); // the last frame, for the metrics
  SocRunResult res;
  job.on_frame = [&](int frame, const std::vector<std::uint8_t>& image) {
    const auto* v = reinterpret_cast<const kernel::PackedVertex*>(image.data());
    const kernel::State s = kernel::unpack(scene.n, v, image.size() / sizeof(kernel::PackedVertex));
    if (dump && opt.dump_frames.count(frame) != 0) {
      dump->write_frame(frame, s);
    }
    if (frame == opt.frames) {
      res.last = kernel::compute_metrics(scene, s);
      res.last_state = s;
    }
  };
  SocConfig cfg = opt.soc;
  cfg.accelerator.sleep = scene.sleeps(); // a sleeping scene runs on the design built with sleeping hardware
  if (opt.vcd_path) {
    if (opt.trace.level == TraceLevel::Cycle && !cfg.accelerator.cycle_accurate) {
      throw std::invalid_argument("a cycle-level trace shows the stepped pipelines: it needs --cycle-accurate");
    }
    check_trace_path(*opt.vcd_path);
    cfg.accelerator.trace_ports = opt.trace.level >= TraceLevel::Bus;
  }
  Soc soc("soc", cfg, std::move(design), std::move(job));
  std::unique_ptr<SocTrace> trace;
  if (opt.vcd_path) {
    trace = std::make_unique<SocTrace>(*opt.vcd_path, soc, opt.trace);
  }
  Progress progress("simulating " + scene.name + " " + std::to_string(scene.n) + "x" + std::to_string(scene.n),
                    static_cast<std::uint64_t>(opt.frames), opt.progress);
  progress.set_estimate(opt.estimated_seconds);
  std::unique_ptr<FrameWatch> watch;
  {
    watch = std::make_unique<FrameWatch>("frame_watch", soc, scene, opt.per_frame || opt.metrics,
                                         progress.active() ? &progress : nullptr);
  }
  const auto t0 = std::chrono::steady_clock::now();
  sc_core::sc_start();

  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.finish();
  if (!soc.host.finished()) {
    throw std::runtime_error(soc.host.failure().empty() ? "the SoC run ended before the host finished"
                                                        : soc.host.failure());
  }
  res.frames = soc.host.frames();
  res.phases = soc.accelerator.last_phases();
  res.ddr_bytes_read = soc.ddr.bytes_read();
  res.ddr_bytes_written = soc.ddr.bytes_written();
  res.allocation = soc.accelerator.allocation();
  res.savings = soc.accelerator.last_savings();
  res.first_non_finite_frame = watch->first_non_finite_frame;
  res.first_non_finite_vertex = watch->first_non_finite_vertex;
  res.run = watch->run;
  if (opt.per_frame) {
    res.per_frame = std::move(watch->frames);
    for (std::size_t k = 0; k < res.per_frame.size() && k < res.frames.size(); ++k) {
      res.per_frame[k].host_seen_ms = res.frames[k].kernel_seen.to_seconds() * 1e3;
      res.per_frame[k].frame_ms = res.frames[k].frame_time.to_seconds() * 1e3;
    }
  }
  if (trace) {
    trace->commit();
  }
  if (dump) {
    dump->commit();
  }
  return res;
}

} // namespace clothsoc::tb
