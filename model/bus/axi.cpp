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

std::uint64_t AxiTrainExtension::next_token() {
  static std::uint64_t last = 0; // SystemC simulates in one OS thread
  return ++last;
}

std::vector<AxiBurst> split_bursts(std::uint64_t address, std::uint64_t bytes, const AxiPortConfig& port) {
  std::vector<AxiBurst> out;
  split_bursts(address, bytes, port, out);
  return out;
}

std::size_t count_bursts(std::uint64_t address, std::uint64_t bytes, const AxiPortConfig& port) {
  const std::uint64_t max_bytes = std::uint64_t{port.beat_bytes()} * port.max_burst_beats;
  if (max_bytes == 0 || bytes == 0) {
    return 0;
  }
  const auto per = [&](std::uint64_t n) { return (n + max_bytes - 1) / max_bytes; };
  // The part up to the first 4 KB boundary, the whole pages, the rest.
  const std::uint64_t head = std::min(bytes, kAxi4kBoundary - address % kAxi4kBoundary);
  const std::uint64_t pages = (bytes - head) / kAxi4kBoundary;
  const std::uint64_t tail = (bytes - head) % kAxi4kBoundary;
  return static_cast<std::size_t>(per(head) + pages * per(kAxi4kBoundary) + per(tail));
}

void split_bursts(std::uint64_t address, std::uint64_t bytes, const AxiPortConfig& port, std::vector<AxiBurst>& out) {
  out.clear();
  const std::uint64_t beat = port.beat_bytes();
  if (beat == 0 || port.max_burst_beats == 0) {
    return; // an invalid port moves nothing (validate() says why)
  }
  const std::uint64_t max_bytes = beat * port.max_burst_beats;
  while (bytes > 0) {
    const std::uint64_t to_boundary = kAxi4kBoundary - (address % kAxi4kBoundary);
    const std::uint64_t n = std::min({bytes, max_bytes, to_boundary});
    out.push_back(AxiBurst{address, static_cast<std::uint32_t>(n), static_cast<unsigned>((n + beat - 1) / beat)});
    address += n;
    bytes -= n;
  }
}

namespace {

// The rules of a single burst (a payload without a train): its extension's
// attributes, or a single beat without one, and the 4 KB boundary. The message
// is built only for a burst that fails: this check runs on every burst, and a
// stream's construction costs more than the check.
tlm::tlm_response_status check_one(const tlm::tlm_generic_payload& p, const AxiExtension* ext, std::uint64_t address,
                                   std::uint64_t length, std::string* why) {
  if (ext != nullptr) {
    if (ext->burst != AxiBurstType::Incr) {
      return fail(why, ext->burst == AxiBurstType::Wrap ? "WRAP bursts are not supported (INCR only)"
                                                        : "FIXED bursts are not supported (INCR only)");
    }
    if (ext->beats < 1 || ext->beats > kAxiMaxBeats) {
      std::ostringstream os;
      os << "burst of " << ext->beats << " beats (1.." << kAxiMaxBeats << ")";
      return fail(why, os.str());
    }
    if (ext->beat_bytes < 4 || ext->beat_bytes > 128 || !is_power_of_two(ext->beat_bytes)) {
      std::ostringstream os;
      os << "beat of " << ext->beat_bytes << " bytes (a power of two in 4..128)";
      return fail(why, os.str());
    }
    const std::uint64_t full = static_cast<std::uint64_t>(ext->beats) * ext->beat_bytes;
    if (length > full || length <= full - ext->beat_bytes) {
      std::ostringstream os;
      os << "data length " << length << " does not fill " << ext->beats << " beats of " << ext->beat_bytes << " bytes";
      return fail(why, os.str());
    }
    if ((p.is_read() && ext->write) || (p.is_write() && !ext->write)) {
      return fail(why, "the AxiExtension's direction contradicts the command");
    }
  } else if (length < 1 || length > 128) {
    std::ostringstream os;
    os << "single access of " << length << " bytes (1..128 without an AxiExtension)";
    return fail(why, os.str());
  }
  if (length > 0 && address / kAxi4kBoundary != (address + length - 1) / kAxi4kBoundary) {
    std::ostringstream os;
    os << "burst at 0x" << std::hex << address << " of 0x" << length << " bytes crosses a 4 KB boundary";
    return fail(why, os.str());
  }
  return tlm::TLM_OK_RESPONSE;
}

} // namespace

tlm::tlm_response_status check_burst(const tlm::tlm_generic_payload& p, std::string* why) {
  const std::uint64_t length = p.get_data_length();
  const std::uint64_t address = p.get_address();
  const AxiExtension* ext = p.get_extension<AxiExtension>();
  const AxiTrainExtension* train = p.get_extension<AxiTrainExtension>();
  if (train != nullptr && train->count > 0) {
    if (ext == nullptr) {
      return fail(why, "a burst train without its AxiExtension");
    }
    const AxiPortConfig port = train_port(ext->beat_bytes, train->max_burst_beats);
    if (ext->beat_bytes < 4 || ext->beat_bytes > 128 || !is_power_of_two(ext->beat_bytes) || !validate(port).empty()) {
      std::ostringstream os;
      os << "a burst train of beats of " << ext->beat_bytes << " bytes and bursts of up to " << train->max_burst_beats
         << " beats (a power of two in 4..128 bytes, 1.." << kAxiMaxBeats << " beats)";
      return fail(why, os.str());
    }
    if (ext->burst != AxiBurstType::Incr) {
      return fail(why, "a burst train of other than INCR bursts");
    }
    if ((p.is_read() && ext->write) || (p.is_write() && !ext->write)) {
      return fail(why, "the AxiExtension's direction contradicts the command");
    }
    if (const std::size_t n = count_bursts(address, length, port); n != train->count) {
      std::ostringstream os;
      os << "a burst train of " << train->count << " bursts where its range makes " << n;
      return fail(why, os.str());
    }
  } else if (const auto s = check_one(p, ext, address, length, why); s != tlm::TLM_OK_RESPONSE) {
    return s;
  }
  if (p.get_byte_enable_ptr() != nullptr) {
    return fail(why, "byte enables are not supported on bursts");
  }
  if (p.get_streaming_width() != length) {
    std::ostringstream os;
    os << "streaming width " << p.get_streaming_width() << " differs from the data length " << length;
    return fail(why, os.str());
  }
  if (why != nullptr) {
    why->clear();
  }
  return tlm::TLM_OK_RESPONSE;
}

} // namespace clothsoc::model
