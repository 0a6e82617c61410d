// The cycle-stepped mode: a clocked process (the caller's thread, advancing one
// clock period per step) steps a pipelined loop one clock cycle at a time. Each cycle it issues the next iteration if
//   - the pipeline's II allows it (min_ii cycles since the last issue),
//   - every loop-carried recurrence is satisfied (this iteration starts no
//     earlier than the iteration `distance` before it plus the recurrence's
//     latency), and
//   - the ports of every array the iteration uses are free: an iteration's
//     accesses to an array take its ports from the issue cycle on, `ports` a
//     cycle, and a cycle with a port still taken cannot start another;
// and it retires the loop max(IL-1, 1) cycles after the last issue, with one
// cycle to enter and one to leave an outlined instance. The fast model's
// formula is what this does in closed form; tests hold the two equal.
#pragma once

#include "hls/timing.hpp"

#include <systemc>

#include <cstdint>
#include <functional>
#include <vector>

namespace clothsoc::model {

// Per-cycle reservations of one array's ports.
class PortArbiter {
public:
  explicit PortArbiter(unsigned ports);
  // True if no port is taken at `cycle`.
  bool free_at(std::uint64_t cycle) const;
  // Takes `accesses` port slots from `cycle` on (ports per cycle); returns the last cycle used.
  std::uint64_t take(std::uint64_t cycle, unsigned accesses);
  unsigned busy(std::uint64_t cycle) const;

private:
  static constexpr std::uint64_t kWindow = 256; // cycles ahead an iteration can book
  unsigned ports_;
  std::vector<unsigned> used_;       // ring: port slots taken per cycle
  std::vector<std::uint64_t> cycle_; // ring: the cycle each slot stands for
};

class CycleStepper : public sc_core::sc_module {
public:
  CycleStepper(sc_core::sc_module_name name, sc_core::sc_time period);

  // Steps `loop` to completion, waiting one clock edge per cycle; call from an
  // SC_THREAD. Returns the cycles it took.
  std::uint64_t run(const hls::LoopSpec& loop, const hls::OperatorTable& ops);
  // Waits `cycles` clock edges (an FSM state sequence).
  void idle(std::uint64_t cycles);

  // Called every stepped cycle of a loop with the ports each of its arrays
  // (loop.arrays order) has taken in that cycle; for traces. Unset: no cost.
  using PortObserver = std::function<void(const hls::LoopSpec& loop, const std::vector<unsigned>& busy)>;
  void observe_ports(PortObserver observer) { port_observer_ = std::move(observer); }

  std::uint64_t cycles_stepped() const { return stepped_; }
  std::uint64_t port_stalls() const { return port_stalls_; } // cycles an issue waited for a port

private:
  void tick();

  sc_core::sc_time period_;
  PortObserver port_observer_;
  std::uint64_t stepped_ = 0, port_stalls_ = 0;
};

} // namespace clothsoc::model
