// Maps a kernel variant's on-chip buffers onto BRAM_18K and URAM blocks and checks
// them against a device.
//
// Placement: a buffer of kind Bram or Uram goes where it says. An Auto buffer first
// takes the kind resolve_kind() picks on the device (memory.hpp: the smaller
// share of the device). Then, URAM fallback: while BRAM is over the device's
// count, Auto buffers placed in BRAM move to URAM, the best BRAM saving per URAM
// block first, each only if the URAM it needs is still free; and symmetrically
// when URAM is over (Auto buffers in URAM move to BRAM). A moved buffer is marked
// `fallback`. Greedy, not an optimum; buffers of a fixed kind never move.
//
// Not modelled: SLR boundaries (the device's totals are checked; use one_slr() for
// a design that must stay on one die), LUTRAM, and the blocks the shell or the
// AXI infrastructure take (use scaled() for the share a kernel may have).
#pragma once

#include "hls/device.hpp"
#include "hls/memory.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace clothsoc::hls {

struct BufferAllocation {
  BufferSpec spec;       // as given (kind may be Auto)
  BlockCount count;      // where it went (count.kind: Bram or Uram) and how many blocks
  bool fallback = false; // an Auto buffer moved off its first choice to fit
  MemoryKind kind() const { return count.kind; }
  std::uint64_t bram18k() const { return count.kind == MemoryKind::Bram ? count.blocks : 0; }
  std::uint64_t uram() const { return count.kind == MemoryKind::Uram ? count.blocks : 0; }
  // The spec with its kind resolved, to build the OnChipBuffer of this placement.
  BufferSpec placed() const;
};

struct Allocation {
  std::string design; // a label for messages (may be empty)
  Device device;
  std::vector<BufferAllocation> buffers; // in the order given
  std::uint64_t bram18k = 0;             // totals
  std::uint64_t uram = 0;

  bool bram_fits() const { return bram18k <= static_cast<std::uint64_t>(device.bram18k < 0 ? 0 : device.bram18k); }
  bool uram_fits() const { return uram <= static_cast<std::uint64_t>(device.uram < 0 ? 0 : device.uram); }
  bool fits() const { return bram_fits() && uram_fits(); }
  // Empty when it fits; else by how much it does not, one clause per short
  // resource joined by "; ", e.g.
  //   "needs 13,824 BRAM_18K, the VU9P has 4,320: short by 9,504 (x3.2)"
  // (xR: needed / available, one decimal; "the device has none" when it has 0).
  std::string shortfall() const;
  // A human-readable table: one line per buffer (name, depth x width, banks, kind,
  // blocks, layout, fallback), then the totals against the device and the verdict.
  std::string report() const;
};

// Places `buffers` on `device` (rules above). Invalid specs throw
// std::invalid_argument.
Allocation allocate(const std::vector<BufferSpec>& buffers, const Device& device, std::string design = {});

// For designs that must fit: throws std::runtime_error when `a` does not, with
// "<design> does not fit the <device>: " + a.shortfall() (design: "the design"
// when unnamed).
void require_fit(const Allocation& a);

// allocate() then require_fit(): the allocation of a design that fits, or a refusal.
Allocation allocate_or_refuse(const std::vector<BufferSpec>& buffers, const Device& device, std::string design = {});

// 13824 -> "13,824".
std::string with_thousands(std::uint64_t n);

// The device's on-chip memory in bits (BRAM_18K x 18,432; URAM x 294,912).
std::uint64_t bram_bits(const Device& d);
std::uint64_t uram_bits(const Device& d);

} // namespace clothsoc::hls
