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
//
// The textbook datapath: Jacobi, each stage a textbook step's iteration for a
// vertex from its neighbours in the previous stage's positions (the Jacobi
// order's summed, averaged corrections need nothing else), with a predict unit
// in front and a velocity unit behind that a stage uses when its iteration is
// a step's first (last). A frame's steps are a sequence of iterations (a step
// with none still takes one stage, for its predict and velocity), and a pass
// fuses the next D of them, across steps: temporal blocking over substeps, so
// with one iteration a step a pass runs D whole steps. The stream word in a
// pass is p and p* (v is needed only by predict, and v = (p* - p) / h after),
// with the pin bit, and with multipliers the six of the constraints the vertex
// owns; the multipliers wait between passes in a buffer of their own. A pass
// cannot stop short (the early exit's test is a reduction over the whole mesh,
// known only at a pass's end), so a textbook frame runs every started iteration.
#include "hls/library.hpp"
#include "hls/variant.hpp"

#include <algorithm>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace clothsoc::hls {

namespace {

class StreamingVariant final : public TimedVariant {
public:
  StreamingVariant(unsigned depth, const OperatorTable& ops) : TimedVariant("reference", ops), depth_(depth) {}

  FrameShape frame_shape() const override { return FrameShape::Streamed; }

  std::string datapath_refusal(const Datapath& d) const override {
    if (!d.textbook) {
      return TimedVariant::datapath_refusal(d);
    }
    if (d.order != kernel::Solver::Jacobi) {
      return "it streams the mesh through a pipeline of passes, so it cannot project in place (Gauss-Seidel, "
             "colored Gauss-Seidel); it runs Jacobi";
    }
    return {};
  }

  std::vector<BufferSpec> datapath_buffers(std::uint32_t max_n) const override {
    std::vector<BufferSpec> b = buffers(max_n);
    const Datapath& dp = datapath();
    if (!dp.textbook) {
      return b;
    }
    for (BufferSpec& s : b) {
      s.width_bits = 192 + (dp.pins ? 1 : 0) + (dp.multipliers ? 6 * 32 : 0); // p, p*, the pin, the multipliers
    }
    // The multipliers of the six constraints a vertex owns, in one word: read as it enters a pass.
    const std::vector<BufferSpec> extra = library::textbook_buffers(max_n, dp, 1, 6);
    b.insert(b.end(), extra.begin(), extra.end());
    return b;
  }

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
    if (datapath().textbook) {
      return textbook_plan(n, work);
    }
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
    if (datapath().textbook) {
      // D one-iteration steps: every stage predicts, solves and closes its step.
      return {time_loop(textbook_pass(n, std::vector<Slot>(depth_, Slot{true, true, true})), ops_)};
    }
    return {time_loop(pass(n, depth_, true), ops_)};
  }

protected:
  unsigned extra_dsp() const override {
    if (datapath().textbook) {
      return depth_ * textbook_dsp_per_stage();
    }
    return depth_ * dsp_per_stage() + 30; // the stages and the update stage
  }

private:
  // What one stage of a textbook pass does: its step's predict, an iteration,
  // its step's velocity.
  struct Slot {
    bool predict = false, solve = true, velocity = false;
  };

  std::vector<PlannedStep> textbook_plan(std::uint32_t n, const FrameWork& work) const {
    // Every step runs the iterations it was started with: a pass runs its fused
    // stages to the end, so an early exit saves nothing here (work.iterations
    // of a data-dependent frame counts those of every step).
    const std::uint32_t k = work.started != 0 ? work.started : work.iterations;
    std::vector<Slot> slots;
    for (std::uint32_t s = 0; s < datapath().substeps; ++s) {
      const std::uint32_t stages = std::max(k, 1u);
      for (std::uint32_t j = 0; j < stages; ++j) {
        slots.push_back({j == 0, k > 0, j + 1 == stages});
      }
    }
    std::vector<PlannedStep> steps;
    for (std::size_t first = 0, p = 0; first < slots.size(); first += depth_, ++p) {
      const std::vector<Slot> mine(slots.begin() + static_cast<std::ptrdiff_t>(first),
                                   slots.begin() + static_cast<std::ptrdiff_t>(std::min(slots.size(), first + depth_)));
      steps.push_back({Phase::Validate, "stream.pass" + std::to_string(p + 1), static_cast<int>(first), true,
                       textbook_pass(n, mine), 0});
    }
    return steps;
  }

  // A textbook pass: as pass(), each stage's latency its slot's chains and,
  // when it solves, its line buffer's delay; the pin bitmap read as a vertex
  // enters, the multipliers read as it enters and written as it leaves.
  LoopSpec textbook_pass(std::uint32_t n, const std::vector<Slot>& slots) const {
    LoopSpec l;
    l.name = "stream.pass";
    l.role = LoopRole::StreamPass;
    l.trips = std::uint64_t{n} * n;
    Dataflow d;
    d.add("store", {d.add("load_if")});
    l.body = d;
    const Datapath& dp = datapath();
    const unsigned predict = library::textbook_predict_body(dp).latency(ops_);
    const unsigned velocity = library::textbook_velocity_body().latency(ops_);
    const unsigned stage = library::textbook_jacobi_stage(dp).latency(ops_);
    l.arrays = {{"m_axi read port (a vertex a beat)", 1, 1}, {"m_axi write port", 1, 1}};
    for (std::size_t s = 0; s < slots.size(); ++s) {
      l.extra_latency += (slots[s].predict ? predict : 0) + (slots[s].velocity ? velocity : 0);
      if (slots[s].solve) {
        l.extra_latency += stage + static_cast<unsigned>(2 * n + 2);
        l.arrays.push_back(
            {"line buffer (one read, one write port)", 2, 2, {"stage" + std::to_string(s + 1) + ".line_buffer"}});
      }
    }
    if (dp.pins) {
      l.arrays.push_back({"pins (read as a vertex enters)", 1, 2, {"pins"}});
    }
    if (dp.multipliers) {
      l.arrays.push_back({"xpbd.lambda (read as a vertex enters, written as it leaves)", 2, 2, {"xpbd.lambda"}});
    }
    return l;
  }

  // DSP of a textbook stage at II=1 (an operator per operation): its
  // iteration, its predict unit and its velocity unit, counted from their dataflow.
  unsigned textbook_dsp_per_stage() const {
    unsigned dsp = 0;
    for (const Dataflow& d : {library::textbook_jacobi_stage(datapath()), library::textbook_predict_body(datapath()),
                              library::textbook_velocity_body()}) {
      for (const auto& [op, count] : d.op_counts()) {
        dsp += count * ops_.at(op).dsp;
      }
    }
    return dsp;
  }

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
