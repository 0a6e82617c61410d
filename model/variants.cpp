#include "model/variants.hpp"

#include <map>
#include <stdexcept>

namespace clothsoc::model {

namespace {

// The six relax passes' trip counts for an n x n mesh (reference-algorithm.md).
std::vector<std::uint64_t> relax_trips(std::uint32_t n) {
  const std::uint64_t m1 = n >= 1 ? n - 1 : 0;
  const std::uint64_t m2 = n >= 2 ? n - 2 : 0;
  return {m1 * n, n * m1, m2 * n, n * m2, m1 * m1, m1 * m1};
}

// A vertex array of the published design: the struct {position[3], velocity[3]}
// disaggregated into six 32-bit field arrays (Vitis's default for arrays of
// structs), each a dual-port BRAM array.
void add_vertex_array(std::vector<BufferSpec>& out, const std::string& name, std::uint64_t depth) {
  for (const char* field : {"px", "py", "pz", "vx", "vy", "vz"}) {
    BufferSpec b;
    b.name = name + "." + field;
    b.depth = depth;
    b.width_bits = 32;
    b.kind = MemoryKind::Bram;
    out.push_back(b);
  }
}

// update_positions for one vertex, as the published source orders it: the
// gravity test on the old position, then the velocity, then the position.
Dataflow update_body() {
  Dataflow d;
  const auto p = d.lanes("load", 3);
  const auto v = d.lanes("load", 3);
  std::vector<int> sq;
  for (int k = 0; k < 3; ++k) {
    sq.push_back(d.add("fmul", {p[k]}));
  }
  const int s1 = d.add("fadd", {sq[0], sq[1]});
  const int s2 = d.add("fadd", {s1, sq[2]});
  const int outside = d.add("fcmp", {s2});
  const int vzd = d.add("fsub", {v[2]});          // vz - DT
  const int vz = d.add("select", {outside, vzd}); // the new vz
  const int mx = d.add("fmul", {v[0]});           // DT * vx
  const int my = d.add("fmul", {v[1]});
  const int mz = d.add("fmul", {vz});
  const int x = d.add("fadd", {p[0], mx});
  const int y = d.add("fadd", {p[1], my});
  const int z = d.add("fadd", {p[2], mz});
  for (int id : {x, y, z, vz}) {
    d.add("store", {id});
  }
  return d;
}

// One constraint of the published relax loops. The published source relaxes in
// place and carries the typo `b.k += b_copy.x + d.k*f`: one more load and add
// per lane on b's side (the DSP count of 28 per loop at II=2 confirms it).
Dataflow relax_body(bool published_typo) {
  Dataflow d;
  const auto a = d.lanes("load", 3);
  const auto b = d.lanes("load", 3);
  const auto bc = published_typo ? d.lanes("load", 3) : std::vector<int>{};
  std::vector<int> dx, sq, df;
  for (int k = 0; k < 3; ++k) {
    dx.push_back(d.add("fsub", {a[k], b[k]}));
  }
  for (int k = 0; k < 3; ++k) {
    sq.push_back(d.add("fmul", {dx[k]}));
  }
  const int s1 = d.add("fadd", {sq[0], sq[1]});
  const int s2 = d.add("fadd", {s1, sq[2]});
  const int root = d.add("fsqrt", {s2});
  const int inv = d.add("fdiv", {root}); // the HLS source's exact 1/sqrt
  const int li = d.add("fmul", {inv});   // L * inv
  const int om = d.add("fsub", {li});    // 1 - L * inv
  const int f = d.add("fmul", {om});     // * BIAS
  for (int k = 0; k < 3; ++k) {
    df.push_back(d.add("fmul", {dx[k], f}));
  }
  for (int k = 0; k < 3; ++k) {
    d.add("store", {d.add("fsub", {a[k], df[k]})});
    if (published_typo) {
      const int t = d.add("fadd", {bc[static_cast<std::size_t>(k)], df[k]});
      d.add("store", {d.add("fadd", {b[k], t})});
    } else {
      d.add("store", {d.add("fadd", {b[k], df[k]})});
    }
  }
  return d;
}

// The sphere collision of one vertex: s = 1/sqrt(|p|^2); if !(s < 1) p *= s.
// Written as the source's branch: the scaling waits for the comparison.
Dataflow collision_chain(bool with_turnaround) {
  Dataflow d;
  const auto p = d.lanes("load", 3);
  std::vector<int> sq;
  for (int k = 0; k < 3; ++k) {
    sq.push_back(d.add("fmul", {p[k]}));
  }
  const int s1 = d.add("fadd", {sq[0], sq[1]});
  const int s2 = d.add("fadd", {s1, sq[2]});
  const int s = d.add("fdiv", {d.add("fsqrt", {s2})});
  const int inside = d.add("fcmp", {s});
  std::vector<int> stores;
  for (int k = 0; k < 3; ++k) {
    const int scaled = d.add("fmul", {s, inside});
    stores.push_back(d.add("store", {d.add("select", {inside, scaled})}));
  }
  if (with_turnaround) {
    // The next trip's load reads the word one cycle after this trip's store.
    d.add("raw", {stores[0]});
  }
  return d;
}

// Copies of the whole vertex array: one vertex a trip, moved as two 96-bit halves
// (position, velocity) through one port of the side that has only one.
Dataflow copy_body(const char* load_op) {
  Dataflow d;
  d.add("store", {d.add(load_op)});
  return d;
}

// The published design (paper) and the same with the collision indexed correctly (paper-fixed).
class PaperVariant final : public TimedVariant {
public:
  PaperVariant(bool fixed, const OperatorTable& ops)
      : TimedVariant(fixed ? "paper-fixed" : "paper",
                     fixed ? "the published design with the collision loop indexed correctly (II=1)"
                           : "the published design: copy in, update II=1, memcpy, six relax loops II=2, "
                             "collision II=31 (the indexing bug), copy out",
                     "reference", ops),
        fixed_(fixed) {}

