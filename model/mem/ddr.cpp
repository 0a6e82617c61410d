#include "model/mem/ddr.hpp"

#include "model/bus/axi.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace clothsoc::model {

namespace {

constexpr const char* kMsgType = "/clothsoc/model/ddr";

void free_memory(void* q) {
  std::free(q);
}

std::uint8_t* allocate(std::uint64_t bytes) {
  void* q = std::calloc(static_cast<std::size_t>(std::max<std::uint64_t>(bytes, 1)), 1);
  if (q == nullptr) {
    std::ostringstream os;
    os << "cannot allocate " << bytes << " bytes of DDR";
    SC_REPORT_FATAL(kMsgType, os.str().c_str());
  }
  return static_cast<std::uint8_t*>(q);
}

bool enabled(const tlm::tlm_generic_payload& p, std::uint64_t i) {
  const unsigned char* be = p.get_byte_enable_ptr();
  return be == nullptr || be[i % p.get_byte_enable_length()] == TLM_BYTE_ENABLED;
}

} // namespace

Ddr::Ddr(sc_core::sc_module_name name, const DdrConfig& cfg)
    : sc_core::sc_module(name), socket("socket"), cfg_(cfg), mem_(allocate(cfg.capacity_bytes), &free_memory),
      channel_busy_(std::max(cfg.channels, 1u)), peq_(this, &Ddr::peq_cb) {
  if (cfg_.capacity_bytes == 0 || cfg_.channels == 0 || cfg_.interleave_bytes == 0 ||
      !(cfg_.channel_gbytes_per_s > 0.0)) {
    SC_REPORT_ERROR(kMsgType, "DDR configuration needs a capacity, channels, an interleave and a bandwidth > 0");
    cfg_.channels = std::max(cfg_.channels, 1u);
    cfg_.interleave_bytes = std::max<std::uint64_t>(cfg_.interleave_bytes, 1);
    if (!(cfg_.channel_gbytes_per_s > 0.0)) {
      cfg_.channel_gbytes_per_s = 1.0;
    }
  }
  socket.register_b_transport(this, &Ddr::b_transport);
  socket.register_nb_transport_fw(this, &Ddr::nb_transport_fw);
  socket.register_get_direct_mem_ptr(this, &Ddr::get_direct_mem_ptr);
  socket.register_transport_dbg(this, &Ddr::transport_dbg);
}

// The channel's busy intervals, kept merged. A loosely timed initiator can
// arrive "earlier" than one already booked (two streams decoupled in time), so
// a burst takes the first gap at or after its arrival long enough for it;
// arrivals in time order (one stream, or approximately timed) reduce to
// begin = max(arrival, the channel's last end).
sc_core::sc_time Ddr::reserve(std::size_t channel, const sc_core::sc_time& arrival, const sc_core::sc_time& busy) {
  auto& m = channel_busy_[channel];
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  while (!m.empty() && m.begin()->second <= now) {
    m.erase(m.begin()); // nothing can arrive before now
  }
  sc_core::sc_time t = arrival;
  auto it = m.upper_bound(t);
  if (it != m.begin()) {
    const auto prev = std::prev(it);
    t = std::max(t, prev->second);
  }
  while (it != m.end() && it->first < t + busy) {
    t = std::max(t, it->second);
    ++it;
  }
  const sc_core::sc_time end = t + busy;
  // Insert [t, end), merging with a neighbour it touches.
  auto next = m.lower_bound(t);
  sc_core::sc_time start = t;
  sc_core::sc_time stop = end;
  if (next != m.begin()) {
    const auto prev = std::prev(next);
    if (prev->second == t) {
      start = prev->first;
      m.erase(prev);
    }
  }
  next = m.lower_bound(end);
  if (next != m.end() && next->first == end) {
    stop = next->second;
    m.erase(next);
  }
  m[start] = stop;
  return end;
}

sc_core::sc_time Ddr::serve(tlm::tlm_generic_payload& p, const sc_core::sc_time& arrival) {
  const std::uint64_t address = p.get_address();
  const std::uint64_t length = p.get_data_length();
  if (length > cfg_.capacity_bytes || address > cfg_.capacity_bytes - length) {
    p.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return arrival;
  }
  if (p.get_streaming_width() != length) {
    p.set_response_status(tlm::TLM_BURST_ERROR_RESPONSE);
    return arrival;
  }
  std::uint8_t* mem = mem_.get() + address;
  std::uint8_t* data = p.get_data_ptr();
  switch (p.get_command()) {
  case tlm::TLM_READ_COMMAND:
  case tlm::TLM_WRITE_COMMAND:
    if (data == nullptr && length > 0) {
      p.set_response_status(tlm::TLM_GENERIC_ERROR_RESPONSE);
      return arrival;
    }
    if (p.get_byte_enable_ptr() == nullptr || p.get_byte_enable_length() == 0) {
      if (p.is_read()) {
        std::memcpy(data, mem, length);
      } else {
        std::memcpy(mem, data, length);
      }
    } else {
      for (std::uint64_t i = 0; i < length; ++i) {
        if (!enabled(p, i)) {
          continue;
        }
        if (p.is_read()) {
          data[i] = mem[i];
        } else {
          mem[i] = data[i];
        }
      }
    }
    (p.is_read() ? bytes_read_ : bytes_written_) += length;
    break;
  case tlm::TLM_IGNORE_COMMAND:
    if (const AxiExtension* ext = p.get_extension<AxiExtension>(); ext != nullptr) {
      (ext->write ? bytes_written_ : bytes_read_) += length;
      break;
    }
    p.set_response_status(tlm::TLM_OK_RESPONSE); // a plain TLM ignore: nothing to do, no cost
    return arrival;
  }
  ++transactions_;
  p.set_dmi_allowed(true);
  p.set_response_status(tlm::TLM_OK_RESPONSE);

  // Each interleave-sized piece occupies its channel; the burst answers when the
  // last piece is through, plus the latency.
  sc_core::sc_time last = arrival;
  std::uint64_t a = address;
  std::uint64_t left = length;
  while (left > 0) {
    const std::uint64_t piece = std::min(left, cfg_.interleave_bytes - a % cfg_.interleave_bytes);
    const auto channel = static_cast<std::size_t>((a / cfg_.interleave_bytes) % cfg_.channels);
    const sc_core::sc_time busy(static_cast<double>(piece) / (cfg_.channel_gbytes_per_s * 1e9), sc_core::SC_SEC);
    const sc_core::sc_time free_again = reserve(channel, arrival, busy);
    last = std::max(last, free_again);
    if (observer_) {
      Activity act;
      act.kind = Activity::Kind::DdrAccess;
      act.write =
          p.is_write() || (p.get_command() == tlm::TLM_IGNORE_COMMAND && p.get_extension<AxiExtension>()->write);
      act.address = a;
      act.bytes = piece;
      act.channel = static_cast<unsigned>(channel);
      act.start = free_again - busy;
      act.end = free_again;
      observer_(act);
    }
    a += piece;
    left -= piece;
  }
  return last + cfg_.latency;
}

