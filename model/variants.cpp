#include "model/variants.hpp"

#include "kernel/pbd.hpp"

#include <algorithm>
#include <bit>
#include <map>
#include <optional>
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

// The BufferSpec names of a vertex array's fields (add_vertex_array), or of the
// first three (the positions).
std::vector<std::string> fields_of(const std::string& name, bool positions_only = false) {
  std::vector<std::string> out;
  for (const char* field : {"px", "py", "pz", "vx", "vy", "vz"}) {
    if (positions_only && field[0] == 'v') {
      break;
    }
    out.push_back(name + "." + field);
  }
  return out;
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

// A copy of the whole vertex array: one vertex a trip, a load (load_op) and a
// store; `arrays` says through which ports (a vertex moved as two 96-bit halves
// through a one-port side needs two accesses there).
LoopSpec copy_loop(const char* name, std::uint32_t n, const char* load_op, std::vector<ArrayUse> arrays = {}) {
  LoopSpec l;
  l.name = name;
  l.trips = std::uint64_t{n} * n;
  l.body.add("store", {l.body.add(load_op)});
  l.arrays = std::move(arrays);
  return l;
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
    // Read the memory interface (1 cycle), write the local array.
    return copy_loop("copy_in", n, "load_if",
                     {{"vertices_local.<field> (written)", 1, 2, fields_of("vertices_local")}});
  }

  LoopSpec update(std::uint32_t n) const override {
    LoopSpec l;
    l.name = "update";
    l.trips = std::uint64_t{n} * n;
    l.body = update_body();
    // A read and a write of each field array.
    l.arrays = {{"vertices_local.<field>", 2, 2, fields_of("vertices_local")}};
    return l;
  }

  std::vector<LoopSpec> validate_prologue(std::uint32_t n) const override {
    return {copy_loop("validate.memcpy", n, "load",
                      {{"vertices (memcpy: two halves through one port)", 2, 1, fields_of("vertices")},
                       {"vertices_copy.<field> (written)", 1, 2, fields_of("vertices_copy")}})};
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
      l.arrays = {{"vertices.<field> (a and b read and written)", 4, 2, fields_of("vertices", true)}};
      loops.push_back(l);
    }
    LoopSpec c;
    c.name = "validate.collision";
    c.trips = std::uint64_t{n} * n;
    c.body = collision_chain(false);
    c.arrays = {{"vertices.<field>", 2, 2, fields_of("vertices", true)}};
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
    return copy_loop("copy_out", n, "load",
                     {{"vertices_out (memory interface, one port)", 2, 1},
                      {"vertices.<field> (read)", 1, 2, fields_of("vertices")}});
  }

private:
  bool fixed_;
};

// The coloured pipelines' buffers: x, y and z each in `banks` cyclic banks of
// simple-dual-port memory (a constraint's two ends in different banks), the
// velocities in one bank each; BRAM or URAM as the allocator finds them fit.
std::vector<BufferSpec> coordinate_buffers(std::uint32_t max_n, unsigned banks) {
  std::vector<BufferSpec> b;
  const std::uint64_t v = std::uint64_t{max_n} * max_n;
  for (const char* c : {"x", "y", "z", "vx", "vy", "vz"}) {
    BufferSpec s;
    s.name = c;
    s.depth = v;
    s.width_bits = 32;
    s.kind = MemoryKind::Auto;
    if (c[0] != 'v') {
      s.partitions = banks;
      s.one_read_one_write = true;
    }
    b.push_back(s);
  }
  return b;
}

// The reference's reciprocal square root in hardware: x2 = n*0.5 beside the
// integer estimate, then y * (1.5 - (x2*y)*y). Returns the result's id.
int quake_rsqrt(Dataflow& d, int n) {
  const int x2 = d.add("fmul", {n});
  const int y0 = d.add("iadd", {n});
  const int t1 = d.add("fmul", {x2, y0});
  const int t2 = d.add("fmul", {t1});
  const int t3 = d.add("fsub", {t2});
  return d.add("fmul", {t3, y0});
}