  std::vector<BufferSpec> buffers(std::uint32_t max_n) const override {
    std::vector<BufferSpec> b;
    const std::uint64_t v = std::uint64_t{max_n} * max_n;
    add_vertex_array(b, "vertices_local", v); // process_cloth's copy of the input
    add_vertex_array(b, "vertices", v);       // validate_positions' P
    add_vertex_array(b, "vertices_copy", v);  // its B (the memcpy target)
    return b;
  }

protected:
  LoopSpec copy_in(std::uint32_t n) const override {
    LoopSpec l;
    l.name = "copy_in";
    l.trips = std::uint64_t{n} * n;
    l.body = copy_body("load_if"); // read the memory interface (1 cycle), write the local array
    return l;
  }

  LoopSpec update(std::uint32_t n) const override {
    LoopSpec l;
    l.name = "update";
    l.trips = std::uint64_t{n} * n;
    l.body = update_body();
    l.arrays = {{"vertices_local.<field>", 2, 2}}; // a read and a write of each field array
    return l;
  }

  std::vector<LoopSpec> validate_prologue(std::uint32_t n) const override {
    LoopSpec l;
    l.name = "validate.memcpy";
    l.trips = std::uint64_t{n} * n;
    l.body = copy_body("load");
    l.arrays = {{"vertices (memcpy: two halves through one port)", 2, 1}};
    return {l};
  }

  std::vector<LoopSpec> iteration(std::uint32_t n) const override {
    std::vector<LoopSpec> loops;
    const auto trips = relax_trips(n);
    for (std::size_t p = 0; p < trips.size(); ++p) {
      LoopSpec l;
      l.name = "validate.relax" + std::to_string(p + 1);
      l.trips = trips[p];
      l.body = relax_body(true);
      // Each constraint reads and writes two vertices of one dual-port array; the
      // source's DEPENDENCE pragma removes the recurrence through it.
      l.arrays = {{"vertices.<field> (a and b read and written)", 4, 2}};
      loops.push_back(l);
    }
    LoopSpec c;
    c.name = "validate.collision";
    c.trips = std::uint64_t{n} * n;
    c.body = collision_chain(false);
    c.arrays = {{"vertices.<field>", 2, 2}};
    if (!fixed_) {
      // The published loop indexes with the validation counter, the same vertex
      // every trip: each trip reads what the previous one wrote.
      c.recurrences.push_back({"the collision loop projects the same vertex every trip", collision_chain(true), 1});
    }
    loops.push_back(c);
    return loops;
  }

