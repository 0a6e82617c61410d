#include "hls/buffer_allocator.hpp"

#include <algorithm>
#include <iomanip>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace clothsoc::hls {

namespace {

std::uint64_t budget(int available) {
  return available < 0 ? 0 : static_cast<std::uint64_t>(available);
}

std::string clause(std::uint64_t needed, std::uint64_t available, const char* what, const std::string& device) {
  std::ostringstream os;
  os << "needs " << with_thousands(needed) << ' ' << what << ", the " << device;
  if (available == 0) {
    os << " has none";
    return os.str();
  }
  os << " has " << with_thousands(available) << ": short by " << with_thousands(needed - available) << " (x"
     << std::fixed << std::setprecision(1) << static_cast<double>(needed) / static_cast<double>(available) << ')';
  return os.str();
}

std::string layout_text(const BlockCount& c) {
  std::ostringstream os;
  const MemoryAspect& a = c.bank.aspect;
  os << c.bank.blocks_deep << 'x' << c.bank.blocks_wide << " of ";
  if (a.depth % 1024 == 0) {
    os << a.depth / 1024 << 'K';
  } else {
    os << a.depth;
  }
  os << 'x' << a.width_bits << (a.simple_dual_port ? " SDP" : "");
  if (c.banks > 1) {
    os << " per bank";
  }
  return os.str();
}

// Moves Auto buffers placed as `from` to `to`, the best saving of `from` blocks per
// `to` block first, while `from` is over its budget and `to` has room.
void fall_back(Allocation& a, MemoryKind from, MemoryKind to, std::uint64_t& from_used, std::uint64_t from_budget,
               std::uint64_t& to_used, std::uint64_t to_budget) {
  struct Candidate {
    std::size_t index;
    BlockCount moved;
  };
  std::vector<Candidate> candidates;
  for (std::size_t i = 0; i < a.buffers.size(); ++i) {
    const BufferAllocation& b = a.buffers[i];
    if (b.spec.kind == MemoryKind::Auto && b.count.kind == from) {
      candidates.push_back({i, count_blocks(b.spec, to, a.device)});
    }
  }
  // Saving ratio from_blocks / to_blocks, descending (cross-multiplied); stable.
  std::stable_sort(candidates.begin(), candidates.end(), [&](const Candidate& x, const Candidate& y) {
    return a.buffers[x.index].count.blocks * y.moved.blocks > a.buffers[y.index].count.blocks * x.moved.blocks;
  });
  for (const Candidate& c : candidates) {
    if (from_used <= from_budget) {
      break;
    }
    BufferAllocation& b = a.buffers[c.index];
    if (to_used + c.moved.blocks > to_budget) {
      continue;
    }
    from_used -= b.count.blocks;
    to_used += c.moved.blocks;
    b.count = c.moved;
    b.fallback = true;
  }
}

} // namespace

BufferSpec BufferAllocation::placed() const {
  BufferSpec s = spec;
  s.kind = count.kind;
  return s;
}

std::string with_thousands(std::uint64_t n) {
  std::string digits = std::to_string(n);
  std::string out;
  const std::size_t len = digits.size();
  for (std::size_t i = 0; i < len; ++i) {
    if (i != 0 && (len - i) % 3 == 0) {
      out += ',';
    }
    out += digits[i];
  }
  return out;
}

std::uint64_t bram_bits(const Device& d) {
  return budget(d.bram18k) * kBram18kBits;
}

std::uint64_t uram_bits(const Device& d) {
  return budget(d.uram) * kUramBits;
}

Allocation allocate(const std::vector<BufferSpec>& buffers, const Device& device, std::string design) {
  Allocation a;
  a.design = std::move(design);
  a.device = device;
  a.buffers.reserve(buffers.size());
  for (const BufferSpec& spec : buffers) {
    BufferAllocation b;
    b.spec = spec;
    b.count = count_blocks(spec, device); // throws on an invalid spec
    (b.count.kind == MemoryKind::Uram ? a.uram : a.bram18k) += b.count.blocks;
    a.buffers.push_back(std::move(b));
  }
  const std::uint64_t bram_budget = budget(device.bram18k), uram_budget = budget(device.uram);
  if (a.bram18k > bram_budget) {
    fall_back(a, MemoryKind::Bram, MemoryKind::Uram, a.bram18k, bram_budget, a.uram, uram_budget);
  } else if (a.uram > uram_budget) {
    fall_back(a, MemoryKind::Uram, MemoryKind::Bram, a.uram, uram_budget, a.bram18k, bram_budget);
  }
  return a;
}

std::string Allocation::shortfall() const {
  std::string out;
  const std::uint64_t bram_budget = budget(device.bram18k), uram_budget = budget(device.uram);
  if (bram18k > bram_budget) {
    out = clause(bram18k, bram_budget, "BRAM_18K", device.name);
  }
  if (uram > uram_budget) {
    if (!out.empty()) {
      out += "; ";
    }
    out += clause(uram, uram_budget, "URAM", device.name);
  }
  return out;
}

std::string Allocation::report() const {
  std::ostringstream os;
  os << "on-chip buffers" << (design.empty() ? "" : " of " + design) << " on the " << device.name << ":\n";
  std::size_t name_width = 6;
  for (const BufferAllocation& b : buffers) {
    name_width = std::max(name_width, b.spec.name.size());
  }
  os << std::left << std::setw(static_cast<int>(name_width)) << "buffer"
     << "  " << std::setw(22) << "depth x width" << std::setw(7) << "banks" << std::setw(10) << "kind" << std::right
     << std::setw(9) << "blocks"
     << "  layout\n";
  for (const BufferAllocation& b : buffers) {
    const std::string shape = with_thousands(b.spec.depth) + " x " + std::to_string(b.spec.width_bits);
    os << std::left << std::setw(static_cast<int>(name_width)) << b.spec.name << "  " << std::setw(22) << shape
       << std::setw(7) << b.spec.partitions << std::setw(10) << to_string(b.count.kind) << std::right << std::setw(9)
       << with_thousands(b.count.blocks) << "  " << layout_text(b.count)
       << (b.spec.kind == MemoryKind::Auto ? (b.fallback ? " (Auto, moved to fit)" : " (Auto)") : "") << '\n';
  }
  const auto share = [](std::uint64_t used, int available) {
    std::ostringstream s;
    if (available <= 0) {
      s << "n/a";
    } else {
      s << std::fixed << std::setprecision(1) << 100.0 * static_cast<double>(used) / available << '%';
    }
    return s.str();
  };
  os << "total: " << with_thousands(bram18k) << " BRAM_18K of " << with_thousands(budget(device.bram18k)) << " ("
     << share(bram18k, device.bram18k) << "), " << with_thousands(uram) << " URAM of "
     << with_thousands(budget(device.uram)) << " (" << share(uram, device.uram) << "): ";
  if (fits()) {
    os << "fits\n";
  } else {
    os << "does not fit: " << shortfall() << '\n';
  }
  return os.str();
}

void require_fit(const Allocation& a) {
  if (a.fits()) {
    return;
  }
  throw std::runtime_error((a.design.empty() ? std::string("the design") : a.design) + " does not fit the " +
                           a.device.name + ": " + a.shortfall());
}

Allocation allocate_or_refuse(const std::vector<BufferSpec>& buffers, const Device& device, std::string design) {
  Allocation a = allocate(buffers, device, std::move(design));
  require_fit(a);
  return a;
}

} // namespace clothsoc::hls
