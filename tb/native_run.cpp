#include "tb/native_run.hpp"

#include "kernel/grid.hpp"
#include "kernel/topology.hpp"
#include "kernel/variants.hpp"
#include "tb/dump.hpp"
#include "tb/progress.hpp"

#include <chrono>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>

namespace clothsoc::tb {

namespace {

// The metrics of one frame at a time, on a thread of their own: hand_over(f, s)
// waits for the frame before (and returns its metrics), copies s, and starts
// measuring it; finish() returns the last. An exception of the meter's is
// rethrown by the call that would have returned its frame.
class MetricsStage {
public:
  using Done = std::optional<std::pair<int, kernel::FrameMetrics>>;

  explicit MetricsStage(kernel::FrameMeter& meter) : meter_(meter), worker_([this] { work(); }) {}
  ~MetricsStage() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    worker_.join();
  }

  Done hand_over(int frame, const kernel::State& s) {
    Done done = wait_idle();
    copy_ = s; // the kernel goes on with s at once
    {
      std::lock_guard<std::mutex> lock(mutex_);
      frame_ = frame;
      busy_ = true;
    }
    cv_.notify_all();
    return done;
  }

  Done finish() { return wait_idle(); }

private:
  Done wait_idle() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return !busy_; });
    if (error_) {
      std::exception_ptr e = error_;
      error_ = nullptr;
      std::rethrow_exception(e);
    }
    Done done;
    if (frame_ >= 0) {
      done.emplace(frame_, result_);
      frame_ = -1;
    }
    return done;
  }

  void work() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      cv_.wait(lock, [this] { return busy_ || stop_; });
      if (stop_ && !busy_) {
        return;
      }
      lock.unlock();
      kernel::FrameMetrics m;
      std::exception_ptr error;
      try {
        m = meter_(copy_);
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      result_ = m;
      error_ = error;
      busy_ = false;
      cv_.notify_all();
    }
  }

  kernel::FrameMeter& meter_;
  kernel::State copy_;
  std::mutex mutex_;
  std::condition_variable cv_;
  int frame_ = -1; // the frame being measured or measured and not yet returned
  bool busy_ = false, stop_ = false;
  kernel::FrameMetrics result_;
  std::exception_ptr error_;
  std::thread worker_; // last: starts once the rest is ready
};

} // namespace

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
  // Frame f's metrics, taken in frame order (RunMetrics adds them in order).
  const auto take = [&](int f, const kernel::FrameMetrics& m) {
    res.last = m;
    if (f > 0) {
      res.run.add(res.last);
      if (opt.per_frame) {
        res.per_frame[static_cast<std::size_t>(f - 1)].metrics = m;
      }
    }
    if (res.first_non_finite_frame < 0 && m.first_non_finite >= 0) {
      res.first_non_finite_frame = f;
      res.first_non_finite_vertex = m.first_non_finite;
    }
  };
  const auto scan = [&](int f) { // without metrics: only the first non-finite vertex
    if (res.first_non_finite_frame < 0) {
      if (const std::int64_t v = kernel::first_non_finite(state); v >= 0) {
        res.first_non_finite_frame = f;
        res.first_non_finite_vertex = v;
      }
    }
  };
  if (metrics) {
    meter.emplace(scene);
    take(0, (*meter)(state));
  } else {
    scan(0);
  }
  // With a core to spare, a frame's metrics are measured on a copy of its state
  // by a thread of their own while the kernel computes the next frame; the
  // figures are the same (the same meter, the same state, in frame order).
  const unsigned cores = std::thread::hardware_concurrency();
  std::unique_ptr<MetricsStage> stage;
  if (metrics && opt.frames > 1 && cores > static_cast<unsigned>(opt.threads)) {
    stage = std::make_unique<MetricsStage>(*meter);
  }
  const auto measure = [&](int f) {
    if (stage) {
      if (auto done = stage->hand_over(f, state)) {
        take(done->first, done->second);
      }
    } else if (metrics) {
      take(f, (*meter)(state));
    } else {
      scan(f);
    }
  };
  double wall = 0.0;
  Progress progress("running " + scene.name + " " + std::to_string(scene.n) + "x" + std::to_string(scene.n),
                    static_cast<std::uint64_t>(opt.frames), opt.progress);
  progress.set_estimate(opt.estimated_seconds);
  for (int f = 1; f <= opt.frames; ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    k->frame(state);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    wall += dt;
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
      res.per_frame.push_back(std::move(r)); // its metrics: take()
    }
    measure(f);
    progress.update(static_cast<std::uint64_t>(f), "frames");
    if (dump && opt.dump_frames.count(f) != 0) {
      dump->write_frame(f, state);
    }
  }
  if (stage) {
    if (auto done = stage->finish()) {
      take(done->first, done->second);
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
