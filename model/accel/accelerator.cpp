#define SC_INCLUDE_DYNAMIC_PROCESSES
#include "model/accel/accelerator.hpp"

#include "kernel/scene.hpp"
#include "kernel/state.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <climits>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>
#include <utility>

namespace clothsoc::model {

namespace {
constexpr const char* kMsgType = "/clothsoc/model/accelerator";
constexpr std::uint64_t kVertexBytes = sizeof(clothsoc::kernel::PackedVertex); // 24
} // namespace

Accelerator::Accelerator(sc_core::sc_module_name name, const AcceleratorConfig& cfg,
                         std::unique_ptr<hls::Schedule> schedule)
    : sc_core::sc_module(name), regs("regs", cfg.clock * static_cast<double>(cfg.lite_latency_cycles)),
      m_axi("m_axi", cfg.port, cfg.clock, cfg.style), interrupt("interrupt"), phase_code("phase_code", 0),
      iteration("iteration", -1), substep("substep", -1), ap_start_port("ap_start", false),
      ap_idle_port("ap_idle", true), ap_done_port("ap_done", false), ap_ready_port("ap_ready", false),
      bytes_moved("bytes_moved", 0), cfg_(cfg), clock_(cfg.clock), schedule_(std::move(schedule)),
      stepper_("stepper", cfg.clock) {
  regs.interrupt(interrupt);
  built_ = schedule_->datapath();
  clothsoc::kernel::check_kernel_name(cfg_.kernel);
  if (cfg_.max_resolution < 2) {
    SC_REPORT_ERROR(kMsgType, "max_resolution must be at least 2");
  }
  // The same refusals the command line makes before elaborating (one predicate).
  if (const std::string why = hls::build_refusal(*schedule_, cfg_.sleep, cfg_.style == TimingStyle::ApproximatelyTimed);
      !why.empty()) {
    SC_REPORT_ERROR(kMsgType, why.c_str());
  }
  const std::vector<hls::BufferSpec> buffers = schedule_->built_buffers(cfg_.max_resolution, cfg_.sleep);
  allocation_ = hls::allocate(buffers, cfg_.device,
                              std::string(basename()) + " (" + schedule_->name() + ", N up to " +
                                  std::to_string(cfg_.max_resolution) + ")");
  try {
    if (cfg_.refuse_unfit) {
      hls::require_fit(allocation_);
    }
  } catch (const std::runtime_error& e) {
    SC_REPORT_ERROR(kMsgType, e.what());
  }
  if (cfg_.trace_ports) {
    for (const hls::BufferSpec& b : buffers) {
      port_buffers_.push_back(b.name);
      std::string signal = "ports_busy_" + b.name;
      std::replace(signal.begin(), signal.end(), '.', '_'); // '.' separates hierarchy levels
      ports_busy.push_back(std::make_unique<sc_core::sc_signal<double>>(signal.c_str(), 0.0));
    }
    port_values_.assign(port_buffers_.size(), 0.0);
    if (cfg_.cycle_accurate) {
      stepper_.observe_ports([this](const hls::LoopSpec& loop, const std::vector<unsigned>& busy) {
        std::fill(port_values_.begin(), port_values_.end(), 0.0);
        for (std::size_t k = 0; k < loop.arrays.size(); ++k) {
          for (const std::string& b : loop.arrays[k].buffers) {
            const auto it = std::find(port_buffers_.begin(), port_buffers_.end(), b);
            if (it != port_buffers_.end()) {
              port_values_[static_cast<std::size_t>(it - port_buffers_.begin())] +=
                  static_cast<double>(busy[k]) * loop.copies;
            }
          }
        }
        for (std::size_t k = 0; k < ports_busy.size(); ++k) {
          ports_busy[k]->write(port_values_[k]);
        }
      });
    }
  }
  // A loop's copies do not depend on the mesh: a small plan tells them.
  unsigned pes = 1;
  for (const hls::PlannedStep& s : schedule_->plan(4, 1u)) {
    pes = std::max(pes, s.is_loop ? s.loop.copies : 1u);
  }
  for (unsigned k = 0; pes > 1 && k < pes; ++k) {
    pe_busy.push_back(std::make_unique<sc_core::sc_signal<bool>>(("pe" + std::to_string(k) + "_busy").c_str(), false));
  }
  SC_THREAD(run);
  SC_METHOD(end_pulses);
  sensitive << pulse_end_;
  dont_initialize();
}

void Accelerator::end_pulses() {
  ap_done_port.write(false);
  ap_ready_port.write(false);
}

void Accelerator::show_ports(const std::vector<std::pair<std::string, double>>& busy) {
  if (!cfg_.trace_ports) {
    return;
  }
  std::fill(port_values_.begin(), port_values_.end(), 0.0);
  for (const auto& [buffer, ports] : busy) {
    const auto it = std::find(port_buffers_.begin(), port_buffers_.end(), buffer);
    if (it == port_buffers_.end()) {
      SC_REPORT_ERROR(kMsgType, ("a loop uses the ports of '" + buffer + "', which " + schedule_->name() +
                                 " does not declare among its buffers")
                                    .c_str());
      continue;
    }
    port_values_[static_cast<std::size_t>(it - port_buffers_.begin())] = ports;
  }
  for (std::size_t k = 0; k < ports_busy.size(); ++k) {
    ports_busy[k]->write(port_values_[k]);
  }
}

void Accelerator::show_loop_ports(const hls::LoopSpec& loop) {
  if (cfg_.trace_ports && !cfg_.cycle_accurate) {
    show_ports(hls::buffer_ports_busy(loop, hls::time_loop(loop, schedule_->operator_table()).ii));
  }
}

void Accelerator::enter(hls::Phase p, int it) {
  phase_code.write(static_cast<int>(p));
  iteration.write(it);
  if (p == hls::Phase::Load || p == hls::Phase::Done) {
    substep_ = -1;
  } else if (p == hls::Phase::Predict) {
    ++substep_;
  }
  substep.write(substep_);
}

std::uint32_t Accelerator::check(const KernelArgs& a) const {
  std::uint32_t err = 0;
  const auto finite_positive = [](float v) { return std::isfinite(v) && v > 0.0f; };
  if (a.resolution < 2 || std::uint64_t{a.range} != std::uint64_t{a.resolution} * a.resolution ||
      !finite_positive(a.time_step) || !finite_positive(a.bias) || !finite_positive(a.constraint_two) ||
      !finite_positive(a.constraint_dia)) {
    err |= kErrBadArgument;
  }
  if ((a.flags & ~(reg::kFlagNoCollider | reg::kFlagCull)) != 0 || !std::isfinite(a.tolerance) || a.tolerance < 0.0f) {
    err |= kErrBadArgument;
  }
  // Sleeping needs the design built with it, and a count its 8-bit counters hold.
  if (!std::isfinite(a.sleep_speed) || a.sleep_speed < 0.0f ||
      (a.sleep_speed > 0.0f && (!cfg_.sleep || a.sleep_steps < 1 ||
                                a.sleep_steps > static_cast<std::uint32_t>(clothsoc::kernel::kMaxSleepSteps)))) {
    err |= kErrBadArgument;
  }
  // The textbook words: known bits only, a known order, finite values, and a
  // frame the design was built for (hls::Datapath; prepare() checks the rest).
  if ((a.model & ~reg::kModelBits) != 0 || (a.model & reg::kModelOrderMask) >> reg::kModelOrderShift > 2) {
    err |= kErrBadArgument;
  } else if (!incompatibility(built_, datapath_of(a)).empty()) {
    err |= kErrBadArgument;
  }
  if (a.textbook()) {
    bool finite = std::isfinite(a.damping);
    for (int k = 0; k < 3; ++k) {
      finite = finite && std::isfinite(a.gravity[k]) && std::isfinite(a.compliance[k]);
    }
    for (int k = 0; k < 4; ++k) {
      finite = finite && std::isfinite(a.sphere[k]) && std::isfinite(a.plane[k]);
    }
    if (!finite || a.substeps < 1 || a.substeps > static_cast<std::uint32_t>(clothsoc::kernel::kMaxSubsteps) ||
        a.iterations > static_cast<std::uint32_t>(clothsoc::kernel::kMaxIterations) ||
        (a.flags & reg::kFlagNoCollider) != 0) {
      err |= kErrBadArgument; // the textbook frame names its colliders in MODEL
    }
    if ((a.model & reg::kModelPins) != 0 &&
        (a.pins % 4 != 0 || a.pins + reg::pin_bitmap_bytes(a.resolution) < a.pins)) {
      err |= kErrBadPointer;
    }
  }
  if (a.resolution > cfg_.max_resolution) {
    err |= kErrTooLarge;
  }
  const std::uint64_t bytes = std::uint64_t{a.resolution} * a.resolution * kVertexBytes;
  const auto bad_pointer = [&](std::uint64_t p) { return p % 4 != 0 || p + bytes < p; };
  if (bad_pointer(a.vertices_in) || bad_pointer(a.vertices_out)) {
    err |= kErrBadPointer;
  }
  return err;
}

namespace {

std::uint32_t bits_of(float f) {
  return std::bit_cast<std::uint32_t>(f);
}

// Every argument the frame's function depends on, bit for bit (a -0 gravity is
// not a +0 one; the pointers move every frame and do not count).
bool same_function(const KernelArgs& a, const KernelArgs& b) {
  bool same = a.resolution == b.resolution && a.iterations == b.iterations && a.range == b.range &&
              bits_of(a.time_step) == bits_of(b.time_step) && bits_of(a.bias) == bits_of(b.bias) &&
              bits_of(a.constraint_two) == bits_of(b.constraint_two) &&
              bits_of(a.constraint_dia) == bits_of(b.constraint_dia) && a.flags == b.flags &&
              bits_of(a.tolerance) == bits_of(b.tolerance) && bits_of(a.sleep_speed) == bits_of(b.sleep_speed) &&
              a.sleep_steps == b.sleep_steps && a.model == b.model && a.substeps == b.substeps &&
              bits_of(a.damping) == bits_of(b.damping);
  for (int k = 0; k < 3 && same; ++k) {
    same = bits_of(a.gravity[k]) == bits_of(b.gravity[k]) && bits_of(a.compliance[k]) == bits_of(b.compliance[k]);
  }
  for (int k = 0; k < 4 && same; ++k) {
    same = bits_of(a.sphere[k]) == bits_of(b.sphere[k]) && bits_of(a.plane[k]) == bits_of(b.plane[k]);
  }
  return same;
}

// The MODEL word's RSQRT and ORDER codes (register_map.hpp), both ways.
constexpr std::array<std::pair<std::uint32_t, clothsoc::kernel::Rsqrt>, 4> kRsqrtCodes{{
    {reg::kRsqrtQuake1, clothsoc::kernel::Rsqrt::Quake1},
    {reg::kRsqrtExact, clothsoc::kernel::Rsqrt::Exact},
    {reg::kRsqrtQuake0, clothsoc::kernel::Rsqrt::Quake0},
    {reg::kRsqrtQuake2, clothsoc::kernel::Rsqrt::Quake2},
}};
constexpr std::array<std::pair<std::uint32_t, clothsoc::kernel::Solver>, 3> kOrderCodes{{
    {reg::kOrderJacobi, clothsoc::kernel::Solver::Jacobi},
    {reg::kOrderGaussSeidel, clothsoc::kernel::Solver::GaussSeidel},
    {reg::kOrderColoredGs, clothsoc::kernel::Solver::ColoredGaussSeidel},
}};

// The value of `code` (the first entry's when none has it: ORDER 3 is refused by check()).
template <class T, std::size_t N>
T decoded(const std::array<std::pair<std::uint32_t, T>, N>& codes, std::uint32_t code) {
  for (const auto& [c, v] : codes) {
    if (c == code) {
      return v;
    }
  }
  return codes.front().second;
}

template <class T, std::size_t N>
std::uint32_t encoded(const std::array<std::pair<std::uint32_t, T>, N>& codes, T value) {
  for (const auto& [c, v] : codes) {
    if (v == value) {
      return c;
    }
  }
  return codes.front().first;
}

clothsoc::kernel::Rsqrt rsqrt_of(std::uint32_t model) {
  return decoded(kRsqrtCodes, (model & reg::kModelRsqrtMask) >> reg::kModelRsqrtShift);
}

clothsoc::kernel::Solver order_of(std::uint32_t model) {
  return decoded(kOrderCodes, (model & reg::kModelOrderMask) >> reg::kModelOrderShift);
}

} // namespace

std::uint32_t model_word(const clothsoc::kernel::Scene& scene) {
  if (scene.model != clothsoc::kernel::Model::Textbook) {
    return 0;
  }
  std::uint32_t w = reg::kModelTextbook;
  w |= encoded(kOrderCodes, scene.solver) << reg::kModelOrderShift;
  w |= encoded(kRsqrtCodes, scene.rsqrt) << reg::kModelRsqrtShift;
  w |= scene.sphere ? reg::kModelSphere : 0u;
  w |= scene.plane ? reg::kModelPlane : 0u;
  w |= scene.pinned.empty() ? 0u : reg::kModelPins;
  w |= scene.zero_length_guard ? 0u : reg::kModelNoGuard;
  w |= scene.damping_per_frame ? reg::kModelDampingPerFrame : 0u;
  return w;
}

hls::Datapath datapath_of(const KernelArgs& a) {
  hls::Datapath d = hls::Datapath::paper();
  d.rsqrt = rsqrt_of(a.model);
  if (!a.textbook()) {
    return d;
  }
  d.textbook = true;
  d.order = order_of(a.model);
  d.sphere = (a.model & reg::kModelSphere) != 0;
  d.plane = (a.model & reg::kModelPlane) != 0;
  d.pins = (a.model & reg::kModelPins) != 0;
  d.damping = a.damping != 0.0f;
  d.compliance = a.compliance[0] != 0.0f || a.compliance[1] != 0.0f || a.compliance[2] != 0.0f;
  d.multipliers = d.compliance && a.iterations > 1;
  d.substeps = a.substeps;
  return d;
}

std::string incompatibility(const hls::Datapath& built, const hls::Datapath& asked) {
  if (built.textbook != asked.textbook) {
    return built.textbook ? "the design is built for the textbook datapath, the frame asks for the paper's"
                          : "the design is built for the paper's datapath, the frame asks for the textbook one";
  }
  // The loop counts are registers (any substep count); multipliers kept across
  // iterations need the buffer the design was built with.
  hls::Datapath a = asked;
  a.substeps = built.substeps;
  if (built.multipliers && !a.multipliers) {
    a.multipliers = true;
  }
  if (a == built) {
    return {};
  }
  return "the design is built for " + built.describe() + ", the frame asks for " + asked.describe();
}

clothsoc::kernel::Scene Accelerator::scene_of(const KernelArgs& a) const {
  clothsoc::kernel::Scene scene;
  scene.name = "accelerator";
  scene.n = static_cast<int>(a.resolution);
  scene.dt = a.time_step;
  scene.iterations = static_cast<int>(std::min<std::uint32_t>(a.iterations, INT32_MAX));
  scene.relaxation = a.bias;
  scene.rsqrt = rsqrt_of(a.model);
  scene.zero_length_guard = (a.model & reg::kModelNoGuard) == 0;
  scene.cull_collision = (a.flags & reg::kFlagCull) != 0;
  scene.tolerance = a.tolerance;
  // The counters live in the design's buffers across frames; new arguments clear them.
  scene.sleep_speed = a.sleep_speed;
  scene.sleep_steps = a.sleep_speed > 0.0f ? static_cast<int>(a.sleep_steps) : scene.sleep_steps;
  if (!a.textbook()) {
    // The paper's frame: the reference model with the parameters the host
    // wrote, the unit sphere (or none).
    if ((a.flags & reg::kFlagNoCollider) == 0) {
      scene.sphere = clothsoc::kernel::SphereCollider{};
    }
    return scene;
  }
  scene.model = clothsoc::kernel::Model::Textbook;
  scene.solver = order_of(a.model);
  scene.substeps = static_cast<int>(std::min<std::uint32_t>(a.substeps, INT32_MAX));
  scene.gravity = {a.gravity[0], a.gravity[1], a.gravity[2]};
  if ((a.model & reg::kModelDampingPerFrame) != 0) {
    scene.damping_per_frame = a.damping;
  } else {
    scene.damping = a.damping;
  }
  scene.compliance = {a.compliance[0], a.compliance[1], a.compliance[2]};
  if ((a.model & reg::kModelSphere) != 0) {
    scene.sphere = clothsoc::kernel::SphereCollider{{a.sphere[0], a.sphere[1], a.sphere[2]}, a.sphere[3]};
  }
  if ((a.model & reg::kModelPlane) != 0) {
    scene.plane = clothsoc::kernel::PlaneCollider{{a.plane[0], a.plane[1], a.plane[2]}, a.plane[3]};
  }
  const int n = scene.n;
  for (std::size_t v = 0; (a.model & reg::kModelPins) != 0 && v < std::size_t{a.resolution} * a.resolution; ++v) {
    if (v / 8 < pins_.size() && (pins_[v / 8] >> (v % 8) & 1u) != 0) {
      scene.pinned.push_back({static_cast<int>(v) / n, static_cast<int>(v) % n});
    }
  }
  return scene;
}

std::uint32_t Accelerator::prepare(const KernelArgs& a) {
  if (prepared_ && same_function(a, kernel_args_) && pins_ == kernel_pins_) {
    return prepared_error_;
  }
  kernel_.reset();
  kernel_args_ = a;
  kernel_pins_ = pins_;
  prepared_ = true;
  prepared_error_ = 0;
  // Bits of the bitmap past the last vertex name pins outside the mesh.
  const std::uint64_t vertices = std::uint64_t{a.resolution} * a.resolution;
  for (std::uint64_t b = vertices; a.textbook() && (a.model & reg::kModelPins) != 0 && b < pins_.size() * 8; ++b) {
    if ((pins_[b / 8] >> (b % 8) & 1u) != 0) {
      prepared_error_ |= kErrBadArgument;
      break;
    }
  }
  scene_ = scene_of(a);
  // A textbook frame's arguments are refused as the kernel's own scene checks
  // would refuse them: one rule for what a frame may ask (a plane's normal unit
  // length, alpha / h^2 within float, damping in [0, 1), ...). The paper's
  // frame keeps the published kernel's checks (check()).
  if (a.textbook()) {
    try {
      clothsoc::kernel::validate_scene(scene_);
    } catch (const clothsoc::kernel::SceneError&) {
      prepared_error_ |= kErrBadArgument;
    }
  }
  return prepared_error_;
}

clothsoc::kernel::ClothKernel& Accelerator::kernel_for(const KernelArgs& a) {
  if (!kernel_) {
    // The paper's frame runs the variant's functional kernel; a textbook frame
    // the kernel of its order (what the variant was built to carry).
    const std::string name = a.textbook() ? clothsoc::kernel::default_kernel(scene_) : cfg_.kernel;
    const clothsoc::kernel::RestLengths rest{a.constraint_two, 2.0f * a.constraint_two, a.constraint_dia};
    kernel_ = clothsoc::kernel::make_kernel(name, scene_, rest);
  }
  return *kernel_;
}

// A frame's steps are the same frame after frame unless the data decide them
// (skips): building them (thousands of loops for a design that relaxes colour
// by colour) costs more than simulating them, so the last few are kept.
const std::vector<hls::PhaseStep>& Accelerator::steps_for(std::uint32_t n, const hls::FrameWork& work) {
  return steps_entry(n, work).steps;
}

namespace {
// The processing elements a step keeps busy: none for fixed FSM cycles.
unsigned step_pes(const hls::PlannedStep& s) {
  if (!s.is_loop) {
    return 0;
  }
  return s.loop.role == hls::LoopRole::Seam ? 1 : s.loop.copies;
}
} // namespace

const Accelerator::StepsCache& Accelerator::steps_entry(std::uint32_t n, const hls::FrameWork& work) {
  for (const StepsCache& c : steps_cache_) {
    if (c.n == n && c.work == work) {
      return c;
    }
  }
  if (steps_cache_.size() >= kStepsCache) {
    steps_cache_.pop_front();
  }
  StepsCache c{n, work, schedule_->compute_steps(n, work), {}};
  if (!pe_busy.empty()) {
    // The timed steps are the plan's, one for one; a schedule whose are not
    // shows no PE busy rather than the wrong ones.
    const std::vector<hls::PlannedStep> plan = schedule_->plan(n, work);
    c.pes.assign(c.steps.size(), 0);
    for (std::size_t k = 0; k < plan.size() && plan.size() == c.steps.size(); ++k) {
      c.pes[k] = step_pes(plan[k]);
    }
  }
  steps_cache_.push_back(std::move(c));
  return steps_cache_.back();
}

void Accelerator::show_pes(unsigned busy) {
  for (std::size_t k = 0; k < pe_busy.size(); ++k) {
    pe_busy[k]->write(k < busy);
  }
}

void Accelerator::run() {
  for (;;) {
    enter(hls::Phase::Idle);
    if (!regs.start_pending()) {
      wait(regs.start_event());
    }
    const KernelArgs args = regs.take_start();
    last_args_ = args;
    // The kernel samples ap_start on its own clock's edge (the host's writes
    // arrive on the bus clock, which need not share the kernel's period).
    const sc_dt::uint64 off = sc_core::sc_time_stamp().value() % clock_.period().value();
    if (off != 0) {
      wait(clock_.period() - sc_core::sc_time::from_value(off));
    }
    const sc_core::sc_time t0 = sc_core::sc_time_stamp();
    ap_start_port.write(true);
    ap_idle_port.write(false);
    ++runs_;
    last_phases_.clear();
    std::uint32_t err = check(args);
    // The datapath's loop counts (substeps) are registers: the schedule times
    // the frame asked for on the design built (check() refused any other).
    if (err == 0 && datapath_of(args) != schedule_->datapath()) {
      schedule_->set_datapath(datapath_of(args));
      steps_cache_.clear();
    }
    // The pin bitmap is read from DDR at the start of the load (time counted in
    // copy_in); the frame's function is then known and checked.
    std::uint64_t pin_cycles = 0;
    if (err == 0) {
      pins_.clear();
      if (args.textbook() && (args.model & reg::kModelPins) != 0) {
        enter(hls::Phase::Load);
        const sc_core::sc_time start = sc_core::sc_time_stamp();
        pins_.resize(reg::pin_bitmap_bytes(args.resolution));
        sc_core::sc_time local = sc_core::SC_ZERO_TIME;
        const AxiTransferResult r = m_axi.read(args.pins, pins_.data(), pins_.size(), local);
        wait(local);
        pin_cycles = clock_.to_cycles(sc_core::sc_time_stamp() - start);
        if (!r.ok()) {
          err |= r.status == tlm::TLM_ADDRESS_ERROR_RESPONSE ? kErrBadPointer : kErrDma;
        }
      }
      if (err == 0) {
        err |= prepare(args);
      }
    }
    if (err == 0) {
      const std::uint64_t n = args.resolution;
      const std::uint64_t bytes = n * n * kVertexBytes;
      image_.resize(bytes);
      std::map<std::string, std::uint64_t> fine;
      std::vector<std::string> fine_order;
      // The finer rows of the report, a row per loop with the numbers of repeated
      // loops dropped (validate.relax1..6 as validate.relax, stream.pass1..K as
      // stream.pass), in the order they first ran.
      const auto account_row = [&](const std::string& name, std::uint64_t cycles) {
        const std::string row = name.substr(0, name.find_last_not_of("0123456789") + 1);
        if (fine.find(row) == fine.end()) {
          fine_order.push_back(row);
        }
        fine[row] += cycles;
      };
      // What the frame runs: everything, unless the kernel skipped work (the
      // hardware then skips the same, FrameWork).
      hls::FrameWork work{
          args.iterations, {}, (args.flags & reg::kFlagCull) != 0, (args.flags & reg::kFlagNoCollider) != 0};
      work.sleep = args.sleep_speed > 0.0f;
      work.started = args.iterations;
      const bool data_dependent = work.cull || args.tolerance > 0.0f || work.sleep;
      if (cfg_.timing_only && data_dependent) {
        SC_REPORT_ERROR(kMsgType, "timing-only: this frame's latency depends on its data (collision culling, "
                                  "an early-exit tolerance or sleeping): it needs the physics computed");
      }
      // A copy phase: the DMA over the AXI port and the copy loop that consumes
      // (produces) its burst stream; the phase lasts as long as the slower one.
      const auto dma = [&](bool write, std::uint64_t address) {
        const sc_core::sc_time start = sc_core::sc_time_stamp();
        AxiTransferResult r;
        const auto transfer = [&] {
          sc_core::sc_time local = sc_core::SC_ZERO_TIME;
          r = write ? m_axi.write(address, image_.data(), bytes, local)
                    : m_axi.read(address, image_.data(), bytes, local);
          wait(local); // LT: the annotated completion; AT: already there (local is zero)
        };
        std::uint64_t phase = 0;
        show_loop_ports(write ? schedule_->copy_out_loop(args.resolution)
                              : schedule_->copy_in_loop(args.resolution, work.sleep));
        if (cfg_.cycle_accurate) {
          // The DMA runs in a process of its own while the copy loop is stepped.
          sc_core::sc_event dma_done;
          bool finished = false;
          sc_core::sc_spawn([&] {
            transfer();
            finished = true;
            dma_done.notify();
          });
          const hls::LoopSpec loop =
              write ? schedule_->copy_out_loop(args.resolution) : schedule_->copy_in_loop(args.resolution, work.sleep);
          stepper_.run(loop, schedule_->operator_table());
          if (!finished) {
            wait(dma_done);
          }
          phase = clock_.to_cycles(sc_core::sc_time_stamp() - start);
        } else {
          transfer();
          const std::uint64_t loop = write ? schedule_->copy_out_cycles(args.resolution)
                                           : schedule_->copy_in_cycles(args.resolution, work.sleep);
          const std::uint64_t bus = clock_.to_cycles(sc_core::sc_time_stamp() - start);
          if (loop > bus) {
            wait(clock_.to_time(loop - bus));
          }
          phase = std::max(loop, bus);
        }
        show_ports({});
        last_phases_.push_back({write ? "copy_out" : "copy_in", phase});
        bytes_moved.write(m_axi.bytes_moved());
        if (!r.ok()) {
          err |= r.status == tlm::TLM_ADDRESS_ERROR_RESPONSE ? kErrBadPointer : kErrDma;
        }
        return r.ok();
      };
      // The functional result: the frame the variant computes, on the loaded image.
      const auto compute_frame = [&] {
        if (cfg_.timing_only) {
          return; // the latency does not depend on the data (checked above)
        }
        // In place, in buffers kept between frames: a frame allocates nothing.
        auto* v = reinterpret_cast<clothsoc::kernel::PackedVertex*>(image_.data());
        clothsoc::kernel::unpack_into(state_, static_cast<int>(n), v, n * n);
        clothsoc::kernel::ClothKernel& k = kernel_for(args);
        k.frame(state_);
        clothsoc::kernel::pack_into(state_, v);
        if (data_dependent) {
          const clothsoc::kernel::FrameStats& st = k.last_stats();
          work.iterations = 0;
          for (int i : st.iterations) {
            work.iterations += static_cast<std::uint32_t>(i);
          }
          if (args.textbook()) {
            // Per step: each substep's solve stops on its own.
            work.step_iterations.assign(st.iterations.begin(), st.iterations.end());
          }
          work.collided = st.collided;
          work.integrated_rows = st.integrated_rows;
          work.step_rows = st.step_rows; // the textbook frame's: each step's predict walks its own list
        }
      };
      // The cycles each skip saved against the design that skips nothing (the
      // culling test can cost more than it saves: then the saving is negative).
      // `floor`: the cycles a step lasts at least (a streaming pass lasts as long
      // as its DMA when the bus binds, whatever the skips; 0: the loops alone).
      const auto record_savings = [&](std::uint64_t spent, std::uint64_t floor) {
        last_savings_.clear();
        if (!data_dependent && !work.no_collider) {
          return;
        }
        const auto total = [&](const hls::FrameWork& w) {
          std::uint64_t c = 0;
          for (const hls::PhaseStep& st : steps_for(args.resolution, w)) {
            c += std::max(st.cycles, floor);
          }
          return static_cast<std::int64_t>(c);
        };
        // Each skip against the frame with the ones before it: nothing skipped,
        // then the early exit, then sleeping (its update, or the textbook frame's
        // predict loops, against full ones, less what the classifying copy-in loop
        // or velocity loops add), then culling (the rest).
        const std::int64_t all = total(hls::FrameWork{args.iterations, {}, false, false});
        hls::FrameWork ran{work.iterations, {}, false, false};
        ran.step_iterations = work.step_iterations;
        ran.started = args.iterations;
        const std::int64_t run = total(ran);
        last_savings_.push_back({"early_exit", all - run});
        std::int64_t slept = run;
        if (work.sleep) {
          hls::FrameWork w = ran;
          w.sleep = true;
          w.integrated_rows = work.integrated_rows;
          w.step_rows = work.step_rows;
          slept = total(w); // the textbook frame: the classifying velocity loops included
          const auto classify = static_cast<std::int64_t>(schedule_->copy_in_cycles(args.resolution, true)) -
                                static_cast<std::int64_t>(schedule_->copy_in_cycles(args.resolution, false));
          last_savings_.push_back({"sleep", run - slept - classify});
        }
        last_savings_.push_back({"collision", slept - static_cast<std::int64_t>(spent)});
      };
      if (schedule_->streams()) {
        // Every pass streams the mesh in and out while its loop runs: the data of
        // the first read and of the last write are real, the others timing only.
        // The data arrive with the first pass; a skip decided by the kernel is
        // known once the first pass has computed the frame.
        std::vector<hls::PlannedStep> steps = schedule_->plan(args.resolution, args.iterations);
        std::uint64_t total = 0, bus_floor = 0;
        for (std::size_t k = 0; k < steps.size() && err == 0; ++k) {
          // A copy: a data-dependent frame re-plans `steps` after the first pass.
          const hls::PlannedStep step = steps[k];
          enter(step.phase, step.iteration);
          show_loop_ports(step.loop);
          const sc_core::sc_time start = sc_core::sc_time_stamp();
          sc_core::sc_time rd = sc_core::SC_ZERO_TIME;
          sc_core::sc_time wr = sc_core::SC_ZERO_TIME;
          const AxiTransferResult r = m_axi.read(args.vertices_in, k == 0 ? image_.data() : nullptr, bytes, rd);
          if (r.ok() && k == 0) {
            compute_frame();
            if (data_dependent) {
              steps = schedule_->plan(args.resolution, work);
            }
          }
          const AxiTransferResult w =
              r.ok() ? m_axi.write(args.vertices_out, k + 1 == steps.size() ? image_.data() : nullptr, bytes, wr) : r;
          if (!r.ok() || !w.ok()) {
            const auto status = r.ok() ? w.status : r.status;
            err |= status == tlm::TLM_ADDRESS_ERROR_RESPONSE ? kErrBadPointer : kErrDma;
          }
          if (cfg_.cycle_accurate) {
            stepper_.run(step.loop, schedule_->operator_table());
          } else {
            wait(clock_.to_time(hls::time_loop(step.loop, schedule_->operator_table()).cycles));
          }
          const sc_core::sc_time bus = std::max(rd, wr); // both streams started with the pass
          if (sc_core::sc_time_stamp() < start + bus) {
            wait(start + bus - sc_core::sc_time_stamp());
          }
          const std::uint64_t c = clock_.to_cycles(sc_core::sc_time_stamp() - start);
          bus_floor = std::max(bus_floor, clock_.to_cycles(bus));
          total += c;
          account_row(step.name, c);
        }
        show_ports({});
        record_savings(total, bus_floor);
        last_phases_.push_back({"copy_in", pin_cycles});
        last_phases_.push_back({"update", 0});
        last_phases_.push_back({"validate", total});
        last_phases_.push_back({"copy_out", 0});
        for (const std::string& name : fine_order) {
          last_phases_.push_back({name, fine[name]});
        }
      } else if (enter(hls::Phase::Load), dma(false, args.vertices_in)) {
        last_phases_.back().cycles += pin_cycles;
        compute_frame();
        // Its cycles: the schedule's steps, in order; timed from the loops' closed
        // form, or stepped cycle by cycle.
        std::uint64_t update = 0, validate = 0;
        // "update" is the integration: the paper's update loop, or the textbook
        // frame's predict and velocity loops around each step's solve.
        const auto account = [&](hls::Phase phase, const std::string& name, std::uint64_t cycles) {
          const bool integrates =
              phase == hls::Phase::Update || phase == hls::Phase::Predict || phase == hls::Phase::Velocity;
          (integrates ? update : validate) += cycles;
          if (phase != hls::Phase::Update) {
            account_row(name, cycles);
          }
        };
        if (cfg_.cycle_accurate) {
          for (const hls::PlannedStep& step : schedule_->plan(args.resolution, work)) {
            enter(step.phase, step.iteration);
            show_pes(step_pes(step));
            const std::uint64_t c = step.is_loop ? stepper_.run(step.loop, schedule_->operator_table())
                                                 : (stepper_.idle(step.fixed_cycles), step.fixed_cycles);
            account(step.phase, step.name, c);
          }
        } else {
          const StepsCache& planned = steps_entry(args.resolution, work);
          for (std::size_t k = 0; k < planned.steps.size(); ++k) {
            const hls::PhaseStep& step = planned.steps[k];
            enter(step.phase, step.iteration);
            show_pes(k < planned.pes.size() ? planned.pes[k] : 0);
            show_ports(step.ports_busy);
            wait(clock_.to_time(step.cycles));
            account(step.phase, step.name, step.cycles);
          }
        }
        show_ports({});
        show_pes(0);
        record_savings(update + validate, 0);
        last_phases_.push_back({"update", update});
        last_phases_.push_back({"validate", validate});
        enter(hls::Phase::Store);
        dma(true, args.vertices_out);
        for (const std::string& name : fine_order) {
          last_phases_.push_back({name, fine[name]});
        }
      }
    }
    enter(hls::Phase::Done);
    last_cycles_ = clock_.to_cycles(sc_core::sc_time_stamp() - t0);
    bytes_moved.write(m_axi.bytes_moved());
    ap_start_port.write(false);
    ap_done_port.write(true);
    ap_ready_port.write(true);
    ap_idle_port.write(true);
    pulse_end_.notify(clock_.period());
    regs.finish(err, last_cycles_);
  }
}

} // namespace clothsoc::model
