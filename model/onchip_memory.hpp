// On-chip memories: the geometry of the UltraScale+ block RAMs, how many blocks a
// buffer takes, and a cycle-level model of a buffer's ports.
//
// BRAM_18K (RAMB18E2, UG573): 18 Kb = 18,432 bits. True dual port (two ports, each
// reads or writes) as 16K x1, 8K x2, 4K x4, 2K x9 or 1K x18; simple dual port (one
// read port plus one write port, their data paths joined) as 512 x36. The 36-bit
// shape exists only as SDP in an 18 Kb block (a TDP port is at most 18 bits), and
// 512 x72 (36,864 bits) is the SDP shape of a RAMB36E2, which is two BRAM_18K:
// Vitis counts a RAMB36 as 2 BRAM_18K, and no RAMB36 shape (32K x1 .. 1K x36 TDP,
// 512 x72 SDP) takes fewer 18 Kb units than the RAMB18 shapes side by side, so
// counting in RAMB18 shapes gives the BRAM_18K figure.
// URAM288: 288 Kb = 294,912 bits, 4K x72 only, two ports (each reads or writes).
//
// A buffer (an HLS array) is `partitions` independent banks (cyclic partitioning:
// word w lives in bank w % partitions, at address w / partitions). Every bank has
// two ports, and a port does at most one access per cycle. A bank deeper or wider
// than one block is a grid of blocks behind the same two ports.
//
// Block count of a bank of depth d and width w:
//   BRAM: min over the allowed configurations (D x W) of ceil(d / D) * ceil(w / W).
//         The 512 x36 SDP configuration is allowed only when the spec says the
//         buffer needs at most one read and one write per bank per cycle
//         (one_read_one_write; a single-port RAM qualifies). Ties go to true dual
//         port, then to the fewest blocks in depth (no output multiplexer).
//   URAM: ceil(d / 4096) * ceil(w / 72).
// A buffer's count is the sum over its banks (when partitions does not divide the
// depth, the first depth % partitions banks hold one word more).
//
// MemoryKind::Auto. In absolute bits BRAM never loses: a 4K x72 URAM is exactly
// 4 x 4 BRAM_18K in 1K x18, so the 1K x18 tiling of any shape takes at most as many
// bits as its URAM tiling. What matters is which of the two scarce resources a
// buffer eats into, so Auto takes the kind that uses the smaller share of the
// device's blocks of that kind (= the smaller share of its BRAM or URAM bits):
// URAM when uram_blocks / device.uram < bram_blocks / device.bram18k, BRAM on a
// tie (lower read latency, finer grain). On the VU9P (4320 BRAM_18K, 960 URAM)
// that is: URAM when one URAM replaces more than 4.5 BRAM_18K. The allocator
// (buffer_allocator.hpp) may then move an Auto buffer to the other kind to fit.
//
// Read latency (cycles from the port access to the data): BRAM 1 (the Vitis
// interface latency; hls-timing.md gives 1 to 2), URAM 2 (its output register,
// which it needs to meet timing; Vitis BIND_STORAGE latency can set 1..3). A spec
// may override it.
//
// No LUTRAM: every buffer goes to block memory, even one small enough that Vitis
// would put it in LUTs.
#pragma once

#include "model/device.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace clothsoc::model {

enum class MemoryKind : std::uint8_t { Bram, Uram, Auto };
// "BRAM_18K", "URAM", "Auto".
const char* to_string(MemoryKind kind);

inline constexpr std::uint64_t kBram18kBits = 18432;
inline constexpr std::uint64_t kUramBits = 294912;
inline constexpr unsigned kPortsPerBank = 2;
inline constexpr unsigned kBramReadLatency = 1;
inline constexpr unsigned kUramReadLatency = 2;

// One configuration of a block: depth x width, and whether it is the simple-dual-
// port one (one read port, one write port).
struct MemoryAspect {
  std::uint64_t depth = 0;
  unsigned width_bits = 0;
  bool simple_dual_port = false;
};