// One constraint of the coloured pipeline, the reference's formula with the Quake
// rsqrt, and the sphere collision fused onto an endpoint whose last constraint of
// the iteration this is (a static flag of the schedule): the pipeline's depth
// includes that tail for every constraint.
Dataflow pipelined_relax_body() {
  Dataflow d;
  const auto a = d.lanes("load", 3);
  const auto b = d.lanes("load", 3);
  std::vector<int> dx, sq;
  for (int k = 0; k < 3; ++k) {
    dx.push_back(d.add("fsub", {a[k], b[k]}));
  }
  for (int k = 0; k < 3; ++k) {
    sq.push_back(d.add("fmul", {dx[k]}));
  }
  const int n2 = d.add("fadd", {d.add("fadd", {sq[0], sq[1]}), sq[2]});
  const int inv = quake_rsqrt(d, n2);
  const int f = d.add("fmul", {d.add("fsub", {d.add("fmul", {inv})})}); // (1 - L*inv) * BIAS
  for (int side = 0; side < 2; ++side) {
    std::vector<int> p;
    for (int k = 0; k < 3; ++k) {
      const int df = d.add("fmul", {dx[k], f});
      p.push_back(d.add(side == 0 ? "fsub" : "fadd", {side == 0 ? a[k] : b[k], df}));
    }
    // The fused collision of this endpoint.
    std::vector<int> q;
    for (int k = 0; k < 3; ++k) {
      q.push_back(d.add("fmul", {p[k]}));
    }
    const int r2 = d.add("fadd", {d.add("fadd", {q[0], q[1]}), q[2]});
    const int sc = quake_rsqrt(d, r2);
    const int keep = d.add("fcmp", {sc});
    for (int k = 0; k < 3; ++k) {
      d.add("store", {d.add("select", {keep, d.add("fmul", {p[k], sc})})});
    }
  }
  return d;
}

// One processing element at II=1 over the constraints in graph-coloured order.
// Each coordinate array is split into five simple-dual-port banks by
// (r + 2c) mod 5, which puts the two vertices of every constraint of all six
// families in different banks (offsets 1, 2, 2, 4, 3, 1, none 0 mod 5): a
// constraint reads one word from each of two banks' read ports and, IL cycles
// later, writes one to each of two write ports. Constraints of one colour share
// no vertex, so there is no hazard inside a colour; between colours the
// pipeline drains (twelve fills per iteration).
class PipelinedVariant final : public TimedVariant {
public:
  explicit PipelinedVariant(const OperatorTable& ops)
      : TimedVariant("pipelined",
                     "one processing element at II=1, constraints in graph-coloured order, x/y/z in banked "
                     "simple-dual-port arrays, collision fused into the relax pipeline",
                     "colored-gs", ops) {}

  std::vector<BufferSpec> buffers(std::uint32_t max_n) const override { return coordinate_buffers(max_n, 5); }

protected:
  LoopSpec copy_in(std::uint32_t n) const override {
    // A 192-bit vertex per beat of the 256-bit port, into the write ports.
    return copy_loop("copy_in", n, "load_if",
                     {{"x/y/z/vx/vy/vz (write port)", 1, 1, {"x", "y", "z", "vx", "vy", "vz"}}});
  }
  LoopSpec update(std::uint32_t n) const override {
    LoopSpec l;
    l.name = "update";
    l.trips = std::uint64_t{n} * n;
    l.body = update_body();
    l.arrays = {{"x/y/z bank (read port)", 1, 1, {"x", "y", "z"}},
                {"x/y/z bank (write port)", 1, 1, {"x", "y", "z"}},
                {"vz", 2, 2, {"vz"}},
                {"vx/vy (read)", 1, 2, {"vx", "vy"}}};
    return l;
  }
  std::vector<LoopSpec> validate_prologue(std::uint32_t) const override { return {}; }

public:
  LoopSpec update_loop(std::uint32_t n) const { return update(n); }
  // The relax pipeline of one processing element (trip count and name left to the caller).
  LoopSpec relax_loop() const {
    LoopSpec l;
    l.unit = "pe";
    l.body = pipelined_relax_body();
    const std::vector<std::string> xyz = {"x", "y", "z"};
    l.arrays = {{"bank of a (read port)", 1, 1, xyz},
                {"bank of b (read port)", 1, 1, xyz},
                {"bank of a (write port)", 1, 1, xyz},
                {"bank of b (write port)", 1, 1, xyz}};
    return l;
  }

protected:
  std::vector<LoopSpec> iteration(std::uint32_t n) const override {
    const std::vector<std::uint64_t>& count = color_sizes(n);
    const int colors = static_cast<int>(count.size());
    std::vector<LoopSpec> loops;
    for (int c = 0; c < colors; ++c) {
      LoopSpec l = relax_loop();
      l.name = "validate.relax" + std::to_string(c + 1);
      l.trips = count[static_cast<std::size_t>(c)];
      loops.push_back(l);
    }
    return loops;
  }
  std::uint64_t iteration_overhead() const override { return 11; }
  LoopSpec copy_out(std::uint32_t n) const override {
    return copy_loop("copy_out", n, "load",
                     {{"vertices_out (one 256-bit write a vertex)", 1, 1},
                      {"x/y/z/vx/vy/vz (read port)", 1, 1, {"x", "y", "z", "vx", "vy", "vz"}}});
  }

private:
  // The constraints per colour of the kernel's colouring (the order the
  // functional colored-gs kernel projects in), computed once per mesh size.
  const std::vector<std::uint64_t>& color_sizes(std::uint32_t n) const {
    auto it = colors_.find(n);
    if (it == colors_.end()) {
      const auto cs = clothsoc::kernel::grid_constraints(static_cast<int>(n), clothsoc::kernel::RestLengths{1, 2, 1});
      int colors = 0;
      const auto color = clothsoc::kernel::color_constraints(cs, static_cast<int>(n * n), &colors);
      std::vector<std::uint64_t> count(static_cast<std::size_t>(colors), 0);
      for (int c : color) {
        ++count[static_cast<std::size_t>(c)];
      }
      it = colors_.emplace(n, std::move(count)).first;
    }
    return it->second;
  }
  mutable std::map<std::uint32_t, std::vector<std::uint64_t>> colors_;
};

