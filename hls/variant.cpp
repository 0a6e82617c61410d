#include "hls/variant.hpp"

#include "hls/library.hpp"

#include <algorithm>
#include <bit>
#include <map>
#include <utility>

namespace clothsoc::hls {

bool Resources::fits(const Device& d) const {
  return memory.fits() && dsp <= static_cast<unsigned>(d.dsp);
}

std::string Resources::shortfall(const Device& d) const {
  std::string s = memory.fits() ? "" : memory.shortfall();
  if (dsp > static_cast<unsigned>(d.dsp)) {
    s += (s.empty() ? "" : "; ") + std::string("needs ") + with_thousands(dsp) + " DSP, the " + d.name + " has " +
         with_thousands(static_cast<std::uint64_t>(d.dsp));
  }
  return s;
}

TimedVariant::TimedVariant(std::string functional, OperatorTable ops)
    : ops_(std::move(ops)), functional_(std::move(functional)) {}

void TimedVariant::set_identity(std::string name, std::string summary) {
  name_ = std::move(name);
  summary_ = std::move(summary);
}

std::uint64_t TimedVariant::copy_in_cycles(std::uint32_t n, bool sleep) const {
  return time_loop(copy_in_loop(n, sleep), ops_).cycles;
}

std::uint64_t TimedVariant::copy_out_cycles(std::uint32_t n) const {
  return time_loop(copy_out_loop(n), ops_).cycles;
}

std::vector<PhaseStep> TimedVariant::compute_steps(std::uint32_t n, const FrameWork& work) const {
  // The timed form of plan(): each loop's cycles from time_loop (computed once
  // per distinct loop: the iterations repeat the same loops).
  // A loop is known by its name and trips (a sleeping textbook frame's predict
  // loops walk lists of different lengths).
  std::map<std::pair<std::string, std::uint64_t>, std::pair<std::uint64_t, std::vector<std::pair<std::string, double>>>>
      timed;
  std::vector<PhaseStep> steps;
  for (const PlannedStep& p : plan(n, work)) {
    if (!p.is_loop) {
      steps.push_back({p.phase, p.name, p.fixed_cycles, p.iteration});
      continue;
    }
    const auto key = std::make_pair(p.name, p.loop.trips);
    auto it = timed.find(key);
    if (it == timed.end()) {
      const LoopTiming t = time_loop(p.loop, ops_);
      it = timed.emplace(key, std::make_pair(t.cycles, buffer_ports_busy(p.loop, t.ii))).first;
    }
    steps.push_back({p.phase, p.name, it->second.first, p.iteration, it->second.second});
  }
  return steps;
}

Resources TimedVariant::resources(std::uint32_t n, const Device& d, bool sleep) const {
  Resources r;
  std::map<std::string, LoopTiming> units; // a shared unit counts once, at its largest
  for (const LoopTiming& t : loop_timings(n)) {
    if (t.unit.empty()) {
      r.dsp += t.dsp;
      r.lut += t.lut;
      r.ff += t.ff;
    } else if (units[t.unit].dsp < t.dsp || units[t.unit].lut < t.lut) {
      units[t.unit] = t;
    }
  }
  for (const auto& [unit, t] : units) {
    r.dsp += t.dsp;
    r.lut += t.lut;
    r.ff += t.ff;
  }
  r.dsp += extra_dsp();
  r.memory = allocate(built_buffers(n, sleep), d, name_ + " at " + std::to_string(n) + "x" + std::to_string(n));
  return r;
}

LoopSpec OnChipVariant::copy_in_loop(std::uint32_t n, bool sleep) const {
  LoopSpec l = copy_in(n);
  if (datapath().textbook && datapath().pins && l.trips > 0) {
    // Each vertex's pin bit arrives with it and goes into the bitmap.
    l.body.add("store", {0});
    l.arrays.push_back({"pins (written)", 1, 2, {"pins"}});
  }
  if (!sleep || l.trips == 0) {
    return l;
  }
  if (datapath().textbook) {
    // The velocity loops classify. Each vertex as it arrives is also written
    // where a vertex the first step's predict skips keeps its position
    // (textbook_resting_positions); on the first frame after the arguments
    // change (a register's flag: write enables, no operator) its count is
    // cleared and a free vertex's index appended to the awake list (with pins
    // its bit decides: a select), the list's write pointer carried.
    const int in = 0; // the vertex from the interface (the copy loop's first node)
    l.body.add("store", {in});
    l.body.add("store", {in});
    l.body.add("store", {datapath().pins ? l.body.add("select", {in}) : in});
    Dataflow pointer;
    pointer.add("iadd");
    l.recurrences.push_back({"the awake list's write pointer", pointer, 1});
    for (const ArrayUse& a : textbook_resting_positions()) {
      l.arrays.push_back(a);
    }
    l.arrays.push_back({"sleep.count (written)", 1, 2, {"sleep.count"}});
    l.arrays.push_back({"sleep.awake (written)", 1, 2, {"sleep.awake"}});
    return l;
  }
  // Each vertex as it arrives: how far it moved since the previous frame's
  // input (|new - old| < SLEEP_SPEED * time_step for x, y and z), its count of
  // slow frames read, incremented or cleared, written back; the new input
  // saved; an awake vertex's index appended to the list (the list's write
  // pointer is the one loop-carried value: an integer add a trip).
  Dataflow d;
  const int in = d.add("load_if");
  d.add("store", {in});
  const auto old = d.lanes("load", 3);
  std::vector<int> slow;
  for (int k = 0; k < 3; ++k) {
    slow.push_back(d.add("fcmp", {d.add("fsub", {in, old[static_cast<std::size_t>(k)]})}));
    d.add("store", {in}); // the new input, for the next frame
  }
  const int still = d.add("select", {d.add("select", {slow[0], slow[1]}), slow[2]});
  const int count = d.add("iadd", {d.add("load"), still});
  d.add("store", {count});
  d.add("store", {d.add("fcmp", {count})}); // asleep? if not, its index goes on the list
  l.body = d;
  Dataflow pointer;
  pointer.add("iadd");
  l.recurrences.push_back({"the awake list's write pointer", pointer, 1});
  l.arrays.push_back({"sleep.previous (read and written)", 2, 2, {"sleep.px", "sleep.py", "sleep.pz"}});
  l.arrays.push_back({"sleep.count (read and written)", 2, 2, {"sleep.count"}});
  l.arrays.push_back({"sleep.awake (written)", 1, 2, {"sleep.awake"}});
  return l;
}

LoopSpec OnChipVariant::culling_test(std::uint32_t n) const {
  return library::bounds_loop(n, {});
}

std::vector<BufferSpec> OnChipVariant::sleep_buffers(std::uint32_t max_n) const {
  const std::uint64_t v = std::uint64_t{max_n} * max_n;
  const auto index_bits = static_cast<unsigned>(std::max<std::uint64_t>(1, std::bit_width(v - 1)));
  const bool textbook = datapath().textbook;
  std::vector<BufferSpec> b;
  const auto add = [&](const char* name, unsigned bits) {
    BufferSpec s;
    s.name = name;
    s.depth = v;
    s.width_bits = bits;
    s.kind = MemoryKind::Auto;
    // The textbook frame's list and counts: one bank a processing element, each its strip's.
    s.partitions = textbook ? static_cast<unsigned>(std::min<std::uint64_t>(textbook_banks(), v)) : 1;
    b.push_back(s);
  };
  for (const char* f : {"sleep.px", "sleep.py", "sleep.pz"}) {
    if (!textbook) { // the textbook frame's velocity loop compares p* with p, both held already
      add(f, 32);
    }
  }
  add("sleep.count", 8);
  add("sleep.awake", index_bits);
  return b;
}

std::vector<BufferSpec> OnChipVariant::datapath_buffers(std::uint32_t max_n) const {
  if (!datapath().textbook) {
    return buffers(max_n);
  }
  std::vector<BufferSpec> b = textbook_buffers(max_n);
  const std::vector<BufferSpec> extra = library::textbook_buffers(max_n, datapath(), textbook_banks());
  b.insert(b.end(), extra.begin(), extra.end());
  return b;
}

std::vector<PlannedStep> OnChipVariant::textbook_plan(std::uint32_t n, const FrameWork& work) const {
  std::vector<PlannedStep> steps;
  LoopSpec predict = textbook_predict(n);
  if (work.sleep) {
    // The predict loop walks the awake list: a list read in front of the vertex's loads.
    predict.extra_latency += ops_.at("load").latency;
    predict.arrays.push_back({"sleep.awake (read)", 1, 2, {"sleep.awake"}});
  }
  const LoopSpec velocity = textbook_velocity(n, work.sleep);
  const std::vector<LoopSpec> loops = textbook_iteration(n);
  const bool collide = has_collider() && !work.no_collider;
  const LoopSpec collision = collide ? textbook_collision(n) : LoopSpec{};
  const LoopSpec test = collide && work.cull ? textbook_culling_test(n) : LoopSpec{};
  // `collided` and the steps' iteration numbers run over the iterations of all steps.
  std::uint32_t it = 0;
  for (std::uint32_t step = 0; step < datapath().substeps; ++step) {
    if (work.sleep) {
      predict.trips = textbook_awake_trips(n, work, step);
    }
    steps.push_back({Phase::Predict, predict.name, -1, true, predict, 0});
    const std::uint32_t run = work.iterations_of_step(step);
    for (std::uint32_t k = 0; k < run; ++k, ++it) {
      const int i = static_cast<int>(it);
      for (const LoopSpec& l : loops) {
        steps.push_back({Phase::Validate, l.name, i, true, l, 0});
      }
      if (collide) {
        if (work.cull) {
          steps.push_back({Phase::Collision, test.name, i, true, test, 0});
        }
        if (!work.cull || work.collision_ran(it)) {
          steps.push_back({Phase::Collision, collision.name, i, true, collision, 0});
        }
      }
      steps.push_back({Phase::Validate, "validate.overhead", i, false, {}, iteration_overhead()});
    }
    steps.push_back({Phase::Velocity, velocity.name, -1, true, velocity, 0});
  }
  return steps;
}

std::vector<PlannedStep> OnChipVariant::plan(std::uint32_t n, const FrameWork& work) const {
  if (datapath().textbook) {
    return textbook_plan(n, work);
  }
  std::vector<PlannedStep> steps;
  LoopSpec up = update(n);
  if (work.sleep) {
    // The update walks the awake list: a list read in front of the vertex's loads.
    up.trips = awake_trips(n, work);
    up.extra_latency += ops_.at("load").latency;
    up.arrays.push_back({"sleep.awake (read)", 1, 2, {"sleep.awake"}});
  }
  steps.push_back({Phase::Update, up.name, -1, true, up, 0});
  for (const LoopSpec& l : validate_prologue(n)) {
    steps.push_back({Phase::Validate, l.name, -1, true, l, 0});
  }
  const std::vector<LoopSpec> loops = iteration(n);
  for (std::uint32_t it = 0; it < work.iterations; ++it) {
    const int i = static_cast<int>(it);
    for (const LoopSpec& l : loops) {
      if (l.role != LoopRole::Collision) {
        steps.push_back({Phase::Validate, l.name, i, true, l, 0});
        continue;
      }
      // A collision loop of its own: left out without a collider; with culling,
      // preceded by the test and run only when the kernel's collision ran.
      if (work.no_collider) {
        continue;
      }
      if (work.cull) {
        const LoopSpec test = culling_test(n);
        steps.push_back({Phase::Collision, test.name, i, true, test, 0});
      }
      if (!work.cull || work.collision_ran(it)) {
        steps.push_back({Phase::Collision, l.name, i, true, l, 0});
      }
    }
    steps.push_back({Phase::Validate, "validate.overhead", i, false, {}, iteration_overhead()});
  }
  return steps;
}

std::vector<LoopTiming> OnChipVariant::loop_timings(std::uint32_t n) const {
  std::vector<LoopTiming> out;
  if (datapath().textbook) {
    out.push_back(time_loop(copy_in_loop(n), ops_));
    out.push_back(time_loop(textbook_predict(n), ops_));
    for (const LoopSpec& l : textbook_iteration(n)) {
      out.push_back(time_loop(l, ops_));
    }
    if (has_collider()) {
      out.push_back(time_loop(textbook_collision(n), ops_));
    }
    out.push_back(time_loop(textbook_velocity(n, false), ops_));
    out.push_back(time_loop(copy_out_loop(n), ops_));
    return out;
  }
  out.push_back(time_loop(copy_in(n), ops_));
  out.push_back(time_loop(update(n), ops_));
  for (const LoopSpec& l : validate_prologue(n)) {
    out.push_back(time_loop(l, ops_));
  }
  for (const LoopSpec& l : iteration(n)) {
    out.push_back(time_loop(l, ops_));
  }
  out.push_back(time_loop(copy_out(n), ops_));
  return out;
}

} // namespace clothsoc::hls