void Ddr::b_transport(tlm::tlm_generic_payload& p, sc_core::sc_time& delay) {
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  const sc_core::sc_time response = serve(p, now + delay);
  delay = response - now;
}

tlm::tlm_sync_enum Ddr::nb_transport_fw(tlm::tlm_generic_payload& p, tlm::tlm_phase& phase, sc_core::sc_time& delay) {
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  if (phase == tlm::BEGIN_REQ) {
    const sc_core::sc_time response = serve(p, now + delay);
    if (!p.is_response_ok()) {
      delay = response - now;
      return tlm::TLM_COMPLETED;
    }
    if (p.has_mm()) {
      p.acquire();
    }
    peq_.notify(p, tlm::BEGIN_RESP, response - now);
    phase = tlm::END_REQ; // accepted on arrival: delay unchanged
    return tlm::TLM_UPDATED;
  }
  if (phase == tlm::END_RESP && &p == resp_current_) {
    finish_response();
    return tlm::TLM_COMPLETED;
  }
  std::ostringstream os;
  os << name() << ": unexpected phase " << phase << " on the forward path";
  SC_REPORT_ERROR(kMsgType, os.str().c_str());
  return tlm::TLM_COMPLETED;
}

void Ddr::peq_cb(tlm::tlm_generic_payload& p, const tlm::tlm_phase& phase) {
  if (phase != tlm::BEGIN_RESP) {
    return;
  }
  if (resp_current_ != nullptr) {
    resp_waiting_.push_back(&p);
    return;
  }
  send_response(p);
}

void Ddr::send_response(tlm::tlm_generic_payload& p) {
  resp_current_ = &p;
  tlm::tlm_phase phase = tlm::BEGIN_RESP;
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  const tlm::tlm_sync_enum s = socket->nb_transport_bw(p, phase, delay);
  if (s == tlm::TLM_COMPLETED || (s == tlm::TLM_UPDATED && phase == tlm::END_RESP)) {
    finish_response();
  } else if (s == tlm::TLM_UPDATED) {
    std::ostringstream os;
    os << name() << ": unexpected phase " << phase << " returned on the backward path";
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
    finish_response();
  }
  // TLM_ACCEPTED: END_RESP comes later through nb_transport_fw.
}

void Ddr::finish_response() {
  tlm::tlm_generic_payload* p = resp_current_;
  resp_current_ = nullptr;
  if (p != nullptr && p->has_mm()) {
    p->release();
  }
  if (!resp_waiting_.empty()) {
    tlm::tlm_generic_payload* next = resp_waiting_.front();
    resp_waiting_.pop_front();
    peq_.notify(*next, tlm::BEGIN_RESP, sc_core::SC_ZERO_TIME); // never call the initiator back from its own call
  }
}

bool Ddr::get_direct_mem_ptr(tlm::tlm_generic_payload& p, tlm::tlm_dmi& dmi) {
  if (p.get_address() >= cfg_.capacity_bytes) {
    dmi.set_granted_access(tlm::tlm_dmi::DMI_ACCESS_NONE);
    dmi.set_start_address(cfg_.capacity_bytes);
    dmi.set_end_address(~sc_dt::uint64{0});
    return false;
  }
  dmi.set_dmi_ptr(mem_.get());
  dmi.set_start_address(0);
  dmi.set_end_address(cfg_.capacity_bytes - 1);
  dmi.set_granted_access(tlm::tlm_dmi::DMI_ACCESS_READ_WRITE);
  dmi.set_read_latency(cfg_.latency);
  dmi.set_write_latency(cfg_.latency);
  return true;
}

unsigned Ddr::transport_dbg(tlm::tlm_generic_payload& p) {
  const std::uint64_t address = p.get_address();
  if (address >= cfg_.capacity_bytes || p.get_data_ptr() == nullptr || p.get_command() == tlm::TLM_IGNORE_COMMAND) {
    return 0;
  }
  const auto n = static_cast<unsigned>(std::min<std::uint64_t>(p.get_data_length(), cfg_.capacity_bytes - address));
  if (p.is_read()) {
    std::memcpy(p.get_data_ptr(), mem_.get() + address, n);
  } else {
    std::memcpy(mem_.get() + address, p.get_data_ptr(), n);
  }
  return n;
}

} // namespace clothsoc::model
