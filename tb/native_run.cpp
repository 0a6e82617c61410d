#include "tb/native_run.hpp"

#include "kernel/grid.hpp"
#include "kernel/topology.hpp"
#include "kernel/variants.hpp"
#include "tb/dump.hpp"
#include "tb/progress.hpp"

#include <chrono>
#include <memory>
#include <optional>
#include <stdexcept>

namespace clothsoc::tb {

NativeRunResult run_native(const NativeRunOptions& opt) {
  check_dump_frames(opt.dump_frames, opt.frames);
  // Opened before simulating, so an unwritable path costs nothing.
  std::unique_ptr<DumpWriter> dump;
  if (opt.dump_path) {
    dump = std::make_unique<DumpWriter>(*opt.dump_path);
  }
  const kernel::Scene& scene = opt.scene;
  kernel::State state = kernel::make_grid(scene);
  const std::string name = opt.kernel.empty() ? kernel::default_kernel(scene) : opt.kernel;
  const auto k = kernel::make_kernel(name, scene, state, opt.threads);

  NativeRunResult res;
  res.kernel = name;
  res.frames = opt.frames;
  if (dump && opt.dump_frames.count(0) != 0) {
    dump->write_frame(0, state);
  }
  const bool metrics = opt.metrics || opt.per_frame;
  std::optional<kernel::FrameMeter> meter;
  const auto measure = [&](int f) {
    if (metrics) {
      res.last = (*meter)(state);
      if (f > 0) {
        res.run.add(res.last);
      }
    }
    if (res.first_non_finite_frame < 0) {
      const std::int64_t v = metrics ? res.last.first_non_finite : kernel::first_non_finite(state);
      if (v >= 0) {
        res.first_non_finite_frame = f;
        res.first_non_finite_vertex = v;
      }
    }
  };
  if (metrics) {
    meter.emplace(scene);
  }
  measure(0);
  double wall = 0.0;
  Progress progress("running " + scene.name + " " + std::to_string(scene.n) + "x" + std::to_string(scene.n),
                    static_cast<std::uint64_t>(opt.frames), opt.progress);
  for (int f = 1; f <= opt.frames; ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    k->frame(state);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    wall += dt;
    measure(f);
    const kernel::FrameStats& st = k->last_stats();
    for (int it : st.iterations) {
      res.iterations_run += static_cast<std::uint64_t>(it);
    }
    res.iterations_asked += static_cast<std::uint64_t>(scene.iterations) * st.iterations.size();
    res.collisions_run += st.collided.size() - st.collisions_skipped();
    res.integrations_slept += st.slept;
    for (std::uint32_t row : st.integrated_rows) {
      res.integrations_asked += row;
    }
    if (opt.per_frame) {
      FrameReport r;
      r.frame = f;
      r.wall_ms = dt * 1e3;
      r.metrics = res.last;
      res.per_frame.push_back(std::move(r));
    }
    progress.update(static_cast<std::uint64_t>(f), "frames");
    if (dump && opt.dump_frames.count(f) != 0) {
      dump->write_frame(f, state);
    }
  }
  progress.finish();
  res.wall_seconds = wall;
  res.integrations_asked += res.integrations_slept;
  // The projections computed: the iterations the kernel ran (an early exit runs fewer).
  res.projections = static_cast<double>(kernel::constraint_count(scene.n)) * static_cast<double>(res.iterations_run);
  if (dump) {
    dump->commit();
  }
  return res;
}

} // namespace clothsoc::tb