inline constexpr std::array<MemoryAspect, 6> kBram18kAspects{
    {{16384, 1, false}, {8192, 2, false}, {4096, 4, false}, {2048, 9, false}, {1024, 18, false}, {512, 36, true}}};
inline constexpr MemoryAspect kUramAspect{4096, 72, false};

struct BufferSpec {
  std::string name;
  std::uint64_t depth = 0; // words, >= 1
  unsigned width_bits = 0; // bits per word, >= 1
  unsigned partitions = 1; // cyclic partition factor: banks, 1..depth
  MemoryKind kind = MemoryKind::Bram;
  unsigned read_latency_cycles = 0; // 0: the kind's default (BRAM 1, URAM 2)
  // The buffer does at most one read and one write per bank per cycle, so BRAM
  // may use the 512 x36 simple-dual-port configuration.
  bool one_read_one_write = false;
};

// Empty for a valid spec, else what is wrong.
std::string validate(const BufferSpec& spec);

// How one bank is built: a grid of blocks_deep x blocks_wide blocks of `aspect`.
struct BankLayout {
  MemoryAspect aspect;
  std::uint64_t blocks_deep = 0;
  std::uint64_t blocks_wide = 0;
  std::uint64_t blocks() const { return blocks_deep * blocks_wide; }
};

// The cheapest layout of a bank of `depth` words of `width_bits` (kind Bram or
// Uram; Auto throws std::invalid_argument). Depth or width 0: no blocks.
BankLayout layout_bank(std::uint64_t depth, unsigned width_bits, MemoryKind kind, bool allow_simple_dual_port);

struct BlockCount {
  MemoryKind kind = MemoryKind::Bram; // Bram or Uram, never Auto
  std::uint64_t blocks = 0;           // over all banks
  unsigned banks = 1;
  std::uint64_t bank_depth = 0; // words of the deepest bank
  BankLayout bank;              // the deepest bank's layout
  std::uint64_t block_bits() const { return kind == MemoryKind::Uram ? kUramBits : kBram18kBits; }
  std::uint64_t bits() const { return blocks * block_bits(); }
};

// The blocks the spec takes as `kind` (Auto: as resolve_kind decides on
// `device`). An invalid spec throws std::invalid_argument with validate()'s text.
BlockCount count_blocks(const BufferSpec& spec, MemoryKind kind, const Device& device = vu9p());
// The blocks the spec takes as its own kind.
BlockCount count_blocks(const BufferSpec& spec, const Device& device = vu9p());
// spec.kind, or for Auto the kind chosen by the rule above on `device`.
MemoryKind resolve_kind(const BufferSpec& spec, const Device& device = vu9p());
// spec.read_latency_cycles, or the default of the resolved kind.
unsigned read_latency(const BufferSpec& spec, const Device& device = vu9p());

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
  explicit OnChipBuffer(const BufferSpec& spec, std::uint64_t window_cycles = kDefaultWindowCycles,
                        const Device& device = vu9p());

  const BufferSpec& spec() const { return spec_; }
  MemoryKind kind() const { return count_.kind; } // Bram or Uram
  const BlockCount& blocks() const { return count_; }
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
    std::uint8_t capacity = kPortsPerBank;
  };
  std::size_t group_of(unsigned bank, bool write) const;
  std::uint64_t reserve(std::size_t group, std::uint64_t cycle, unsigned bank);
  unsigned busy(std::size_t group, std::uint64_t cycle, unsigned bank) const;
  std::uint8_t& slot(std::size_t group, std::uint64_t cycle) { return slots_[group * window_ + (cycle & mask_)]; }
  std::uint8_t slot(std::size_t group, std::uint64_t cycle) const { return slots_[group * window_ + (cycle & mask_)]; }

  BufferSpec spec_;
  BlockCount count_;
  unsigned read_latency_ = kBramReadLatency;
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
