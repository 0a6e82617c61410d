#include "tb/soc_run.hpp"

#include "kernel/grid.hpp"
#include "model/variants.hpp"
#include "tb/dump.hpp"
#include "tb/trace.hpp"

#include <chrono>
#include <cstring>
#include <stdexcept>

namespace clothsoc::tb {

SocRunResult run_soc(const SocRunOptions& opt) {
  const kernel::Scene& scene = opt.scene;
  if (scene.model != kernel::Model::Reference || scene.rsqrt != kernel::Rsqrt::Quake1 || !scene.sphere) {
    throw std::invalid_argument("scene '" + scene.name +
                                "': the accelerator implements the paper's kernel (the reference model with the "
                                "Quake rsqrt and the unit sphere); run this scene with --native");
  }
  check_dump_frames(opt.dump_frames, opt.frames);
  std::unique_ptr<DumpWriter> dump;
  if (opt.dump_path) {
    dump = std::make_unique<DumpWriter>(*opt.dump_path);
  }
  const kernel::State initial = kernel::make_grid(scene);
  const kernel::RestLengths rest = kernel::rest_lengths(initial);
  if (dump && opt.dump_frames.count(0) != 0) {
    dump->write_frame(0, initial);
  }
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
  job.frames = opt.frames;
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
  model::OperatorTable ops = model::OperatorTable::vitis_ultrascale_plus();
  for (const std::string& o : opt.op_overrides) {
    ops.apply_override(o);
  }
  SocConfig cfg = opt.soc;
  if (opt.vcd_path) {
    if (opt.trace.level == TraceLevel::Cycle && !cfg.accelerator.cycle_accurate) {
      throw std::invalid_argument("a cycle-level trace shows the stepped pipelines: it needs --cycle-accurate");
    }
    check_trace_path(*opt.vcd_path);
    cfg.accelerator.trace_ports = opt.trace.level >= TraceLevel::Bus;
  }
  Soc soc("soc", cfg, model::make_variant(opt.variant, ops), std::move(job));
  std::unique_ptr<SocTrace> trace;
  if (opt.vcd_path) {
    trace = std::make_unique<SocTrace>(*opt.vcd_path, soc, opt.trace);
  }
  const auto t0 = std::chrono::steady_clock::now();
  sc_core::sc_start();

  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!soc.host.finished()) {
    throw std::runtime_error(soc.host.failure().empty() ? "the SoC run ended before the host finished"
                                                        : soc.host.failure());
  }
  res.frames = soc.host.frames();
  res.phases = soc.accelerator.last_phases();
  res.ddr_bytes_read = soc.ddr.bytes_read();
  res.ddr_bytes_written = soc.ddr.bytes_written();
  res.allocation = soc.accelerator.allocation();
  if (trace) {
    trace->commit();
  }
  if (dump) {
    dump->commit();
  }
  return res;
}

} // namespace clothsoc::tb
