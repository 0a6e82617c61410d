// Timestamped activity a module reports to whoever traces it. Loosely timed
// models run ahead of simulated time (an AXI transfer returns with the
// completion of its last burst annotated, a DDR access is served at its
// arrival), so a signal written when the call happens would show the activity
// at the wrong time: modules report what happened and when, and a tracer
// replays it at those times. With no observer set nothing is recorded.
#pragma once

#include <systemc>

#include <cstdint>
#include <functional>

namespace clothsoc::model {

struct Activity {
  // AxiBurst: a burst with both times known (loosely timed: reported when it is
  // issued). Approximately timed, a burst is reported twice instead: AxiIssue
  // at its address handshake (start), AxiDone when its last beat is known (end).
  enum class Kind { AxiBurst, AxiIssue, AxiDone, DdrAccess };
  Kind kind = Kind::AxiBurst;
  bool write = false;
  std::uint64_t address = 0;
  std::uint64_t bytes = 0;
  unsigned beats = 0;     // AxiBurst: the burst's length
  unsigned channel = 0;   // DdrAccess: the channel that served this piece
  sc_core::sc_time start; // AxiBurst: the address handshake; DdrAccess: the channel starts on it
  sc_core::sc_time end;   // AxiBurst: the last beat; DdrAccess: the channel is free again
};

using ActivityObserver = std::function<void(const Activity&)>;

} // namespace clothsoc::model
