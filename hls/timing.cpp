#include "hls/timing.hpp"

#include <algorithm>
#include <stdexcept>

namespace clothsoc::hls {

OperatorTable OperatorTable::vitis_ultrascale_plus() {
  OperatorTable t;
  // latency, DSP, and rough LUT/FF per operator instance (single precision).
  t.ops_ = {
      {"fadd", {3, 2, 230, 350}},
      {"fsub", {3, 2, 230, 350}},
      {"fmul", {2, 3, 80, 150}},
      {"fdiv", {8, 0, 780, 800}},
      {"fsqrt", {7, 0, 470, 500}},
      {"frsqrt", {9, 4, 500, 600}},
      {"fcmp", {1, 0, 70, 30}},
      {"sitofp", {3, 0, 200, 300}},
      {"load", {2, 0, 0, 40}},
      {"store", {1, 0, 0, 10}},
      {"select", {1, 0, 40, 0}},
      {"iadd", {1, 0, 40, 40}},
      // A read of a memory interface (1 cycle, the spec's "BRAM read 1 (interface)"),
      // and a BRAM's write-to-read turnaround: a word written in cycle t is read from t+1.
      {"load_if", {1, 0, 0, 40}},
      {"raw", {1, 0, 0, 0}},
  };
  return t;
}

const OpSpec& OperatorTable::at(const std::string& op) const {
  const auto it = ops_.find(op);
  if (it == ops_.end()) {
    std::string known;
    for (const auto& [name, spec] : ops_) {
      known += (known.empty() ? "" : ", ") + name;
    }
    throw std::invalid_argument("unknown operator '" + op + "' (known: " + known + ")");
  }
  return it->second;
}

void OperatorTable::set_latency(const std::string& op, unsigned latency) {
  (void)at(op);
  if (latency == 0 || latency > 1000) {
    throw std::invalid_argument("operator '" + op + "': latency must be 1..1000 cycles, got " +
                                std::to_string(latency));
  }
  ops_[op].latency = latency;
}

void OperatorTable::apply_override(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == assignment.size()) {
    throw std::invalid_argument("bad operator override '" + assignment + "' (expected OP=CYCLES, e.g. fdiv=12)");
  }
  const std::string op = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  (void)at(op); // an unknown operator is named first
  // Digits only (stoul would take "-5", " 5" or "+5"); the value is checked as
  // given, never clamped first, and quoted as given when it is refused.
  if (value.find_first_not_of("0123456789") != std::string::npos) {
    throw std::invalid_argument("bad operator override '" + assignment + "': '" + value + "' is not a cycle count");
  }
  const std::string digits = value.substr(std::min(value.find_first_not_of('0'), value.size() - 1));
  if (digits.size() > 4 || std::stoul(digits) == 0 || std::stoul(digits) > 1000) {
    throw std::invalid_argument("operator '" + op + "': latency must be 1..1000 cycles, got " + value);
  }
  set_latency(op, static_cast<unsigned>(std::stoul(digits)));
}

int Dataflow::add(const std::string& op, std::vector<int> after) {
  for (int a : after) {
    if (a < 0 || a >= static_cast<int>(nodes_.size())) {
      throw std::logic_error("Dataflow::add: unknown predecessor " + std::to_string(a));
    }
  }
  nodes_.push_back({op, std::move(after)});
  return static_cast<int>(nodes_.size()) - 1;
}

std::vector<int> Dataflow::lanes(const std::string& op, int count, std::vector<int> after) {
  std::vector<int> ids;
  for (int k = 0; k < count; ++k) {
    ids.push_back(add(op, after));
  }
  return ids;
}

unsigned Dataflow::latency(const OperatorTable& t) const {
  // Nodes are added after their predecessors, so one pass in order suffices.
  std::vector<unsigned> finish(nodes_.size(), 0);
  unsigned longest = 0;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    unsigned start = 0;
    for (int a : nodes_[i].after) {
      start = std::max(start, finish[static_cast<std::size_t>(a)]);
    }
    finish[i] = start + t.at(nodes_[i].op).latency;
    longest = std::max(longest, finish[i]);
  }
  return longest;
}

std::map<std::string, unsigned> Dataflow::op_counts() const {
  std::map<std::string, unsigned> counts;
  for (const Node& n : nodes_) {
    ++counts[n.op];
  }
  return counts;
}

std::uint64_t pipelined_cycles(std::uint64_t tc, std::uint64_t ii, std::uint64_t il) {
  if (tc == 0) {
    return 0;
  }
  return ii * (tc - 1) + std::max<std::uint64_t>(il > 0 ? il - 1 : 0, 1);
}

LoopTiming time_loop(const LoopSpec& loop, const OperatorTable& ops) {
  LoopTiming t;
  t.name = loop.name;
  t.unit = loop.unit;
  t.trips = loop.trips;
  t.ii = std::max(1u, loop.min_ii);
  t.ii_bound = "pragma";
  for (const ArrayUse& a : loop.arrays) {
    if (a.ports == 0) {
      throw std::invalid_argument("loop '" + loop.name + "': array '" + a.array + "' has no ports");
    }
    const unsigned ii = (a.accesses + a.ports - 1) / a.ports;
    // A pragma that states the II a bound sets (for the cycle-stepped mode) is
    // named by that bound.
    if (ii > t.ii || (ii == t.ii && ii > 1 && t.ii_bound == "pragma")) {
      t.ii = ii;
      t.ii_bound = "ports of " + a.array + " (" + std::to_string(a.accesses) + " accesses, " + std::to_string(a.ports) +
                   " ports)";
    }
  }
  for (const Recurrence& r : loop.recurrences) {
    const unsigned lat = r.chain.latency(ops);
    const unsigned ii = (lat + r.distance - 1) / std::max(1u, r.distance);
    if (ii > t.ii || (ii == t.ii && ii > 1 && t.ii_bound == "pragma")) {
      t.ii = ii;
      t.ii_bound = "recurrence: " + r.why + " (" + std::to_string(lat) + " cycles)";
    }
  }
  t.il = loop.body.latency(ops) + loop.extra_latency;
  t.cycles = pipelined_cycles(loop.trips, t.ii, t.il) + (loop.instance && loop.trips > 0 ? 2 : 0);
  for (const auto& [op, count] : loop.body.op_counts()) {
    const OpSpec& s = ops.at(op);
    const unsigned units = (count + t.ii - 1) / t.ii * std::max(1u, loop.copies);
    t.dsp += units * s.dsp;
    t.lut += units * s.lut;
    t.ff += units * s.ff;
  }
  return t;
}

std::vector<std::pair<std::string, double>> buffer_ports_busy(const LoopSpec& loop, unsigned ii) {
  std::vector<std::pair<std::string, double>> out;
  if (loop.trips == 0) {
    return out;
  }
  for (const ArrayUse& a : loop.arrays) {
    for (const std::string& b : a.buffers) {
      auto it = std::find_if(out.begin(), out.end(), [&](const auto& e) { return e.first == b; });
      if (it == out.end()) {
        out.emplace_back(b, 0.0);
        it = out.end() - 1;
      }
      it->second += static_cast<double>(a.accesses) * loop.copies / std::max(1u, ii);
    }
  }
  return out;
}

} // namespace clothsoc::hls
