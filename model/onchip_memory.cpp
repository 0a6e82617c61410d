#include "model/onchip_memory.hpp"

#include <systemc>

#include <algorithm>
#include <bit>
#include <sstream>
#include <stdexcept>

namespace clothsoc::model {

namespace {

constexpr const char* kMsgType = "/clothsoc/model/onchip_memory";

std::uint64_t ceil_div(std::uint64_t a, std::uint64_t b) {
  return a / b + (a % b != 0 ? 1 : 0);
}

void check(const BufferSpec& spec) {
  const std::string why = validate(spec);
  if (!why.empty()) {
    throw std::invalid_argument(why);
  }
}

// Whether layout a is better than b: fewer blocks, then true dual port, then fewer
// blocks in depth.
bool better(const BankLayout& a, const BankLayout& b) {
  if (a.blocks() != b.blocks()) {
    return a.blocks() < b.blocks();
  }
  if (a.aspect.simple_dual_port != b.aspect.simple_dual_port) {
    return !a.aspect.simple_dual_port;
  }
  return a.blocks_deep < b.blocks_deep;
}

} // namespace

const char* to_string(MemoryKind kind) {
  switch (kind) {
  case MemoryKind::Bram:
    return "BRAM_18K";
  case MemoryKind::Uram:
    return "URAM";
  case MemoryKind::Auto:
    return "Auto";
  }
  return "?";
}

std::string validate(const BufferSpec& spec) {
  std::ostringstream os;
  os << "buffer '" << spec.name << "': ";
  if (spec.depth == 0) {
    os << "depth must be at least 1 word";
  } else if (spec.width_bits == 0) {
    os << "width must be at least 1 bit";
  } else if (spec.partitions == 0) {
    os << "partition factor must be at least 1";
  } else if (spec.partitions > spec.depth) {
    os << "partition factor " << spec.partitions << " exceeds the depth " << spec.depth << " (a bank would be empty)";
  } else if (spec.kind != MemoryKind::Bram && spec.kind != MemoryKind::Uram && spec.kind != MemoryKind::Auto) {
    os << "unknown memory kind";
  } else {
    return {};
  }
  return os.str();
}

BankLayout layout_bank(std::uint64_t depth, unsigned width_bits, MemoryKind kind, bool allow_simple_dual_port) {
  if (kind == MemoryKind::Auto) {
    throw std::invalid_argument("layout_bank: resolve MemoryKind::Auto first");
  }
  if (depth == 0 || width_bits == 0) {
    return {};
  }
  const auto tile = [&](const MemoryAspect& a) {
    return BankLayout{a, ceil_div(depth, a.depth), ceil_div(width_bits, a.width_bits)};
  };
  if (kind == MemoryKind::Uram) {
    return tile(kUramAspect);
  }
  BankLayout best{};
  bool have = false;
  for (const MemoryAspect& a : kBram18kAspects) {
    if (a.simple_dual_port && !allow_simple_dual_port) {
      continue;
    }
    const BankLayout l = tile(a);
    if (!have || better(l, best)) {
      best = l;
      have = true;
    }
  }
  return best;
}

MemoryKind resolve_kind(const BufferSpec& spec, const Device& device) {
  if (spec.kind != MemoryKind::Auto) {
    return spec.kind;
  }
  const std::uint64_t bram = count_blocks(spec, MemoryKind::Bram, device).blocks;
  const std::uint64_t uram = count_blocks(spec, MemoryKind::Uram, device).blocks;
  if (device.uram <= 0) {
    return MemoryKind::Bram;
  }
  if (device.bram18k <= 0) {
    return MemoryKind::Uram;
  }
  // uram / device.uram < bram / device.bram18k, in integers (block counts far below 2^40).
  const std::uint64_t lhs = uram * static_cast<std::uint64_t>(device.bram18k);
  const std::uint64_t rhs = bram * static_cast<std::uint64_t>(device.uram);
  return lhs < rhs ? MemoryKind::Uram : MemoryKind::Bram;
}

BlockCount count_blocks(const BufferSpec& spec, MemoryKind kind, const Device& device) {
  check(spec);
  if (kind == MemoryKind::Auto) { // decide as if the spec said Auto
    BufferSpec as_auto = spec;
    as_auto.kind = MemoryKind::Auto;
    kind = resolve_kind(as_auto, device);
  }
  BlockCount c;
  c.kind = kind;
  c.banks = spec.partitions;
  const std::uint64_t q = spec.depth / spec.partitions;
  const std::uint64_t r = spec.depth % spec.partitions; // banks holding q + 1 words
  const BankLayout shallow = layout_bank(q, spec.width_bits, kind, spec.one_read_one_write);
  const BankLayout deep = r != 0 ? layout_bank(q + 1, spec.width_bits, kind, spec.one_read_one_write) : shallow;
  c.blocks = r * deep.blocks() + (spec.partitions - r) * shallow.blocks();
  c.bank_depth = r != 0 ? q + 1 : q;
  c.bank = deep;
  return c;
}

BlockCount count_blocks(const BufferSpec& spec, const Device& device) {
  return count_blocks(spec, spec.kind, device);
}

unsigned read_latency(const BufferSpec& spec, const Device& device) {
  if (spec.read_latency_cycles != 0) {
    return spec.read_latency_cycles;
  }
  return resolve_kind(spec, device) == MemoryKind::Uram ? kUramReadLatency : kBramReadLatency;
}

// ---- OnChipBuffer

OnChipBuffer::OnChipBuffer(const BufferSpec& spec, std::uint64_t window_cycles, const Device& device)
    : spec_(spec), count_(count_blocks(spec, device)), read_latency_(model::read_latency(spec, device)),
      window_(std::bit_ceil(std::max<std::uint64_t>(window_cycles, 1))), mask_(window_ - 1) {
  const unsigned banks = count_.banks;
  bank_sdp_.resize(banks, 0);
  first_group_.resize(banks, 0);
  bank_accesses_.resize(banks, 0);
  // Only two bank depths exist (q and q + 1 words); lay each out once.
  const std::uint64_t q = spec.depth / banks;
  const std::uint64_t r = spec.depth % banks;
  const auto sdp_for = [&](std::uint64_t depth) {
    return count_.kind == MemoryKind::Bram &&
           layout_bank(depth, spec.width_bits, MemoryKind::Bram, spec.one_read_one_write).aspect.simple_dual_port;
  };
  const bool sdp_deep = sdp_for(q + 1), sdp_shallow = sdp_for(q);
  for (unsigned b = 0; b < banks; ++b) {
    const bool sdp = b < r ? sdp_deep : sdp_shallow;
    bank_sdp_[b] = sdp ? 1 : 0;
    first_group_[b] = groups_.size();
    if (sdp) {
      groups_.push_back(PortGroup{0, 0, 1}); // the read port
      groups_.push_back(PortGroup{0, 0, 1}); // the write port
    } else {
      groups_.push_back(PortGroup{0, 0, kPortsPerBank});
    }
  }
  slots_.assign(groups_.size() * window_, 0);
}

std::size_t OnChipBuffer::group_of(unsigned bank, bool write) const {
  return first_group_[bank] + (bank_sdp_[bank] != 0 && write ? 1 : 0);
}

std::uint64_t OnChipBuffer::reserve(std::size_t group, std::uint64_t cycle, unsigned bank) {
  PortGroup& g = groups_[group];
  if (cycle < g.forgotten_until) {
    std::ostringstream os;
    os << "buffer '" << spec_.name << "' bank " << bank << ": access at cycle " << cycle
       << " is older than the port-reservation window (cycles before " << g.forgotten_until << " are forgotten; window "
       << window_ << " cycles)";
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
    cycle = g.forgotten_until;
  }
  std::uint64_t t = std::max(cycle, g.full_until);
  const std::uint64_t end = g.full_until + window_;
  while (t < end && slot(group, t) >= g.capacity) {
    ++t;
  }
  if (t >= end) {
    // Push the window on so that t is its last cycle; what falls out with a free
    // port is forgotten, what falls out fully booked stays known (behind full_until).
    const std::uint64_t new_full = t - window_ + 1;
    const std::uint64_t kept_end = std::min(new_full, end);
    for (std::uint64_t x = g.full_until; x < kept_end; ++x) {
      std::uint8_t& s = slot(group, x);
      if (s < g.capacity) {
        g.forgotten_until = x + 1;
      }
      s = 0;
    }
    if (new_full > end) { // cycles never reserved, jumped over
      g.forgotten_until = new_full;
    }
    g.full_until = new_full;
  }
  ++slot(group, t);
  // Cycles at the front that are now fully booked join the known-full stretch; their
  // slots become the ring's new last cycles.
  while (slot(group, g.full_until) >= g.capacity) {
    slot(group, g.full_until) = 0;
    ++g.full_until;
  }
  return t;
}

std::uint64_t OnChipBuffer::access(std::uint64_t word, std::uint64_t cycle, bool write) {
  if (word >= spec_.depth) {
    std::ostringstream os;
    os << "buffer '" << spec_.name << "': word " << word << " is outside its " << spec_.depth << " words";
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
    return cycle;
  }
  const unsigned bank = bank_of(word);
  const std::uint64_t served = reserve(group_of(bank, write), cycle, bank);
  const std::uint64_t stall = served > cycle ? served - cycle : 0;
  stall_cycles_ += stall;
  max_stall_ = std::max(max_stall_, stall);
  ++bank_accesses_[bank];
  if (write) {
    ++writes_;
  } else {
    ++reads_;
  }
  return served;
}

unsigned OnChipBuffer::busy(std::size_t group, std::uint64_t cycle, unsigned bank) const {
  const PortGroup& g = groups_[group];
  if (cycle < g.forgotten_until) {
    std::ostringstream os;
    os << "buffer '" << spec_.name << "' bank " << bank << ": cycle " << cycle
       << " is older than the port-reservation window (cycles before " << g.forgotten_until << " are forgotten)";
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
    return 0;
  }
  if (cycle < g.full_until) {
    return g.capacity;
  }
  if (cycle < g.full_until + window_) {
    return slot(group, cycle);
  }
  return 0;
}

unsigned OnChipBuffer::busy_ports(std::uint64_t cycle, unsigned bank) const {
  if (bank >= count_.banks) {
    std::ostringstream os;
    os << "buffer '" << spec_.name << "': bank " << bank << " does not exist (" << count_.banks << " banks)";
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
    return 0;
  }
  unsigned n = busy(first_group_[bank], cycle, bank);
  if (bank_sdp_[bank] != 0) {
    n += busy(first_group_[bank] + 1, cycle, bank);
  }
  return n;
}

unsigned OnChipBuffer::busy_ports(std::uint64_t cycle) const {
  unsigned n = 0;
  for (unsigned b = 0; b < count_.banks; ++b) {
    n += busy_ports(cycle, b);
  }
  return n;
}

unsigned OnChipBuffer::busiest_bank() const {
  const auto it = std::max_element(bank_accesses_.begin(), bank_accesses_.end());
  return static_cast<unsigned>(it - bank_accesses_.begin());
}

void OnChipBuffer::reset_counters() {
  reads_ = writes_ = stall_cycles_ = max_stall_ = 0;
  std::fill(bank_accesses_.begin(), bank_accesses_.end(), 0);
}

} // namespace clothsoc::model
