#include "hls/library.hpp"

#include "kernel/pbd.hpp"
#include "kernel/topology.hpp"

#include <algorithm>
#include <utility>

namespace clothsoc::hls::library {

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

int quake_rsqrt(Dataflow& d, int n) {
  const int x2 = d.add("fmul", {n});
  const int y0 = d.add("iadd", {n});
  const int t1 = d.add("fmul", {x2, y0});
  const int t2 = d.add("fmul", {t1});
  const int t3 = d.add("fsub", {t2});
  return d.add("fmul", {t3, y0});
}

Dataflow fused_relax_collision_body() {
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

std::vector<std::uint64_t> relax_trips(std::uint32_t n) {
  const std::uint64_t m1 = n >= 1 ? n - 1 : 0;
  const std::uint64_t m2 = n >= 2 ? n - 2 : 0;
  return {m1 * n, n * m1, m2 * n, n * m2, m1 * m1, m1 * m1};
}

std::vector<std::uint64_t> relax_index_distances(std::uint32_t n) {
  const std::uint64_t m = n;
  return {m, 1, 2 * m, 2, m + 1, m >= 1 ? m - 1 : 0};
}

std::vector<std::uint64_t> relax_dependence_distances(std::uint32_t n) {
  std::vector<std::uint64_t> out;
  const auto cs = kernel::grid_constraints(static_cast<int>(n), kernel::RestLengths{1, 2, 1});
  std::vector<std::int64_t> last(std::uint64_t{n} * n, -1);
  std::size_t k = 0;
  for (const kernel::Pass& p : kernel::kPasses) {
    const std::size_t count = kernel::pass_count(p, static_cast<int>(n));
    std::uint64_t gap = 0;
    std::fill(last.begin(), last.end(), -1);
    for (std::size_t t = 0; t < count; ++t, ++k) {
      for (const std::int32_t v : {cs[k].a, cs[k].b}) {
        std::int64_t& seen = last[static_cast<std::size_t>(v)];
        if (seen >= 0) {
          const auto g = static_cast<std::uint64_t>(static_cast<std::int64_t>(t) - seen);
          gap = gap == 0 ? g : std::min(gap, g);
        }
        seen = static_cast<std::int64_t>(t);
      }
    }
    out.push_back(gap);
  }
  return out;
}

LoopSpec copy_loop(const char* name, LoopRole role, std::uint32_t n, const char* load_op,
                   std::vector<ArrayUse> arrays) {
  LoopSpec l;
  l.name = name;
  l.role = role;
  l.trips = std::uint64_t{n} * n;
  l.body.add("store", {l.body.add(load_op)});
  l.arrays = std::move(arrays);
  return l;
}

LoopSpec update_loop(std::uint32_t n, std::vector<ArrayUse> arrays) {
  LoopSpec l;
  l.name = "update";
  l.role = LoopRole::Update;
  l.trips = std::uint64_t{n} * n;
  l.body = update_body();
  l.arrays = std::move(arrays);
  return l;
}

LoopSpec bounds_loop(std::uint32_t n, std::vector<std::string> positions) {
  LoopSpec l;
  l.name = "validate.bounds";
  l.role = LoopRole::Bounds;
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
  l.arrays = {{"vertices.<field> (read)", 1, 2, std::move(positions)}};
  return l;
}

void add_vertex_array(std::vector<BufferSpec>& out, const std::string& name, std::uint64_t depth, unsigned banks) {
  for (const char* field : {"px", "py", "pz", "vx", "vy", "vz"}) {
    BufferSpec b;
    b.name = name + "." + field;
    b.depth = depth;
    b.width_bits = 32;
    b.kind = MemoryKind::Bram;
    b.partitions = banks;
    out.push_back(b);
  }
}

std::vector<std::string> fields_of(const std::string& name, bool positions_only) {
  std::vector<std::string> out;
  for (const char* field : {"px", "py", "pz", "vx", "vy", "vz"}) {
    if (positions_only && field[0] == 'v') {
      break;
    }
    out.push_back(name + "." + field);
  }
  return out;
}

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

// ---- the textbook datapath

int rsqrt_unit(Dataflow& d, int n, kernel::Rsqrt r) {
  if (r == kernel::Rsqrt::Exact) {
    return d.add("fdiv", {d.add("fsqrt", {n})});
  }
  const int steps = r == kernel::Rsqrt::Quake0 ? 0 : r == kernel::Rsqrt::Quake1 ? 1 : 2;
  const int x2 = d.add("fmul", {n});
  int y = d.add("iadd", {n}); // the magic constant minus the shifted bits
  for (int k = 0; k < steps; ++k) {
    y = d.add("fmul", {d.add("fsub", {d.add("fmul", {d.add("fmul", {x2, y})})}), y});
  }
  return y;
}

namespace {

// The correction factor f of one constraint from d's lanes (the part every
// order shares); `lambda` is the multiplier's load or -1. Returns f's id, and
// the id of |d| (for the multiplier's update) in `length` (-1 without).
int correction_factor(Dataflow& d, const Datapath& dp, const std::vector<int>& dx, const std::vector<int>& pins,
                      int lambda, int& length) {
  std::vector<int> sq;
  for (int k = 0; k < 3; ++k) {
    sq.push_back(d.add("fmul", {dx[static_cast<std::size_t>(k)]}));
  }
  const int n2 = d.add("fadd", {d.add("fadd", {sq[0], sq[1]}), sq[2]});
  const int guard = d.add("fcmp", {n2}); // |d|^2 > 0
  const int inv = rsqrt_unit(d, n2, dp.rsqrt);
  // With pins, w_a + w_b in {0, 1, 2} from the two bits: a select.
  const int wsum = pins.empty() ? -1 : d.add("select", pins);
  length = -1;
  int f = 0;
  if (dp.compliance) {
    std::vector<int> rest_after = {inv};
    if (lambda >= 0) {
      rest_after.push_back(d.add("fsub", {d.add("fmul", {lambda})})); // L - alpha~ lambda
      length = d.add("fmul", {n2, inv});                              // |d| = |d|^2 / |d|
    }
    const int one_minus = d.add("fsub", {d.add("fmul", rest_after)});
    const int den = wsum >= 0 ? d.add("fadd", {wsum}) : d.add("fadd"); // w_a + w_b + alpha~
    f = d.add("fdiv", {one_minus, den});
  } else {
    const int one_minus = d.add("fsub", {d.add("fmul", {inv})});
    f = wsum >= 0 ? d.add("fmul", {one_minus, wsum}) : d.add("fmul", {one_minus}); // x 1/(w_a + w_b)
  }
  return d.add("select", {f, guard}); // 0 for a coincident pair (or two pinned ends)
}

} // namespace

Dataflow textbook_projection_body(const Datapath& dp, bool with_turnaround) {
  Dataflow d;
  const auto a = d.lanes("load", 3);
  const auto b = d.lanes("load", 3);
  const std::vector<int> pins = dp.pins ? d.lanes("load", 2) : std::vector<int>{};
  // The first iteration of a step reads 0 instead (a select on the iteration
  // counter), so no loop clears the multipliers between steps.
  const int lambda = dp.multipliers ? d.add("select", {d.add("load")}) : -1;
  std::vector<int> dx;
  for (int k = 0; k < 3; ++k) {
    dx.push_back(d.add("fsub", {a[static_cast<std::size_t>(k)], b[static_cast<std::size_t>(k)]}));
  }
  int length = -1;
  const int f = d.add("fmul", {correction_factor(d, dp, dx, pins, lambda, length)}); // x stiffness
  if (lambda >= 0) {
    d.add("store", {d.add("fsub", {lambda, d.add("fmul", {f, length})})}); // lambda -= f |d|
  }
  std::vector<int> stores;
  for (int k = 0; k < 3; ++k) {
    const auto K = static_cast<std::size_t>(k);
    const int df = d.add("fmul", {dx[K], f});
    stores.push_back(d.add("store", {d.add("fsub", {a[K], df})}));
    stores.push_back(d.add("store", {d.add("fadd", {b[K], df})}));
  }
  if (with_turnaround) {
    d.add("raw", {stores[0]});
  }
  return d;
}

Dataflow textbook_predict_body(const Datapath& dp) {
  Dataflow d;
  const auto p = d.lanes("load", 3);
  const auto v = d.lanes("load", 3);
  const int pin = dp.pins ? d.add("load") : -1;
  for (int k = 0; k < 3; ++k) {
    const auto K = static_cast<std::size_t>(k);
    int vel = d.add("fadd", {v[K]}); // + h g
    if (dp.damping) {
      vel = d.add("fmul", {vel}); // x (1 - damping)
    }
    d.add("store", {vel});
    int pred = d.add("fadd", {p[K], d.add("fmul", {vel})}); // p + h v
    if (pin >= 0) {
      pred = d.add("select", {pin, pred}); // a pinned vertex stays where it is
    }
    d.add("store", {pred});
  }
  return d;
}

LoopSpec textbook_predict_loop(std::uint32_t n, const Datapath& dp, std::vector<ArrayUse> arrays) {
  LoopSpec l;
  l.name = "predict";
  l.role = LoopRole::Update;
  l.trips = std::uint64_t{n} * n;
  l.body = textbook_predict_body(dp);
  l.arrays = std::move(arrays);
  return l;
}

Dataflow textbook_velocity_body() {
  Dataflow d;
  const auto pred = d.lanes("load", 3);
  const auto p = d.lanes("load", 3);
  for (int k = 0; k < 3; ++k) {
    const auto K = static_cast<std::size_t>(k);
    d.add("store", {d.add("fmul", {d.add("fsub", {pred[K], p[K]})})}); // (p* - p) inv_h
    d.add("store", {pred[K]});                                         // p = p*
  }
  return d;
}

LoopSpec textbook_velocity_loop(std::uint32_t n, std::vector<ArrayUse> arrays) {
  LoopSpec l;
  l.name = "velocity";
  l.role = LoopRole::Other;
  l.trips = std::uint64_t{n} * n;
  l.body = textbook_velocity_body();
  l.arrays = std::move(arrays);
  return l;
}

Dataflow textbook_classifying_velocity_body(const Datapath& dp) {
  Dataflow d;
  const auto pred = d.lanes("load", 3);
  const auto p = d.lanes("load", 3);
  const int count = d.add("load"); // the vertex's slow steps so far
  const int pin = dp.pins ? d.add("load") : -1;
  std::vector<int> slow;
  for (int k = 0; k < 3; ++k) {
    const auto K = static_cast<std::size_t>(k);
    const int moved = d.add("fsub", {pred[K], p[K]}); // p* - p, the velocity's own
    d.add("store", {d.add("fmul", {moved})});         // v = (p* - p) inv_h
    d.add("store", {pred[K]});                        // p = p*
    slow.push_back(d.add("fcmp", {moved}));           // |p* - p| < SLEEP_SPEED x h
  }
  const int still = d.add("select", {d.add("select", {slow[0], slow[1]}), slow[2]});
  const int next = d.add("iadd", {count, still}); // min(count + 1, 255), or 0
  d.add("store", {next});
  int awake = d.add("fcmp", {next}); // below SLEEP_STEPS: integrated next step
  if (pin >= 0) {
    awake = d.add("select", {awake, pin}); // a pinned vertex is never integrated
  }
  d.add("store", {awake}); // its index at the list's write pointer
  return d;
}

LoopSpec textbook_classifying_velocity_loop(std::uint32_t n, const Datapath& dp, std::vector<ArrayUse> arrays) {
  LoopSpec l = textbook_velocity_loop(n, std::move(arrays));
  l.body = textbook_classifying_velocity_body(dp);
  Dataflow pointer;
  pointer.add("iadd");
  l.recurrences.push_back({"the awake list's write pointer", pointer, 1});
  l.arrays.push_back({"sleep.count (read and written)", 2, 2, {"sleep.count"}});
  l.arrays.push_back({"sleep.awake (written)", 1, 2, {"sleep.awake"}});
  if (dp.pins) {
    l.arrays.push_back({"pins (read)", 1, 2, {"pins"}});
  }
  return l;
}

namespace {

// The colliders applied to positions `p` (ids in `d`); returns the new lanes.
std::vector<int> collide(Dataflow& d, const Datapath& dp, std::vector<int> p) {
  if (dp.sphere) {
    std::vector<int> e, sq;
    for (int k = 0; k < 3; ++k) {
      e.push_back(d.add("fsub", {p[static_cast<std::size_t>(k)]})); // p - c
      sq.push_back(d.add("fmul", {e.back()}));
    }
    const int d2 = d.add("fadd", {d.add("fadd", {sq[0], sq[1]}), sq[2]});
    const int inside = d.add("select", {d.add("fcmp", {d2}), d.add("fcmp", {d2})}); // d2 < r^2 and d2 > 0
    const int k = d.add("fdiv", {d.add("fsqrt", {d2})});                            // r / sqrt(d2)
    for (int c = 0; c < 3; ++c) {
      const auto C = static_cast<std::size_t>(c);
      p[C] = d.add("select", {inside, d.add("fadd", {d.add("fmul", {e[C], k})}), p[C]}); // c + e k
    }
  }
  if (dp.plane) {
    std::vector<int> m;
    for (int k = 0; k < 3; ++k) {
      m.push_back(d.add("fmul", {p[static_cast<std::size_t>(k)]}));
    }
    const int depth = d.add("fsub", {d.add("fadd", {d.add("fadd", {m[0], m[1]}), m[2]})}); // offset - n.p
    const int below = d.add("fcmp", {depth});
    for (int c = 0; c < 3; ++c) {
      const auto C = static_cast<std::size_t>(c);
      p[C] = d.add("select", {below, d.add("fadd", {p[C], d.add("fmul", {depth})}), p[C]}); // p + depth n
    }
  }
  return p;
}

} // namespace

Dataflow textbook_collision_body(const Datapath& dp, bool with_turnaround) {
  Dataflow d;
  const auto p = d.lanes("load", 3);
  if (dp.pins) {
    d.add("load"); // the pin bit: a pinned vertex's write is disabled
  }
  std::vector<int> stores;
  for (int id : collide(d, dp, p)) {
    stores.push_back(d.add("store", {id}));
  }
  if (with_turnaround) {
    d.add("raw", {stores[0]});
  }
  return d;
}

LoopSpec textbook_collision_loop(std::uint32_t n, const Datapath& dp, std::vector<ArrayUse> arrays) {
  LoopSpec c;
  c.name = "validate.collision";
  c.role = LoopRole::Collision;
  c.trips = std::uint64_t{n} * n;
  c.body = textbook_collision_body(dp);
  c.arrays = std::move(arrays);
  return c;
}

LoopSpec textbook_bounds_loop(std::uint32_t n, const Datapath& dp, std::vector<std::string> positions) {
  LoopSpec l;
  l.name = "validate.bounds";
  l.role = LoopRole::Bounds;
  l.trips = std::uint64_t{n} * n;
  const auto p = l.body.lanes("load", 3);
  std::vector<int> tests;
  if (dp.sphere) {
    std::vector<int> sq;
    for (int k = 0; k < 3; ++k) {
      sq.push_back(l.body.add("fmul", {l.body.add("fsub", {p[static_cast<std::size_t>(k)]})}));
    }
    tests.push_back(l.body.add("fcmp", {l.body.add("fadd", {l.body.add("fadd", {sq[0], sq[1]}), sq[2]})}));
  }
  if (dp.plane) {
    std::vector<int> m;
    for (int k = 0; k < 3; ++k) {
      m.push_back(l.body.add("fmul", {p[static_cast<std::size_t>(k)]}));
    }
    tests.push_back(l.body.add("fcmp", {l.body.add("fadd", {l.body.add("fadd", {m[0], m[1]}), m[2]})}));
  }
  l.body.add("select", tests);
  Dataflow flag;
  flag.add("select");
  l.recurrences.push_back({"the any-vertex-inside flag", flag, 1});
  l.arrays = {{"positions (read)", 1, 2, std::move(positions)}};
  return l;
}

Dataflow textbook_jacobi_stage(const Datapath& dp) {
  Dataflow d;
  const auto p = d.lanes("load", 3); // the vertex's own position
  const std::vector<int> own_pin = dp.pins ? d.lanes("load", 1) : std::vector<int>{};
  // Six constraint units, each against a neighbour from the line buffer.
  std::vector<std::vector<int>> corrections; // per unit, the 3 lanes of w f d
  for (int u = 0; u < 6; ++u) {
    const auto q = d.lanes("load", 3);
    std::vector<int> pins = own_pin;
    if (dp.pins) {
      pins.push_back(d.add("load"));
    }
    const int lambda = dp.multipliers ? d.add("select", {d.add("load")}) : -1;
    std::vector<int> dx;
    for (int k = 0; k < 3; ++k) {
      dx.push_back(d.add("fsub", {p[static_cast<std::size_t>(k)], q[static_cast<std::size_t>(k)]}));
    }
    int length = -1;
    const int f = correction_factor(d, dp, dx, pins, lambda, length);
    if (lambda >= 0) {
      d.add("store", {d.add("fsub", {lambda, d.add("fmul", {f, length})})});
    }
    std::vector<int> c;
    for (int k = 0; k < 3; ++k) {
      int wfd = d.add("fmul", {dx[static_cast<std::size_t>(k)], f});
      if (dp.pins) {
        wfd = d.add("select", {wfd, pins[0]}); // w = 0 for a pinned end
      }
      c.push_back(wfd);
    }
    corrections.push_back(c);
  }
  std::vector<int> moved;
  for (int k = 0; k < 3; ++k) {
    const auto K = static_cast<std::size_t>(k);
    // The vertex's twelve corrections (six as an end a, six as an end b, the
    // latter from the units' results for its neighbours) summed in order.
    int acc = corrections[0][K];
    for (int j = 1; j < 12; ++j) {
      acc = d.add("fadd", {acc, corrections[static_cast<std::size_t>(j % 6)][K]});
    }
    moved.push_back(d.add("fadd", {p[K], d.add("fmul", {acc})})); // p + (omega / k) sum
  }
  for (int id : collide(d, dp, moved)) {
    d.add("store", {id});
  }
  return d;
}

std::vector<BufferSpec> textbook_buffers(std::uint32_t max_n, const Datapath& dp, unsigned banks, unsigned per_word) {
  std::vector<BufferSpec> b;
  const std::uint64_t v = std::uint64_t{max_n} * max_n;
  if (dp.pins) {
    BufferSpec s;
    s.name = "pins";
    s.depth = v;
    s.width_bits = 1;
    s.kind = MemoryKind::Bram;
    s.partitions = static_cast<unsigned>(std::min<std::uint64_t>(banks, v));
    b.push_back(s);
  }
  if (dp.multipliers) {
    BufferSpec s;
    s.name = "xpbd.lambda";
    const std::uint64_t constraints = kernel::constraint_count(static_cast<int>(max_n));
    s.depth = std::max<std::uint64_t>(1, (constraints + per_word - 1) / per_word);
    s.width_bits = 32 * per_word;
    s.kind = MemoryKind::Auto;
    s.partitions = static_cast<unsigned>(std::min<std::uint64_t>(banks, s.depth));
    b.push_back(s);
  }
  return b;
}

} // namespace clothsoc::hls::library
