#include "hls/memory.hpp"

#include <algorithm>
#include <bit>
#include <sstream>
#include <stdexcept>

namespace clothsoc::hls {

namespace {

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

} // namespace clothsoc::hls