// P processing elements like pipelined's, each owning a strip of N/P rows (its
// own five banks per coordinate). Within a colour the constraints are
// independent, so the PEs project the constraints inside their strips in
// parallel (the colour's strip loop lasts as long as the fullest strip), then
// PE 0 projects the constraints that cross a strip boundary (the seam loop),
// which touch two strips' memories. The order inside a colour does not change
// the result, so the functional kernel is colored-gs's.
class MultiPeVariant final : public TimedVariant {
public:
  MultiPeVariant(unsigned pes, const OperatorTable& ops)
      : TimedVariant("multi-pe:" + std::to_string(pes),
                     std::to_string(pes) + " processing elements over row strips with their own banks, coloured "
                                           "order, seams projected after the strips",
                     "colored-gs", ops),
        pes_(pes) {}

  std::vector<BufferSpec> buffers(std::uint32_t max_n) const override { return coordinate_buffers(max_n, 5 * pes_); }

protected:
  LoopSpec copy_in(std::uint32_t n) const override { return pipelined_.copy_in_loop(n); }
  LoopSpec update(std::uint32_t n) const override {
    LoopSpec l = pipelined_.update_loop(n);
    l.trips = (l.trips + pes_ - 1) / pes_; // each PE updates its strip
    l.copies = pes_;
    return l;
  }
  std::uint64_t awake_trips(std::uint32_t n, const FrameWork& work) const override {
    // Each PE walks its own strip's list; the loop lasts as long as the fullest.
    std::vector<std::uint64_t> per(pes_, 0);
    for (std::uint32_t r = 0; r < n; ++r) {
      per[std::uint64_t{r} * pes_ / n] += work.integrated(n, r, r + 1); // the strips of counts()
    }
    return *std::max_element(per.begin(), per.end());
  }
  std::vector<LoopSpec> validate_prologue(std::uint32_t) const override { return {}; }
  std::vector<LoopSpec> iteration(std::uint32_t n) const override {
    const auto& [strips, seams] = counts(n);
    std::vector<LoopSpec> loops;
    const LoopSpec pe = pipelined_.relax_loop();
    for (std::size_t c = 0; c < strips.size(); ++c) {
      LoopSpec l = pe;
      l.name = "validate.relax" + std::to_string(c + 1);
      l.trips = strips[c];
      l.copies = pes_;
      loops.push_back(l);
      LoopSpec m = pe; // on PE 0: the same hardware
      m.name = "validate.seam" + std::to_string(c + 1);
      m.trips = seams[c];
      m.copies = pes_;
      loops.push_back(m);
    }
    return loops;
  }
  std::uint64_t iteration_overhead() const override { return 11; }
  LoopSpec copy_out(std::uint32_t n) const override { return pipelined_.copy_out_loop(n); }

private:
  using Counts = std::pair<std::vector<std::uint64_t>, std::vector<std::uint64_t>>;
  // Per colour: the most constraints inside one strip, and the constraints across strips.
  const Counts& counts(std::uint32_t n) const {
    auto it = counts_.find(n);
    if (it == counts_.end()) {
      const auto cs = clothsoc::kernel::grid_constraints(static_cast<int>(n), clothsoc::kernel::RestLengths{1, 2, 1});
      int colors = 0;
      const auto color = clothsoc::kernel::color_constraints(cs, static_cast<int>(n * n), &colors);
      std::vector<std::vector<std::uint64_t>> per(static_cast<std::size_t>(colors),
                                                  std::vector<std::uint64_t>(pes_, 0));
      std::vector<std::uint64_t> seams(static_cast<std::size_t>(colors), 0);
      const auto strip = [&](std::int32_t v) {
        return static_cast<std::uint64_t>(v / static_cast<std::int32_t>(n)) * pes_ / n;
      };
      for (std::size_t k = 0; k < cs.size(); ++k) {
        const auto c = static_cast<std::size_t>(color[k]);
        const std::uint64_t sa = strip(cs[k].a);
        if (sa == strip(cs[k].b)) {
          ++per[c][sa];
        } else {
          ++seams[c];
        }
      }
      std::vector<std::uint64_t> most;
      for (const auto& p : per) {
        most.push_back(*std::max_element(p.begin(), p.end()));
      }
      it = counts_.emplace(n, Counts{std::move(most), std::move(seams)}).first;
    }
    return it->second;
  }

