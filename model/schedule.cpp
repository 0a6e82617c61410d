#include "model/schedule.hpp"

#include <algorithm>

namespace clothsoc::model {

std::uint64_t pipelined_loop_cycles(std::uint64_t tc, std::uint64_t ii, std::uint64_t il) {
  if (tc == 0) {
    return 0;
  }
  return ii * (tc - 1) + std::max<std::uint64_t>(il > 0 ? il - 1 : 0, 1);
}

std::uint64_t pipeline_instance_cycles(std::uint64_t tc, std::uint64_t ii, std::uint64_t il) {
  return tc == 0 ? 0 : pipelined_loop_cycles(tc, ii, il) + 2;
}

const char* phase_name(Phase p) {
  switch (p) {
  case Phase::Idle:
    return "idle";
  case Phase::Load:
    return "load";
  case Phase::Update:
    return "update";
  case Phase::Validate:
    return "validate";
  case Phase::Collision:
    return "collision";
  case Phase::Store:
    return "store";
  case Phase::Done:
    return "done";
  }
  return "?";
}

namespace {

// Iteration latencies from the operator table (Vitis, 10 ns, UltraScale+):
// fadd/fsub 3, fmul 2, fsqrt 7, fdiv 8, fcmp 1, BRAM read 2.
constexpr std::uint64_t kUpdateLatency = 14;     // load, 3 fmul, 2 fadd, fcmp, select, 3 fmul, 3 fadd, store
constexpr std::uint64_t kRelaxLatency = 44;      // load, 3 fsub, 3 fmul, 2 fadd, fsqrt, fdiv, fmul, fsub, fmul, stores
constexpr std::uint64_t kCollisionLatency = 26;  // load, fmul, 2 fadd, fsqrt, fdiv, fcmp, fmul, store
constexpr std::uint64_t kIterationOverhead = 11; // FSM and call overhead per validation iteration

class SimpleSchedule final : public Schedule {
public:
  const std::string& name() const override { return name_; }

  std::vector<PhaseStep> compute_steps(std::uint32_t n, std::uint32_t iterations) const override {
    const std::uint64_t v = std::uint64_t{n} * n;
    std::vector<PhaseStep> steps;
    steps.push_back({Phase::Update, "update", pipeline_instance_cycles(v, 1, kUpdateLatency)});
    // The six passes' trip counts: (n-1)n, n(n-1), (n-2)n, n(n-2), (n-1)^2, (n-1)^2.
    const std::uint64_t m1 = n - 1;
    const std::uint64_t m2 = n >= 2 ? n - 2 : 0;
    const std::uint64_t trips[6] = {m1 * n, n * m1, m2 * n, n * m2, m1 * m1, m1 * m1};
    for (std::uint32_t it = 0; it < iterations; ++it) {
      std::uint64_t relax = 0;
      for (std::uint64_t tc : trips) {
        relax += pipeline_instance_cycles(tc, 2, kRelaxLatency);
      }
      const auto i = static_cast<int>(it);
      steps.push_back({Phase::Validate, "validate.copy", pipeline_instance_cycles(v, 2, 2), i});
      steps.push_back({Phase::Validate, "validate.relax", relax, i});
      steps.push_back({Phase::Collision, "validate.collision",
                       pipeline_instance_cycles(v, 1, kCollisionLatency) + kIterationOverhead, i});
    }
    return steps;
  }

  // The published structure's three vertex arrays (the kernel's local copy of
  // the input, the validation copy B, the output), 24-byte vertices.
  std::vector<BufferSpec> buffers(std::uint32_t max_n) const override {
    const std::uint64_t v = std::uint64_t{max_n} * max_n;
    std::vector<BufferSpec> specs;
    for (const char* name : {"vertices_local", "vertices_copy", "vertices_out"}) {
      BufferSpec b;
      b.name = name;
      b.depth = v;
      b.width_bits = 192;
      b.kind = MemoryKind::Auto;
      specs.push_back(b);
    }
    return specs;
  }

private:
  std::string name_ = "simple";
};

} // namespace

std::unique_ptr<Schedule> make_simple_schedule() {
  return std::make_unique<SimpleSchedule>();
}

} // namespace clothsoc::model
