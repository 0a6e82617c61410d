// The cycle-level port model of one on-chip buffer (an HLS array): which port of
// which bank serves each access, and when. The buffer's geometry (banks, blocks,
// kind, read latency) is the estimator's (hls/memory.hpp).
#pragma once

#include "hls/device.hpp"
#include "hls/memory.hpp"

#include <cstdint>
#include <vector>

namespace clothsoc::model {

// Cycle-level port model of one buffer (timing only: it holds no data). Each
// access takes one port of its word's bank for one cycle; access() returns the
// cycle it is served at: the first cycle >= the requested one with a suitable
// free port on that bank (either port on a true-dual-port or URAM bank; the read
// port or the write port on a simple-dual-port bank). A read's data is there
// read_latency() cycles after the cycle it is served at.
//
// Reservations per bank: every cycle before a bank's "full" mark has all its ports
// taken (kept as one number), and a ring of window_cycles per-cycle port counts
// follows it. Accesses should come in roughly non-decreasing cycle order: a
// reservation more than window_cycles after the full mark pushes the window on,
// and the cycles that fall out of it with a free port are forgotten. An access
// that asks for a forgotten cycle (more than about window_cycles before the
// latest reservation on its bank that is not behind a fully booked stretch) is
// reported with SC_REPORT_ERROR (and, if the handler returns, served as if asked
// for the oldest cycle still known); fully booked stretches of any length are
// remembered exactly. Memory: window_cycles bytes per bank (two rings on a
// simple-dual-port bank); time per access: O(1) amortised plus the scan over
// busy cycles.
class OnChipBuffer {
public:
  static constexpr std::uint64_t kDefaultWindowCycles = 1024;

  // Auto is resolved on `device`. window_cycles is rounded up to a power of two.
  // An invalid spec throws std::invalid_argument.
  explicit OnChipBuffer(const hls::BufferSpec& spec, std::uint64_t window_cycles = kDefaultWindowCycles,
                        const hls::Device& device = hls::vu9p());

  const hls::BufferSpec& spec() const { return spec_; }
  hls::MemoryKind kind() const { return count_.kind; } // Bram or Uram
  const hls::BlockCount& blocks() const { return count_; }
  unsigned banks() const { return count_.banks; }
  unsigned bank_of(std::uint64_t word) const { return static_cast<unsigned>(word % count_.banks); }
  bool simple_dual_port(unsigned bank) const { return bank_sdp_.at(bank) != 0; }
  unsigned read_latency() const { return read_latency_; }
  std::uint64_t window_cycles() const { return window_; }

  // One access to `word` requested at `cycle`; returns the cycle it is served at.
  // A word outside the buffer is reported with SC_REPORT_ERROR (not served:
  // returns `cycle`, counts nothing).
  std::uint64_t access(std::uint64_t word, std::uint64_t cycle, bool write);
  std::uint64_t read(std::uint64_t word, std::uint64_t cycle) { return access(word, cycle, false); }
  std::uint64_t write(std::uint64_t word, std::uint64_t cycle) { return access(word, cycle, true); }

  // Ports taken at `cycle`, on all banks or on one (0..2 per bank). Asking for a
  // cycle a bank has forgotten is reported with SC_REPORT_ERROR (counts 0).
  unsigned busy_ports(std::uint64_t cycle) const;
  unsigned busy_ports(std::uint64_t cycle, unsigned bank) const;

  // Counters (since construction or reset_counters(); reservations stay).
  std::uint64_t reads() const { return reads_; }
  std::uint64_t writes() const { return writes_; }
  std::uint64_t accesses() const { return reads_ + writes_; }
  std::uint64_t stall_cycles() const { return stall_cycles_; } // sum of (served - requested)
  std::uint64_t max_stall() const { return max_stall_; }       // the longest single wait
  // The busiest ports: accesses per bank, and the bank with the most (the lowest
  // index on a tie), i.e. where contention concentrates.
  std::uint64_t bank_accesses(unsigned bank) const { return bank_accesses_.at(bank); }
  unsigned busiest_bank() const;
  void reset_counters();

private:
  // One group of interchangeable ports of one bank (both ports of a TDP/URAM bank;
  // the read port or the write port of an SDP bank).
  struct PortGroup {
    std::uint64_t full_until = 0;      // cycles in [forgotten_until, full_until): every port taken
    std::uint64_t forgotten_until = 0; // cycles before this are no longer known
    std::uint8_t capacity = hls::kPortsPerBank;
  };
  std::size_t group_of(unsigned bank, bool write) const;
  std::uint64_t reserve(std::size_t group, std::uint64_t cycle, unsigned bank);
  unsigned busy(std::size_t group, std::uint64_t cycle, unsigned bank) const;
  std::uint8_t& slot(std::size_t group, std::uint64_t cycle) { return slots_[group * window_ + (cycle & mask_)]; }
  std::uint8_t slot(std::size_t group, std::uint64_t cycle) const { return slots_[group * window_ + (cycle & mask_)]; }

  hls::BufferSpec spec_;
  hls::BlockCount count_;
  unsigned read_latency_ = hls::kBramReadLatency;
  std::uint64_t window_ = kDefaultWindowCycles;
  std::uint64_t mask_ = kDefaultWindowCycles - 1;
  std::vector<std::uint8_t> bank_sdp_;   // per bank: 1 if simple dual port
  std::vector<std::size_t> first_group_; // per bank: index of its first PortGroup
  std::vector<PortGroup> groups_;
  std::vector<std::uint8_t> slots_; // window_ per group: ports taken at cycle c in slot c & mask_
  std::vector<std::uint64_t> bank_accesses_;
  std::uint64_t reads_ = 0, writes_ = 0, stall_cycles_ = 0, max_stall_ = 0;
};

} // namespace clothsoc::model
