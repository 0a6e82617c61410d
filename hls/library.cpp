#include "hls/library.hpp"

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

} // namespace clothsoc::hls::library