  // The spec's estimate of the FSM and call overhead per validation iteration.
  std::uint64_t iteration_overhead() const override { return 11; }

  LoopSpec copy_out(std::uint32_t n) const override {
    LoopSpec l;
    l.name = "copy_out";
    l.trips = std::uint64_t{n} * n;
    l.body = copy_body("load");
    l.arrays = {{"vertices_out (memory interface, one port)", 2, 1}};
    return l;
  }

private:
  bool fixed_;
};

} // namespace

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

TimedVariant::TimedVariant(std::string name, std::string summary, std::string functional, OperatorTable ops)
    : name_(std::move(name)), summary_(std::move(summary)), functional_(std::move(functional)), ops_(std::move(ops)) {}

std::uint64_t TimedVariant::copy_in_cycles(std::uint32_t n) const {
  return time_loop(copy_in(n), ops_).cycles;
}
std::uint64_t TimedVariant::copy_out_cycles(std::uint32_t n) const {
  return time_loop(copy_out(n), ops_).cycles;
}

std::vector<PlannedStep> TimedVariant::plan(std::uint32_t n, std::uint32_t iterations) const {
  std::vector<PlannedStep> steps;
  steps.push_back({Phase::Update, "update", -1, true, update(n), 0});
  for (const LoopSpec& l : validate_prologue(n)) {
    steps.push_back({Phase::Validate, l.name, -1, true, l, 0});
  }
  const std::vector<LoopSpec> loops = iteration(n);
  for (std::uint32_t it = 0; it < iterations; ++it) {
    const int i = static_cast<int>(it);
    for (const LoopSpec& l : loops) {
      const bool relax = l.name.rfind("validate.relax", 0) == 0;
      steps.push_back({relax ? Phase::Validate : Phase::Collision, l.name, i, true, l, 0});
    }
    steps.push_back({Phase::Validate, "validate.overhead", i, false, {}, iteration_overhead()});
  }
  return steps;
}

std::vector<PhaseStep> TimedVariant::compute_steps(std::uint32_t n, std::uint32_t iterations) const {
  // The timed form of plan(): each loop's cycles from time_loop (computed once
  // per distinct loop: the iterations repeat the same loops).
  std::map<std::string, std::uint64_t> cycles;
  std::vector<PhaseStep> steps;
  for (const PlannedStep& p : plan(n, iterations)) {
    std::uint64_t c = p.fixed_cycles;
    if (p.is_loop) {
      auto it = cycles.find(p.name);
      if (it == cycles.end()) {
        it = cycles.emplace(p.name, time_loop(p.loop, ops_).cycles).first;
      }
      c = it->second;
    }
    steps.push_back({p.phase, p.name, c, p.iteration});
  }
  return steps;
}

std::vector<LoopTiming> TimedVariant::loop_timings(std::uint32_t n) const {
  std::vector<LoopTiming> out;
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

Resources TimedVariant::resources(std::uint32_t n, const Device& d) const {
  Resources r;
  for (const LoopTiming& t : loop_timings(n)) {
    r.dsp += t.dsp;
    r.lut += t.lut;
    r.ff += t.ff;
  }
  r.memory = allocate(buffers(n), d, name_ + " at " + std::to_string(n) + "x" + std::to_string(n));
  return r;
}

const std::vector<VariantInfo>& variant_list() {
  static const std::vector<VariantInfo> list = [] {
    std::vector<VariantInfo> l;
    for (const char* name : {"paper", "paper-fixed"}) {
      const auto v = make_variant(name);
      l.push_back({v->name(), v->summary()});
    }
    return l;
  }();
  return list;
}

std::unique_ptr<TimedVariant> make_variant(const std::string& name, const OperatorTable& ops) {
  if (name == "paper") {
    return std::make_unique<PaperVariant>(false, ops);
  }
  if (name == "paper-fixed") {
    return std::make_unique<PaperVariant>(true, ops);
  }
  throw std::invalid_argument("unknown variant '" + name + "' (known: paper, paper-fixed)");
}

} // namespace clothsoc::model
