#include "model/bus/protocol_checker.hpp"

#include "model/bus/axi.hpp"

#include <sstream>

namespace clothsoc::model {

namespace {

constexpr const char* kMsgType = "/clothsoc/model/protocol_checker";

const char* command_name(tlm::tlm_command c) {
  switch (c) {
  case tlm::TLM_READ_COMMAND:
    return "READ";
  case tlm::TLM_WRITE_COMMAND:
    return "WRITE";
  case tlm::TLM_IGNORE_COMMAND:
    return "IGNORE";
  }
  return "?";
}

} // namespace

ProtocolChecker::ProtocolChecker(sc_core::sc_module_name name, bool axi, Mode mode)
    : sc_core::sc_module(name), target("target"), initiator("initiator"), axi_(axi), mode_(mode) {
  target.bind(*this);
  initiator.bind(*this);
}

ProtocolChecker::Attributes ProtocolChecker::attributes_of(const tlm::tlm_generic_payload& p) {
  return {p.get_command(),         p.get_data_ptr(),        p.get_data_length(),
          p.get_streaming_width(), p.get_byte_enable_ptr(), p.get_byte_enable_length()};
}

void ProtocolChecker::violation(const char* rule, const std::string& what, const tlm::tlm_generic_payload& p) {
  std::ostringstream os;
  os << what << " (" << command_name(p.get_command()) << " 0x" << std::hex << p.get_address() << std::dec << ", "
     << p.get_data_length() << " bytes)";
  violations_.push_back({rule, os.str()});
  if (mode_ == Mode::Report) {
    const std::string msg = std::string(name()) + ": " + rule + ": " + os.str();
    SC_REPORT_ERROR(kMsgType, msg.c_str());
  }
}

void ProtocolChecker::check_request(const tlm::tlm_generic_payload& p) {
  if (p.get_response_status() != tlm::TLM_INCOMPLETE_RESPONSE) {
    violation("gp.status-on-entry", "the response status is not TLM_INCOMPLETE_RESPONSE when passed", p);
  }
  if (p.get_data_ptr() == nullptr && p.get_data_length() != 0) {
    violation("gp.data-pointer", "a null data pointer", p);
  }
  if (p.get_data_length() == 0 && p.get_command() != tlm::TLM_IGNORE_COMMAND) {
    violation("gp.data-length", "a data length of 0", p);
  }
  if (p.get_streaming_width() == 0) {
    violation("gp.streaming-width", "a streaming width of 0", p);
  }
  if (p.get_byte_enable_ptr() != nullptr && p.get_byte_enable_length() == 0) {
    violation("gp.byte-enable-length", "byte enables with a byte-enable length of 0", p);
  }
  std::string why;
  if (axi_ && p.get_data_length() != 0 && check_burst(p, &why) != tlm::TLM_OK_RESPONSE) {
    violation("axi.burst", why, p);
  }
}

void ProtocolChecker::check_unchanged(const Attributes& before, const tlm::tlm_generic_payload& p, const char* when) {
  const Attributes now = attributes_of(p);
  const char* field = now.command != before.command                         ? "command"
                      : now.data != before.data                             ? "data pointer"
                      : now.length != before.length                         ? "data length"
                      : now.streaming_width != before.streaming_width       ? "streaming width"
                      : now.byte_enable != before.byte_enable               ? "byte-enable pointer"
                      : now.byte_enable_length != before.byte_enable_length ? "byte-enable length"
                                                                            : nullptr;
  if (field != nullptr) {
    violation("gp.attribute-modified", std::string("the ") + field + " changed " + when, p);
  }
}

void ProtocolChecker::b_transport(tlm::tlm_generic_payload& p, sc_core::sc_time& delay) {
  ++transactions_;
  if (in_flight_.count(&p) != 0) {
    violation("bp.mixed-interfaces", "b_transport with a transaction in flight on nb_transport", p);
  }
  check_request(p);
  const Attributes before = attributes_of(p);
  initiator->b_transport(p, delay);
  check_unchanged(before, p, "during b_transport");
  if (p.get_response_status() == tlm::TLM_INCOMPLETE_RESPONSE) {
    violation("gp.status-on-return", "b_transport returned with TLM_INCOMPLETE_RESPONSE", p);
  }
}

void ProtocolChecker::begin_response(tlm::tlm_generic_payload& p, InFlight& f) {
  if (f.state == State::Request && open_request_ == &p) {
    open_request_ = nullptr; // BEGIN_RESP ends the request too
  }
  if (open_response_ != nullptr && open_response_ != &p) {
    violation("bp.response-exclusion", "BEGIN_RESP while another response has not ended", p);
  }
  if (p.get_response_status() == tlm::TLM_INCOMPLETE_RESPONSE) {
    violation("gp.status-on-return", "BEGIN_RESP with TLM_INCOMPLETE_RESPONSE", p);
  }
  f.state = State::Response;
  open_response_ = &p;
}

void ProtocolChecker::end_response(tlm::tlm_generic_payload& p) {
  if (open_response_ == &p) {
    open_response_ = nullptr;
  }
  if (open_request_ == &p) {
    open_request_ = nullptr;
  }
  in_flight_.erase(&p);
}

tlm::tlm_sync_enum ProtocolChecker::nb_transport_fw(tlm::tlm_generic_payload& p, tlm::tlm_phase& phase,
                                                    sc_core::sc_time& delay) {
  auto it = in_flight_.find(&p);
  if (phase == tlm::BEGIN_REQ) {
    ++transactions_;
    if (it != in_flight_.end()) {
      violation("bp.phase-sequence", "BEGIN_REQ for a transaction already in flight", p);
    }
    if (open_request_ != nullptr && open_request_ != &p) {
      violation("bp.request-exclusion", "BEGIN_REQ while another request has not ended", p);
    }
    check_request(p);
    it = in_flight_.insert_or_assign(&p, InFlight{State::Request, attributes_of(p)}).first;
    open_request_ = &p;
  } else if (phase == tlm::END_RESP) {
    if (it == in_flight_.end() || it->second.state != State::Response) {
      violation("bp.phase-sequence", "END_RESP without BEGIN_RESP", p);
    }
  } else {
    violation("bp.phase-sequence", std::string(phase.get_name()) + " on the forward path", p);
  }
  const bool end_resp = phase == tlm::END_RESP;
  const tlm::tlm_sync_enum r = initiator->nb_transport_fw(p, phase, delay);
  it = in_flight_.find(&p);
  if (it != in_flight_.end()) {
    check_unchanged(it->second.attributes, p, "during nb_transport_fw");
  }
  if (end_resp) {
    if (r == tlm::TLM_UPDATED) {
      violation("bp.phase-sequence", "TLM_UPDATED in answer to END_RESP", p);
    }
    end_response(p);
    return r;
  }
  if (it == in_flight_.end()) {
    return r; // the transaction ended in a nested call on the backward path
  }
  if (r == tlm::TLM_UPDATED) {
    if (phase == tlm::END_REQ && it->second.state == State::Request) {
      it->second.state = State::RequestEnded;
      if (open_request_ == &p) {
        open_request_ = nullptr;
      }
    } else if (phase == tlm::BEGIN_RESP && it->second.state != State::Response) {
      begin_response(p, it->second);
    } else {
      violation("bp.phase-sequence", std::string("TLM_UPDATED with ") + phase.get_name() + " after BEGIN_REQ", p);
    }
  } else if (r == tlm::TLM_COMPLETED) {
    if (p.get_response_status() == tlm::TLM_INCOMPLETE_RESPONSE) {
      violation("gp.status-on-return", "TLM_COMPLETED with TLM_INCOMPLETE_RESPONSE", p);
    }
    end_response(p);
  }
  return r;
}

tlm::tlm_sync_enum ProtocolChecker::nb_transport_bw(tlm::tlm_generic_payload& p, tlm::tlm_phase& phase,
                                                    sc_core::sc_time& delay) {
  auto it = in_flight_.find(&p);
  if (it == in_flight_.end()) {
    violation("bp.phase-sequence", std::string(phase.get_name()) + " on the backward path for no request", p);
    return target->nb_transport_bw(p, phase, delay);
  }
  check_unchanged(it->second.attributes, p, "before nb_transport_bw");
  const bool begin_resp = phase == tlm::BEGIN_RESP;
  if (phase == tlm::END_REQ) {
    if (it->second.state != State::Request) {
      violation("bp.phase-sequence", "END_REQ twice or after BEGIN_RESP", p);
    }
    it->second.state = State::RequestEnded;
    if (open_request_ == &p) {
      open_request_ = nullptr;
    }
  } else if (begin_resp) {
    if (it->second.state == State::Response) {
      violation("bp.phase-sequence", "BEGIN_RESP twice", p);
    }
    begin_response(p, it->second);
  } else {
    violation("bp.phase-sequence", std::string(phase.get_name()) + " on the backward path", p);
  }
  const tlm::tlm_sync_enum r = target->nb_transport_bw(p, phase, delay);
  if (begin_resp && (r == tlm::TLM_COMPLETED || (r == tlm::TLM_UPDATED && phase == tlm::END_RESP))) {
    end_response(p);
  } else if (r == tlm::TLM_UPDATED && !(begin_resp && phase == tlm::END_RESP)) {
    violation("bp.phase-sequence", std::string("TLM_UPDATED with ") + phase.get_name() + " on the backward path", p);
  } else if (!begin_resp && r == tlm::TLM_COMPLETED) {
    end_response(p); // the initiator ends the transaction early (allowed after END_REQ)
  }
  return r;
}

bool ProtocolChecker::get_direct_mem_ptr(tlm::tlm_generic_payload& p, tlm::tlm_dmi& dmi) {
  ++dmi_requests_;
  const sc_dt::uint64 address = p.get_address();
  const tlm::tlm_command command = p.get_command();
  const bool granted = initiator->get_direct_mem_ptr(p, dmi);
  if (granted) {
    if (dmi.get_dmi_ptr() == nullptr || dmi.get_start_address() > dmi.get_end_address() ||
        address < dmi.get_start_address() || address > dmi.get_end_address()) {
      violation("dmi.range", "DMI granted for a region that does not hold the requested address", p);
    }
    if ((command == tlm::TLM_READ_COMMAND && !dmi.is_read_allowed()) ||
        (command == tlm::TLM_WRITE_COMMAND && !dmi.is_write_allowed())) {
      violation("dmi.access", "DMI granted without the access requested", p);
    }
  }
  return granted;
}

unsigned ProtocolChecker::transport_dbg(tlm::tlm_generic_payload& p) {
  if (p.get_data_ptr() == nullptr && p.get_data_length() != 0) {
    violation("gp.data-pointer", "a null data pointer (transport_dbg)", p);
  }
  return initiator->transport_dbg(p);
}

void ProtocolChecker::invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end) {
  target->invalidate_direct_mem_ptr(start, end);
}

} // namespace clothsoc::model
