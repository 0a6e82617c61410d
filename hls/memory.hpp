// On-chip memories as the estimator counts them: the geometry of the UltraScale+
// block RAMs and how many blocks a buffer takes. (The cycle-level model of a
// buffer's ports is the SystemC side's: model/mem/onchip_buffer.hpp.)
//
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

#include "hls/device.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace clothsoc::hls {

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

} // namespace clothsoc::hls
