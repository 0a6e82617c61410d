#include "model/bus/axi.hpp"

#include <algorithm>
#include <sstream>

namespace clothsoc::model {

namespace {

constexpr bool is_power_of_two(std::uint64_t v) {
  return v != 0 && (v & (v - 1)) == 0;
}

tlm::tlm_response_status fail(std::string* why, const std::string& reason) {
  if (why != nullptr) {
    *why = reason;
  }
  return tlm::TLM_BURST_ERROR_RESPONSE;
}

} // namespace

std::string validate(const AxiPortConfig& c) {
  std::ostringstream os;
  if (c.data_bits < 32 || c.data_bits > 1024 || !is_power_of_two(c.data_bits)) {
    os << "data_bits " << c.data_bits << " is not a power of two in 32..1024";
  } else if (c.max_burst_beats < 1 || c.max_burst_beats > kAxiMaxBeats) {
    os << "max_burst_beats " << c.max_burst_beats << " is not in 1.." << kAxiMaxBeats;
  } else if (c.max_outstanding < 1) {
    os << "max_outstanding must be at least 1";
  }
  return os.str();
}

std::vector<AxiBurst> split_bursts(std::uint64_t address, std::uint64_t bytes, const AxiPortConfig& port) {
  std::vector<AxiBurst> out;
  const std::uint64_t beat = port.beat_bytes();
  if (beat == 0 || port.max_burst_beats == 0) {
    return out; // an invalid port moves nothing (validate() says why)
  }
  const std::uint64_t max_bytes = beat * port.max_burst_beats;
  while (bytes > 0) {
    const std::uint64_t to_boundary = kAxi4kBoundary - (address % kAxi4kBoundary);
    const std::uint64_t n = std::min({bytes, max_bytes, to_boundary});
    out.push_back(AxiBurst{address, static_cast<std::uint32_t>(n), static_cast<unsigned>((n + beat - 1) / beat)});
    address += n;
    bytes -= n;
  }
  return out;
}

tlm::tlm_response_status check_burst(const tlm::tlm_generic_payload& p, std::string* why) {
  const std::uint64_t length = p.get_data_length();
  const std::uint64_t address = p.get_address();
  std::ostringstream os;
  const AxiExtension* ext = p.get_extension<AxiExtension>();
  if (ext != nullptr) {
    if (ext->burst != AxiBurstType::Incr) {
      return fail(why, ext->burst == AxiBurstType::Wrap ? "WRAP bursts are not supported (INCR only)"
                                                        : "FIXED bursts are not supported (INCR only)");
    }
    if (ext->beats < 1 || ext->beats > kAxiMaxBeats) {
      os << "burst of " << ext->beats << " beats (1.." << kAxiMaxBeats << ")";
      return fail(why, os.str());
    }
    if (ext->beat_bytes < 4 || ext->beat_bytes > 128 || !is_power_of_two(ext->beat_bytes)) {
      os << "beat of " << ext->beat_bytes << " bytes (a power of two in 4..128)";
      return fail(why, os.str());
    }
    const std::uint64_t full = static_cast<std::uint64_t>(ext->beats) * ext->beat_bytes;
    if (length > full || length <= full - ext->beat_bytes) {
      os << "data length " << length << " does not fill " << ext->beats << " beats of " << ext->beat_bytes << " bytes";
      return fail(why, os.str());
    }
    if ((p.is_read() && ext->write) || (p.is_write() && !ext->write)) {
      return fail(why, "the AxiExtension's direction contradicts the command");
    }
  } else if (length < 1 || length > 128) {
    os << "single access of " << length << " bytes (1..128 without an AxiExtension)";
    return fail(why, os.str());
  }
  if (address / kAxi4kBoundary != (address + length - 1) / kAxi4kBoundary) {
    os << "burst at 0x" << std::hex << address << " of 0x" << length << " bytes crosses a 4 KB boundary";
    return fail(why, os.str());
  }
  if (p.get_byte_enable_ptr() != nullptr) {
    return fail(why, "byte enables are not supported on bursts");
  }
  if (p.get_streaming_width() != length) {
    os << "streaming width " << p.get_streaming_width() << " differs from the data length " << length;
    return fail(why, os.str());
  }
  if (why != nullptr) {
    why->clear();
  }
  return tlm::TLM_OK_RESPONSE;
}

} // namespace clothsoc::model
