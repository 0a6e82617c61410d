#include "model/accel/cycle_stepper.hpp"

#include <algorithm>
#include <deque>
#include <stdexcept>

namespace clothsoc::model {

PortArbiter::PortArbiter(unsigned ports) : ports_(ports), used_(kWindow, 0), cycle_(kWindow, ~std::uint64_t{0}) {
  if (ports == 0) {
    throw std::invalid_argument("PortArbiter: an array needs at least one port");
  }
}

unsigned PortArbiter::busy(std::uint64_t cycle) const {
  const std::size_t slot = cycle % kWindow;
  return cycle_[slot] == cycle ? used_[slot] : 0;
}

bool PortArbiter::free_at(std::uint64_t cycle) const {
  return busy(cycle) == 0;
}

std::uint64_t PortArbiter::take(std::uint64_t cycle, unsigned accesses) {
  std::uint64_t c = cycle;
  while (accesses > 0) {
    if (c - cycle >= kWindow) {
      throw std::logic_error("PortArbiter: an iteration books ports further ahead than the window");
    }
    const std::size_t slot = c % kWindow;
    if (cycle_[slot] != c) {
      cycle_[slot] = c;
      used_[slot] = 0;
    }
    const unsigned n = std::min(accesses, ports_ - used_[slot]);
    used_[slot] += n;
    accesses -= n;
    if (accesses > 0) {
      ++c;
    }
  }
  return c;
}

CycleStepper::CycleStepper(sc_core::sc_module_name name, sc_core::sc_time period)
    : sc_core::sc_module(name), period_(period) {}

// One clock cycle. The edges are those of the accelerator's clock (every
// process of the model acts on its 10 ns grid), generated only while the
// stepper runs: a free-running sc_clock would keep the simulation alive after
// the host is done.
void CycleStepper::tick() {
  wait(period_);
  ++stepped_;
}

void CycleStepper::idle(std::uint64_t cycles) {
  for (std::uint64_t k = 0; k < cycles; ++k) {
    tick();
  }
}

std::uint64_t CycleStepper::run(const hls::LoopSpec& loop, const hls::OperatorTable& ops) {
  if (loop.trips == 0) {
    return 0;
  }
  const unsigned il = loop.body.latency(ops) + loop.extra_latency;
  const std::uint64_t drain = std::max<unsigned>(il > 0 ? il - 1 : 0, 1);
  const unsigned min_ii = std::max(1u, loop.min_ii);
  std::vector<PortArbiter> ports;
  for (const hls::ArrayUse& a : loop.arrays) {
    ports.emplace_back(a.ports);
  }
  struct Rec {
    unsigned latency, distance;
  };
  std::vector<Rec> recs;
  std::size_t history = 1;
  for (const hls::Recurrence& r : loop.recurrences) {
    recs.push_back({r.chain.latency(ops), std::max(1u, r.distance)});
    history = std::max<std::size_t>(history, r.distance);
  }
  std::deque<std::uint64_t> issued; // issue cycles of the last `history` iterations
  std::vector<unsigned> busy;

  std::uint64_t t = 0; // cycles since the loop was entered
  if (loop.instance) {
    tick(); // the instance's entry state
    ++t;
  }
  std::uint64_t next = 0; // the next iteration to issue
  std::uint64_t last_issue = 0;
  for (;;) {
    if (next < loop.trips) {
      bool ok = next == 0 || t >= last_issue + min_ii;
      for (const Rec& r : recs) {
        if (ok && next >= r.distance) {
          ok = t >= issued[issued.size() - r.distance] + r.latency;
        }
      }
      bool ports_free = true;
      for (const PortArbiter& p : ports) {
        ports_free = ports_free && p.free_at(t);
      }
      if (ok && !ports_free) {
        ++port_stalls_;
      }
      if (ok && ports_free) {
        for (std::size_t k = 0; k < ports.size(); ++k) {
          ports[k].take(t, loop.arrays[k].accesses);
        }
        issued.push_back(t);
        if (issued.size() > history) {
          issued.pop_front();
        }
        last_issue = t;
        ++next;
      }
    }
    if (port_observer_) {
      busy.clear();
      for (const PortArbiter& p : ports) {
        busy.push_back(p.busy(t));
      }
      port_observer_(loop, busy);
    }
    if (next == loop.trips && t >= last_issue + drain) {
      break;
    }
    tick();
    ++t;
  }
  if (loop.instance) {
    tick(); // the exit state
    ++t;
  }
  return t;
}

} // namespace clothsoc::model
