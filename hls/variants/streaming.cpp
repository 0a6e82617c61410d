// Rows streamed from DDR through line buffers, D iterations fused (temporal
// blocking): a chain of D stencil stages, each holding four rows of positions
// (the constraints of vertex row r reach rows r-2..r+1, so a stage emits row r
// once row r+2 has arrived) and computing one vertex a cycle: its six
// constraints' corrections added in the reference's order and the collision.
// Because every iteration is the reference's Jacobi step over the whole grid,
// the fused stages compute exactly the reference (functional kernel
// "reference": bit-exact). A pass streams the mesh in and out once: K iterations
// take ceil(K / D) passes, the first with the update stage in front.
//
// Its frame is not copy in / compute / copy out: it derives from TimedVariant
// and declares its own plan, with frame_shape() Streamed.
#include "hls/library.hpp"
#include "hls/variant.hpp"

#include <algorithm>
#include <memory>
#include <string>

namespace clothsoc::hls {

namespace {

class StreamingVariant final : public TimedVariant {
public:
  StreamingVariant(unsigned depth, const OperatorTable& ops) : TimedVariant("reference", ops), depth_(depth) {}

  FrameShape frame_shape() const override { return FrameShape::Streamed; }

  std::vector<BufferSpec> buffers(std::uint32_t max_n) const override {
    std::vector<BufferSpec> b;
    for (unsigned d = 0; d < depth_; ++d) {
      BufferSpec s;
      s.name = "stage" + std::to_string(d + 1) + ".line_buffer";
      s.depth = 4ull * max_n; // four rows
      s.width_bits = 192;     // position and velocity of a vertex
      s.kind = MemoryKind::Auto;
      s.one_read_one_write = true;
      b.push_back(s);
    }
    return b;
  }

  using TimedVariant::plan;
  // The collision is a stage of the pipeline: skipping it saves no cycle. An
  // early exit saves the passes after the one it falls in (a pass runs its D
  // fused iterations to the end).
  std::vector<PlannedStep> plan(std::uint32_t n, const FrameWork& work) const override {
    std::vector<PlannedStep> steps;
    const std::uint32_t iterations = work.iterations;
    const std::uint32_t started = std::max(work.started_iterations(), iterations);
    const std::uint32_t passes = iterations == 0 ? 1 : (iterations + depth_ - 1) / depth_;
    for (std::uint32_t p = 0; p < passes; ++p) {
      // A pass runs its stages to the end: those the started frame gave it.
      const std::uint32_t stages = iterations == 0 ? 0 : std::min(depth_, started - p * depth_);
      steps.push_back({Phase::Validate, "stream.pass" + std::to_string(p + 1), static_cast<int>(p * depth_), true,
                       pass(n, stages, p == 0), 0});
    }
    return steps;
  }

  // The first pass with all D stages (the largest loop of a frame; the stages'
  // operators are extra_dsp()).
  std::vector<LoopTiming> loop_timings(std::uint32_t n) const override {
    return {time_loop(pass(n, depth_, true), ops_)};
  }

protected:
  unsigned extra_dsp() const override { return depth_ * dsp_per_stage() + 30; } // the stages and the update stage

private:
  // One pass: N^2 trips (a vertex each), II=1 (a vertex in one beat of the
  // 256-bit read and write ports); the iteration latency is the stages' chains
  // plus each stage's line-buffer delay of 2N + 2 vertices.
  LoopSpec pass(std::uint32_t n, std::uint32_t stages, bool with_update) const {
    LoopSpec l;
    l.name = "stream.pass";
    l.role = LoopRole::StreamPass;
    l.trips = std::uint64_t{n} * n;
    Dataflow d;
    const int last = d.add("load_if");
    if (with_update) {
      l.extra_latency += library::update_body().latency(ops_); // the update stage in front
    }
    const unsigned stage_chain = stage_latency();
    l.extra_latency += stages * (stage_chain + static_cast<unsigned>(2 * n + 2));
    d.add("store", {last});
    l.body = d;
    l.arrays = {{"m_axi read port (a vertex a beat)", 1, 1}, {"m_axi write port", 1, 1}};
    for (unsigned s = 0; s < stages; ++s) {
      // Each stage writes the vertex into its line buffer and reads the one 2N + 2 back.
      l.arrays.push_back(
          {"line buffer (one read, one write port)", 2, 2, {"stage" + std::to_string(s + 1) + ".line_buffer"}});
    }
    return l;
  }

  // One stage's chain for a vertex: the six constraints' corrections, computed
  // in parallel (each the reference's relax with the Quake rsqrt), added into
  // the vertex in order (12 dependent adds per coordinate), then the collision.
  unsigned stage_latency() const {
    Dataflow d;
    const auto p = d.lanes("load", 6);
    std::vector<int> dx;
    for (int k = 0; k < 3; ++k) {
      dx.push_back(d.add("fsub", {p[static_cast<std::size_t>(k)], p[static_cast<std::size_t>(k + 3)]}));
    }
    std::vector<int> sq;
    for (int k = 0; k < 3; ++k) {
      sq.push_back(d.add("fmul", {dx[static_cast<std::size_t>(k)]}));
    }
    const int n2 = d.add("fadd", {d.add("fadd", {sq[0], sq[1]}), sq[2]});
    const int f = d.add("fmul", {d.add("fsub", {d.add("fmul", {library::quake_rsqrt(d, n2)})})});
    int acc = d.add("fmul", {dx[0], f});
    for (int k = 0; k < 12; ++k) {
      acc = d.add("fadd", {acc});
    }
    std::vector<int> q;
    for (int k = 0; k < 3; ++k) {
      q.push_back(d.add("fmul", {acc}));
    }
    const int r2 = d.add("fadd", {d.add("fadd", {q[0], q[1]}), q[2]});
    const int sc = library::quake_rsqrt(d, r2);
    d.add("store", {d.add("select", {d.add("fcmp", {sc}), d.add("fmul", {acc, sc})})});
    return d.latency(ops_);
  }

  // DSP per stage at II=1: six constraints (each 3 fsub, 3 fmul, 2 fadd, the
  // Quake rsqrt's 4 fmul and 1 fsub, 2 fmul and 1 fsub for f, 3 fmul for d*f),
  // 12 adds per coordinate into the vertex, and the collision (3 fmul, 2 fadd,
  // rsqrt 4 fmul + 1 fsub, 3 fmul); the update stage's 30.
  unsigned dsp_per_stage() const {
    const unsigned fmul = 6 * (3 + 4 + 2 + 3) + (3 + 4 + 3);
    const unsigned faddsub = 6 * (3 + 2 + 1 + 1) + 36 + (2 + 1);
    return fmul * ops_.at("fmul").dsp + faddsub * ops_.at("fadd").dsp;
  }

  unsigned depth_;
};

} // namespace

std::unique_ptr<TimedVariant> make_streaming(unsigned depth, const OperatorTable& ops) {
  return std::make_unique<StreamingVariant>(depth, ops);
}

} // namespace clothsoc::hls