  unsigned pes_;
  PipelinedVariant pipelined_{OperatorTable::vitis_ultrascale_plus()};
  mutable std::map<std::uint32_t, Counts> counts_;
};

// Rows streamed from DDR through line buffers, D iterations fused (temporal
// blocking): a chain of D stencil stages, each holding four rows of positions
// (the constraints of vertex row r reach rows r-2..r+1, so a stage emits row r
// once row r+2 has arrived) and computing one vertex a cycle: its six
// constraints' corrections added in the reference's order and the collision.
// Because every iteration is the reference's Jacobi step over the whole grid,
// the fused stages compute exactly the reference (functional kernel
// "reference": bit-exact). A pass streams the mesh in and out once: K iterations
// take ceil(K / D) passes, the first with the update stage in front.
class StreamingVariant final : public TimedVariant {
public:
  StreamingVariant(unsigned depth, const OperatorTable& ops)
      : TimedVariant("streaming:" + std::to_string(depth),
                     "rows streamed from DDR through line buffers, " + std::to_string(depth) +
                         " iterations fused per pass (temporal blocking), one vertex a cycle per stage",
                     "reference", ops),
        depth_(depth) {}

  bool streams() const override { return true; }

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
    const std::uint32_t passes = iterations == 0 ? 1 : (iterations + depth_ - 1) / depth_;
    for (std::uint32_t p = 0; p < passes; ++p) {
      const std::uint32_t stages = iterations == 0 ? 0 : std::min(depth_, iterations - p * depth_);
      steps.push_back({Phase::Validate, "stream.pass" + std::to_string(p + 1), static_cast<int>(p * depth_), true,
                       pass(n, stages, p == 0), 0});
    }
    return steps;
  }

