// Constraint projections per second of the kernels, at 32x32 to 1024x1024, one
// and 96 iterations per frame. The paper's C++ did 5-6 M projections per second
// (unoptimised, one thread of an i7-9750H); the counters below sit beside it.
#include "kernel/grid.hpp"
#include "kernel/reference.hpp"
#include "kernel/topology.hpp"
#include "kernel/variants.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <string>
#include <thread>

namespace {

using namespace clothsoc::kernel;

constexpr double kPaperCppProjectionsPerSecond = 5.5e6; // the paper's C++: 5-6 M/s

// proj/s: constraint projections per second. vs_paper_cpp: that rate over the
// paper's C++ rate, a plain ratio (a rate counter would print it with "/s"), from
// the wall time of the timed loop, `seconds`.
void set_counters(benchmark::State& st, int n, int iterations, double seconds) {
  const double per_frame = static_cast<double>(constraint_count(n)) * iterations;
  st.counters["proj/s"] = benchmark::Counter(per_frame, benchmark::Counter::kIsIterationInvariantRate);
  const double rate = seconds > 0.0 ? per_frame * static_cast<double>(st.iterations()) / seconds : 0.0;
  st.counters["vs_paper_cpp"] = benchmark::Counter(rate / kPaperCppProjectionsPerSecond);
}

void run_reference(benchmark::State& st, bool scalar, int threads) {
  const int n = static_cast<int>(st.range(0));
  const int iterations = static_cast<int>(st.range(1));
  Scene scene;
  scene.n = n;
  const State initial = make_grid(scene);
  ReferenceParams p;
  p.iterations = iterations;
  p.rest = rest_lengths(initial);
  ReferenceKernel kernel(threads);
  State s = initial;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : st) {
    if (scalar) {
      reference_frame_scalar(s, p);
    } else {
      kernel.frame(s, p);
    }
    benchmark::DoNotOptimize(s.x.data());
  }
  set_counters(st, n, iterations, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  st.SetLabel("paper C++: 5-6 M proj/s");
}

void BM_ReferenceScalar(benchmark::State& st) {
  run_reference(st, true, 1);
}
void BM_ReferenceFused1T(benchmark::State& st) {
  run_reference(st, false, 1);
}
void BM_ReferenceFusedAllT(benchmark::State& st) {
  run_reference(st, false, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
}

// Frames of the kernel `name` (kernel::make_kernel) on `scene` from its grid.
void time_frames(benchmark::State& st, const Scene& scene, const std::string& name, int threads) {
  State s = make_grid(scene);
  const auto kernel = make_kernel(name, scene, s, threads);
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : st) {
    kernel->frame(s);
    benchmark::DoNotOptimize(s.x.data());
  }
  set_counters(st, scene.n, scene.iterations,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  st.SetLabel("paper C++: 5-6 M proj/s");
}

// The other functional variants of the paper scene, through the variant interface.
void run_variant(benchmark::State& st, const char* name) {
  Scene scene;
  scene.n = static_cast<int>(st.range(0));
  scene.iterations = static_cast<int>(st.range(1));
  scene.sphere = SphereCollider{};
  time_frames(st, scene, name, 1);
}

void BM_ColoredGs1T(benchmark::State& st) {
  run_variant(st, "colored-gs");
}
void BM_Jacobi1T(benchmark::State& st) {
  run_variant(st, "jacobi");
}
void BM_GaussSeidel1T(benchmark::State& st) {
  run_variant(st, "gauss-seidel");
}

// The textbook model (gravity, inverse masses, the exact 1/sqrt, a sphere, one
// step a frame) in each projection order, on `threads` threads (PbdKernel's
// fast path: kernel/sweep.hpp).
void run_textbook(benchmark::State& st, Solver solver, int threads = 1) {
  Scene scene;
  scene.model = Model::Textbook;
  scene.solver = solver;
  scene.n = static_cast<int>(st.range(0));
  scene.iterations = static_cast<int>(st.range(1));
  scene.dt = 1.0f / 60.0f;
  scene.relaxation = 1.0f;
  scene.rsqrt = Rsqrt::Exact;
  scene.gravity = {0.0f, 0.0f, -9.81f};
  scene.sphere = SphereCollider{};
  time_frames(st, scene, to_string(solver), threads);
}

int all_threads() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void BM_TextbookJacobiAllT(benchmark::State& st) {
  run_textbook(st, Solver::Jacobi, all_threads());
}
void BM_TextbookColoredGsAllT(benchmark::State& st) {
  run_textbook(st, Solver::ColoredGaussSeidel, all_threads());
}

void BM_TextbookJacobi1T(benchmark::State& st) {
  run_textbook(st, Solver::Jacobi);
}
void BM_TextbookGaussSeidel1T(benchmark::State& st) {
  run_textbook(st, Solver::GaussSeidel);
}
void BM_TextbookColoredGs1T(benchmark::State& st) {
  run_textbook(st, Solver::ColoredGaussSeidel);
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int n : {32, 64, 128, 256, 512, 1024}) {
    for (int it : {1, 96}) {
      if (n >= 512 && it == 96) {
        continue; // minutes per point; 1 iteration already gives the rate
      }
      b->Args({n, it});
    }
  }
  b->ArgNames({"n", "iters"})->Unit(benchmark::kMillisecond)->UseRealTime();
}

// 1024x1024 at 16 iterations as well, for the fused reference and the textbook
// orders side by side (docs/bench-kernel.md): with one iteration a frame the
// per-vertex work outside the projection weighs more in the textbook frame.
void wide(benchmark::internal::Benchmark* b) {
  b->Args({1024, 16})->ArgNames({"n", "iters"})->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_ReferenceScalar)->Apply(sizes);
BENCHMARK(BM_ReferenceFused1T)->Apply(sizes);
BENCHMARK(BM_ReferenceFusedAllT)->Apply(sizes);
BENCHMARK(BM_ColoredGs1T)->Apply(sizes);
BENCHMARK(BM_Jacobi1T)->Apply(sizes);
BENCHMARK(BM_GaussSeidel1T)->Apply(sizes);
BENCHMARK(BM_TextbookJacobi1T)->Apply(sizes);
BENCHMARK(BM_TextbookGaussSeidel1T)->Apply(sizes);
BENCHMARK(BM_TextbookColoredGs1T)->Apply(sizes);
BENCHMARK(BM_TextbookJacobiAllT)->Apply(sizes);
BENCHMARK(BM_TextbookColoredGsAllT)->Apply(sizes);
BENCHMARK(BM_ReferenceFused1T)->Apply(wide);
BENCHMARK(BM_ReferenceFusedAllT)->Apply(wide);
BENCHMARK(BM_TextbookJacobi1T)->Apply(wide);
BENCHMARK(BM_TextbookGaussSeidel1T)->Apply(wide);
BENCHMARK(BM_TextbookColoredGs1T)->Apply(wide);
BENCHMARK(BM_TextbookJacobiAllT)->Apply(wide);
BENCHMARK(BM_TextbookColoredGsAllT)->Apply(wide);

} // namespace

BENCHMARK_MAIN();
