#include "model/bus/interconnect.hpp"

#include <algorithm>
#include <sstream>

namespace clothsoc::model {

namespace {

constexpr const char* kMsgType = "/clothsoc/model/interconnect";

std::uint64_t last_address(const AddressRange& r) {
  return r.base + (r.size - 1);
}

} // namespace

Interconnect::Interconnect(sc_core::sc_module_name name)
    : sc_core::sc_module(name), target("target"), initiator("initiator") {
  target.register_b_transport(this, &Interconnect::b_transport);
  target.register_nb_transport_fw(this, &Interconnect::nb_transport_fw);
  target.register_get_direct_mem_ptr(this, &Interconnect::get_direct_mem_ptr);
  target.register_transport_dbg(this, &Interconnect::transport_dbg);
  initiator.register_nb_transport_bw(this, &Interconnect::nb_transport_bw);
  initiator.register_invalidate_direct_mem_ptr(this, &Interconnect::invalidate_direct_mem_ptr);
}

void Interconnect::map(unsigned target_index, const AddressRange& range) {
  std::ostringstream os;
  if (sc_core::sc_start_of_simulation_invoked()) {
    os << name() << ": range '" << range.name << "' mapped after elaboration";
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
    return;
  }
  if (range.size == 0 || range.base + (range.size - 1) < range.base) {
    os << name() << ": range '" << range.name << "' is empty or wraps around the address space";
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
    return;
  }
  for (const AddressRange& r : ranges_) {
    if (range.base <= last_address(r) && r.base <= last_address(range)) {
      os << name() << ": range '" << range.name << "' [0x" << std::hex << range.base << ", 0x" << last_address(range)
         << "] overlaps '" << r.name << "' [0x" << r.base << ", 0x" << last_address(r) << "]";
      SC_REPORT_ERROR(kMsgType, os.str().c_str());
      return;
    }
  }
  ranges_.push_back(range);
  routes_.push_back(Route{target_index, range});
}

void Interconnect::end_of_elaboration() {
  for (const Route& r : routes_) {
    if (r.target >= initiator.size()) {
      std::ostringstream os;
      os << name() << ": range '" << r.range.name << "' maps to target " << r.target << " but only " << initiator.size()
         << " are bound";
      SC_REPORT_ERROR(kMsgType, os.str().c_str());
    }
  }
}

const Interconnect::Route* Interconnect::decode(std::uint64_t address, std::uint64_t length) const {
  for (const Route& r : routes_) {
    if (address >= r.range.base && address - r.range.base < r.range.size) {
      const std::uint64_t room = r.range.size - (address - r.range.base);
      return length <= room ? &r : nullptr;
    }
  }
  return nullptr;
}

void Interconnect::b_transport(int /*id*/, tlm::tlm_generic_payload& p, sc_core::sc_time& delay) {
  const std::uint64_t address = p.get_address();
  const Route* r = decode(address, p.get_data_length());
  if (AxiTrainExtension* train = p.get_extension<AxiTrainExtension>(); train != nullptr && train->count > 0) {
    // A train goes through whole to a target that knows trains, or not at all:
    // declined, having counted nothing, its bursts come again one by one and
    // meet the decoder and the burst check as they would have without it.
    train->served = 0;
    if (r == nullptr || !r->range.accepts_trains || check_burst(p, nullptr) != tlm::TLM_OK_RESPONSE) {
      p.set_response_status(tlm::TLM_GENERIC_ERROR_RESPONSE);
      return;
    }
    p.set_address(address - r->range.base);
    initiator[static_cast<int>(r->target)]->b_transport(p, delay);
    p.set_address(address);
    return;
  }
  if (r == nullptr) {
    ++decode_errors_;
    p.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return;
  }
  std::string why;
  if (check_burst(p, &why) != tlm::TLM_OK_RESPONSE) {
    ++burst_errors_;
    SC_REPORT_INFO_VERB(kMsgType, why.c_str(), sc_core::SC_DEBUG);
    p.set_response_status(tlm::TLM_BURST_ERROR_RESPONSE);
    return;
  }
  p.set_address(address - r->range.base);
  initiator[static_cast<int>(r->target)]->b_transport(p, delay);
  p.set_address(address);
}

tlm::tlm_sync_enum Interconnect::nb_transport_fw(int id, tlm::tlm_generic_payload& p, tlm::tlm_phase& phase,
                                                 sc_core::sc_time& delay) {
  if (phase == tlm::BEGIN_REQ) {
    if (AxiTrainExtension* train = p.get_extension<AxiTrainExtension>(); train != nullptr && train->count > 0) {
      train->served = 0; // trains are loosely timed only: declined, nothing done
      p.set_response_status(tlm::TLM_GENERIC_ERROR_RESPONSE);
      return tlm::TLM_COMPLETED;
    }
    const std::uint64_t address = p.get_address();
    const Route* r = decode(address, p.get_data_length());
    if (r == nullptr) {
      ++decode_errors_;
      p.set_response_status(tlm::TLM_ADDRESS_ERROR_RESPONSE);
      return tlm::TLM_COMPLETED;
    }
    std::string why;
    if (check_burst(p, &why) != tlm::TLM_OK_RESPONSE) {
      ++burst_errors_;
      SC_REPORT_INFO_VERB(kMsgType, why.c_str(), sc_core::SC_DEBUG);
      p.set_response_status(tlm::TLM_BURST_ERROR_RESPONSE);
      return tlm::TLM_COMPLETED;
    }
    const Pending pd{id, r->target, address, address - r->range.base};
    pending_[&p] = pd;
    p.set_address(pd.local);
    const tlm::tlm_sync_enum s = initiator[static_cast<int>(pd.target)]->nb_transport_fw(p, phase, delay);
    if (s == tlm::TLM_COMPLETED || phase == tlm::BEGIN_RESP) {
      p.set_address(pd.address); // the response is on its way back
    }
    if (s == tlm::TLM_COMPLETED) {
      pending_.erase(&p);
    }
    return s;
  }
  const auto it = pending_.find(&p);
  if (it == pending_.end()) {
    std::ostringstream os;
    os << name() << ": phase " << phase << " for a transaction that is not in flight";
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
    return tlm::TLM_COMPLETED;
  }
  const Pending pd = it->second;
  const bool ends = phase == tlm::END_RESP;
  p.set_address(pd.local);
  const tlm::tlm_sync_enum s = initiator[static_cast<int>(pd.target)]->nb_transport_fw(p, phase, delay);
  p.set_address(pd.address);
  if (ends || s == tlm::TLM_COMPLETED) {
    pending_.erase(&p);
  }
  return s;
}

tlm::tlm_sync_enum Interconnect::nb_transport_bw(int /*id*/, tlm::tlm_generic_payload& p, tlm::tlm_phase& phase,
                                                 sc_core::sc_time& delay) {
  const auto it = pending_.find(&p);
  if (it == pending_.end()) {
    std::ostringstream os;
    os << name() << ": backward phase " << phase << " for a transaction that is not in flight";
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
    return tlm::TLM_COMPLETED;
  }
  const Pending pd = it->second;
  if (phase == tlm::BEGIN_RESP) {
    p.set_address(pd.address);
  }
  const tlm::tlm_sync_enum s = target[pd.initiator]->nb_transport_bw(p, phase, delay);
  if (s == tlm::TLM_COMPLETED || phase == tlm::END_RESP) {
    p.set_address(pd.address);
    pending_.erase(&p);
  }
  return s;
}

bool Interconnect::get_direct_mem_ptr(int /*id*/, tlm::tlm_generic_payload& p, tlm::tlm_dmi& dmi) {
  const std::uint64_t address = p.get_address();
  const Route* r = decode(address, 0);
  if (r == nullptr) {
    // No DMI in the hole around the address: from the end of the range below it
    // to the start of the range above it.
    std::uint64_t lo = 0;
    std::uint64_t hi = ~std::uint64_t{0};
    for (const AddressRange& range : ranges_) {
      if (last_address(range) < address) {
        lo = std::max(lo, last_address(range) + 1);
      } else if (range.base > address) {
        hi = std::min(hi, range.base - 1);
      }
    }
    dmi.set_granted_access(tlm::tlm_dmi::DMI_ACCESS_NONE);
    dmi.set_start_address(lo);
    dmi.set_end_address(hi);
    return false;
  }
  const std::uint64_t base = r->range.base;
  const std::uint64_t last_local = r->range.size - 1;
  p.set_address(address - base);
  const bool granted = initiator[static_cast<int>(r->target)]->get_direct_mem_ptr(p, dmi);
  p.set_address(address);
  const std::uint64_t start = dmi.get_start_address();
  if (start > last_local) {
    dmi.set_granted_access(tlm::tlm_dmi::DMI_ACCESS_NONE);
    dmi.set_start_address(address);
    dmi.set_end_address(address);
    return false;
  }
  // The pointer stays valid for the (target-local) start address, so only the
  // end needs clamping to what this range exposes.
  dmi.set_start_address(base + start);
  dmi.set_end_address(base + std::min<std::uint64_t>(dmi.get_end_address(), last_local));
  return granted;
}

unsigned Interconnect::transport_dbg(int /*id*/, tlm::tlm_generic_payload& p) {
  const std::uint64_t address = p.get_address();
  const unsigned length = p.get_data_length();
  const Route* r = decode(address, 0);
  if (r == nullptr) {
    return 0;
  }
  const std::uint64_t offset = address - r->range.base;
  p.set_address(offset);
  p.set_data_length(static_cast<unsigned>(std::min<std::uint64_t>(length, r->range.size - offset)));
  const unsigned n = initiator[static_cast<int>(r->target)]->transport_dbg(p);
  p.set_address(address);
  p.set_data_length(length);
  return n;
}

void Interconnect::invalidate_direct_mem_ptr(int id, sc_dt::uint64 start, sc_dt::uint64 end) {
  for (const Route& r : routes_) {
    if (static_cast<int>(r.target) != id || start > r.range.size - 1 || end < start) {
      continue;
    }
    const std::uint64_t first = r.range.base + start;
    const std::uint64_t last = r.range.base + std::min<std::uint64_t>(end, r.range.size - 1);
    for (unsigned i = 0; i < target.size(); ++i) {
      target[static_cast<int>(i)]->invalidate_direct_mem_ptr(first, last);
    }
  }
}

} // namespace clothsoc::model