protected:
  // One pass: N^2 trips (a vertex each), II=1 (a vertex in one beat of the
  // 256-bit read and write ports); the iteration latency is the stages' chains
  // plus each stage's line-buffer delay of 2N + 2 vertices.
  LoopSpec pass(std::uint32_t n, std::uint32_t stages, bool with_update) const {
    LoopSpec l;
    l.name = "stream.pass";
    l.trips = std::uint64_t{n} * n;
    Dataflow d;
    const int last = d.add("load_if");
    if (with_update) {
      l.extra_latency += update_body().latency(ops_); // the update stage in front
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

  LoopSpec copy_in(std::uint32_t) const override { return {}; }
  LoopSpec update(std::uint32_t) const override { return {}; }
  std::vector<LoopSpec> validate_prologue(std::uint32_t) const override { return {}; }
  std::vector<LoopSpec> iteration(std::uint32_t) const override { return {}; }
  std::uint64_t iteration_overhead() const override { return 0; }
  LoopSpec copy_out(std::uint32_t) const override { return {}; }

private:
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
    const int f = d.add("fmul", {d.add("fsub", {d.add("fmul", {quake_rsqrt(d, n2)})})});
    int acc = d.add("fmul", {dx[0], f});
    for (int k = 0; k < 12; ++k) {
      acc = d.add("fadd", {acc});
    }
    std::vector<int> q;
    for (int k = 0; k < 3; ++k) {
      q.push_back(d.add("fmul", {acc}));
    }
    const int r2 = d.add("fadd", {d.add("fadd", {q[0], q[1]}), q[2]});
    const int sc = quake_rsqrt(d, r2);
    d.add("store", {d.add("select", {d.add("fcmp", {sc}), d.add("fmul", {acc, sc})})});
    return d.latency(ops_);
  }

  unsigned depth_;

protected:
  unsigned extra_dsp() const override { return depth_ * dsp_per_stage() + 30; } // the stages and the update stage

  // DSP per stage at II=1: six constraints (each 3 fsub, 3 fmul, 2 fadd, the
  // Quake rsqrt's 4 fmul and 1 fsub, 2 fmul and 1 fsub for f, 3 fmul for d*f),
  // 12 adds per coordinate into the vertex, and the collision (3 fmul, 2 fadd,
  // rsqrt 4 fmul + 1 fsub, 3 fmul); the update stage's 30.
  unsigned dsp_per_stage() const {
    const unsigned fmul = 6 * (3 + 4 + 2 + 3) + (3 + 4 + 3);
    const unsigned faddsub = 6 * (3 + 2 + 1 + 1) + 36 + (2 + 1);
    return fmul * ops_.at("fmul").dsp + faddsub * ops_.at("fadd").dsp;
  }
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

LoopSpec TimedVariant::copy_in_loop(std::uint32_t n, bool sleep) const {
  LoopSpec l = copy_in(n);
  if (!sleep || l.trips == 0) {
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

std::uint64_t TimedVariant::copy_in_cycles(std::uint32_t n, bool sleep) const {
  return time_loop(copy_in_loop(n, sleep), ops_).cycles;
}

std::vector<BufferSpec> TimedVariant::sleep_buffers(std::uint32_t max_n) const {
  const std::uint64_t v = std::uint64_t{max_n} * max_n;
  const auto index_bits = static_cast<unsigned>(std::max<std::uint64_t>(1, std::bit_width(v - 1)));
  std::vector<BufferSpec> b;
  const auto add = [&](const char* name, unsigned bits) {
    BufferSpec s;
    s.name = name;
    s.depth = v;
    s.width_bits = bits;
    s.kind = MemoryKind::Auto;
    b.push_back(s);
  };
  for (const char* f : {"sleep.px", "sleep.py", "sleep.pz"}) {
    add(f, 32);
  }
  add("sleep.count", 8);
  add("sleep.awake", index_bits);
  return b;
}
std::uint64_t TimedVariant::copy_out_cycles(std::uint32_t n) const {
  return time_loop(copy_out(n), ops_).cycles;
}

LoopSpec TimedVariant::bounds_loop(std::uint32_t n) const {
  LoopSpec l;
  l.name = "validate.bounds";
  l.trips = std::uint64_t{n} * n;
  const auto p = l.body.lanes("load", 3);
  std::vector<int> sq;
  for (int k = 0; k < 3; ++k) {
    sq.push_back(l.body.add("fmul", {p[static_cast<std::size_t>(k)]}));
  }
  const int inside = l.body.add("fcmp", {l.body.add("fadd", {l.body.add("fadd", {sq[0], sq[1]}), sq[2]})});
  l.body.add("select", {inside});
  // Only "is any vertex inside" is needed: a one-bit OR carried from trip to trip.
  Dataflow flag;
  flag.add("select");
  l.recurrences.push_back({"the any-vertex-inside flag", flag, 1});
  l.arrays = {{"vertices.<field> (read)", 1, 2, {"vertices.px", "vertices.py", "vertices.pz"}}};
  return l;
}

std::vector<PlannedStep> TimedVariant::plan(std::uint32_t n, const FrameWork& work) const {
  std::vector<PlannedStep> steps;
  LoopSpec up = update(n);
  if (work.sleep) {
    // The update walks the awake list: a list read in front of the vertex's loads.
    up.trips = awake_trips(n, work);
    up.extra_latency += ops_.at("load").latency;
    up.arrays.push_back({"sleep.awake (read)", 1, 2, {"sleep.awake"}});
  }
  steps.push_back({Phase::Update, "update", -1, true, up, 0});
  for (const LoopSpec& l : validate_prologue(n)) {
    steps.push_back({Phase::Validate, l.name, -1, true, l, 0});
  }
  const std::vector<LoopSpec> loops = iteration(n);
  for (std::uint32_t it = 0; it < work.iterations; ++it) {
    const int i = static_cast<int>(it);
    for (const LoopSpec& l : loops) {
      if (l.name != "validate.collision") {
        steps.push_back({Phase::Validate, l.name, i, true, l, 0});
        continue;
      }
      // A collision loop of its own: left out without a collider; with culling,
      // preceded by the test and run only when the kernel's collision ran.
      if (work.no_collider) {
        continue;
      }
      if (work.cull) {
        steps.push_back({Phase::Collision, "validate.bounds", i, true, bounds_loop(n), 0});
      }
      if (!work.cull || work.collision_ran(it)) {
        steps.push_back({Phase::Collision, l.name, i, true, l, 0});
      }
    }
    steps.push_back({Phase::Validate, "validate.overhead", i, false, {}, iteration_overhead()});
  }
  return steps;
}

std::vector<PhaseStep> TimedVariant::compute_steps(std::uint32_t n, const FrameWork& work) const {
  // The timed form of plan(): each loop's cycles from time_loop (computed once
  // per distinct loop: the iterations repeat the same loops).
  std::map<std::string, std::pair<std::uint64_t, std::vector<std::pair<std::string, double>>>> timed;
  std::vector<PhaseStep> steps;
  for (const PlannedStep& p : plan(n, work)) {
    if (!p.is_loop) {
      steps.push_back({p.phase, p.name, p.fixed_cycles, p.iteration});
      continue;
    }
    auto it = timed.find(p.name);
    if (it == timed.end()) {
      const LoopTiming t = time_loop(p.loop, ops_);
      it = timed.emplace(p.name, std::make_pair(t.cycles, buffer_ports_busy(p.loop, t.ii))).first;
    }
    steps.push_back({p.phase, p.name, it->second.first, p.iteration, it->second.second});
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

const std::vector<VariantInfo>& variant_list() {
  static const std::vector<VariantInfo> list = [] {
    std::vector<VariantInfo> l;
    for (const char* name : {"paper", "paper-fixed", "pipelined", "multi-pe", "streaming"}) {
      const auto v = make_variant(name);
      l.push_back({v->name(), v->summary()});
    }
    return l;
  }();
  return list;
}

namespace {

// "BASE" or "BASE:P" -> P (fallback for a bare BASE), 1..64; nothing for another name.
std::optional<unsigned> parameter(const std::string& name, const std::string& base, unsigned fallback,
                                  const char* what) {
  if (name == base) {
    return fallback;
  }
  if (name.rfind(base + ":", 0) != 0) {
    return std::nullopt;
  }
  const std::string digits = name.substr(base.size() + 1);
  std::size_t used = 0;
  unsigned long v = 0;
  try {
    v = std::stoul(digits, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != digits.size() || v < 1 || v > 64) {
    throw std::invalid_argument("variant '" + name + "': " + what + " must be 1..64");
  }
  return static_cast<unsigned>(v);
}

} // namespace

std::unique_ptr<TimedVariant> make_variant(const std::string& name, const OperatorTable& ops) {
  if (name == "paper") {
    return std::make_unique<PaperVariant>(false, ops);
  }
  if (name == "paper-fixed") {
    return std::make_unique<PaperVariant>(true, ops);
  }
  if (name == "pipelined") {
    return std::make_unique<PipelinedVariant>(ops);
  }
  if (const auto depth = parameter(name, "streaming", 4, "the fused depth")) {
    return std::make_unique<StreamingVariant>(*depth, ops);
  }
  if (const auto pes = parameter(name, "multi-pe", 4, "the number of processing elements")) {
    return std::make_unique<MultiPeVariant>(*pes, ops);
  }
  throw std::invalid_argument("unknown variant '" + name +
                              "' (known: paper, paper-fixed, pipelined, multi-pe[:P], streaming[:D])");
}

} // namespace clothsoc::model
