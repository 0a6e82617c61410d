#include "model/mem/onchip_buffer.hpp"

#include <systemc>

#include <algorithm>
#include <bit>
#include <sstream>
#include <stdexcept>

namespace clothsoc::model {

namespace {
constexpr const char* kMsgType = "/clothsoc/model/onchip_memory";
} // namespace

OnChipBuffer::OnChipBuffer(const hls::BufferSpec& spec, std::uint64_t window_cycles, const hls::Device& device)
    : spec_(spec), count_(hls::count_blocks(spec, device)), read_latency_(hls::read_latency(spec, device)),
      window_(std::bit_ceil(std::max<std::uint64_t>(window_cycles, 1))), mask_(window_ - 1) {
  const unsigned banks = count_.banks;
  bank_sdp_.resize(banks, 0);
  first_group_.resize(banks, 0);
  bank_accesses_.resize(banks, 0);
  // Only two bank depths exist (q and q + 1 words); lay each out once.
  const std::uint64_t q = spec.depth / banks;
  const std::uint64_t r = spec.depth % banks;
  const auto sdp_for = [&](std::uint64_t depth) {
    return count_.kind == hls::MemoryKind::Bram &&
           hls::layout_bank(depth, spec.width_bits, hls::MemoryKind::Bram, spec.one_read_one_write)
               .aspect.simple_dual_port;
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
      groups_.push_back(PortGroup{0, 0, hls::kPortsPerBank});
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
