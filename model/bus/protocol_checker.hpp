// A protocol checker for one TLM-2.0 connection: put it between an initiator
// and a target (target socket towards the initiator, initiator socket towards
// the target); it passes every call through unchanged and checks, on the way,
// the rules of the base protocol (IEEE 1666-2011 clauses 14-16) and of AXI4
// bursts that this project's components rely on. Each rule has an id:
//
//   gp.status-on-entry     the initiator passes a transaction whose response status
//                          is not TLM_INCOMPLETE_RESPONSE (b_transport, BEGIN_REQ)
//   gp.status-on-return    the response status is still TLM_INCOMPLETE_RESPONSE when
//                          b_transport returns, at BEGIN_RESP or at TLM_COMPLETED
//   gp.data-pointer        a null data pointer with a non-zero data length
//   gp.data-length         a READ or WRITE of zero bytes
//   gp.streaming-width     a streaming width of zero
//   gp.byte-enable-length  a byte-enable pointer with a byte-enable length of zero
//   gp.attribute-modified  the command, data pointer, data length, streaming width
//                          or byte enables changed between the initiator's call and
//                          its return (or a later phase); the address may change
//                          (interconnects translate it)
//   dmi.range              DMI granted with a null pointer, an empty region, or a
//                          region that does not contain the requested address
//   dmi.access             DMI granted without the access the request asked for
//   bp.phase-sequence      a phase out of order for its transaction, on the wrong
//                          path, or returned with TLM_UPDATED where it cannot be
//   bp.request-exclusion   BEGIN_REQ while another request on this connection has
//                          not ended (END_REQ or BEGIN_RESP)
//   bp.response-exclusion  BEGIN_RESP while another response on this connection has
//                          not ended (END_RESP or TLM_COMPLETED)
//   bp.mixed-interfaces    b_transport with a transaction in flight on nb_transport
//   axi.burst              an illegal AXI4 burst (check_burst: INCR only, 1..256 beats,
//                          beat size, length against the beats, no 4 KB crossing, no
//                          byte enables, streaming width = length, direction)
//
// A violation is recorded (violations()); in Mode::Report it is also reported with
// SC_REPORT_ERROR. The checker costs a few comparisons per call and a map entry
// per transaction in flight on nb_transport.
#pragma once

#include <systemc>
#include <tlm>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace clothsoc::model {

struct ProtocolViolation {
  std::string rule;   // the id above
  std::string detail; // what was seen, with the transaction's command and address
};

class ProtocolChecker : public sc_core::sc_module,
                        public tlm::tlm_fw_transport_if<>,
                        public tlm::tlm_bw_transport_if<> {
public:
  enum class Mode { Report, Record };

  tlm::tlm_target_socket<> target;       // bind the initiator's socket here
  tlm::tlm_initiator_socket<> initiator; // bind this to the target's socket

  // axi: the connection carries AXI4 bursts or AXI4-Lite words (the axi.burst rule).
  ProtocolChecker(sc_core::sc_module_name name, bool axi = true, Mode mode = Mode::Report);

  const std::vector<ProtocolViolation>& violations() const { return violations_; }
  std::uint64_t transactions() const { return transactions_; } // b_transport calls and BEGIN_REQs
  std::uint64_t dmi_requests() const { return dmi_requests_; }

  // tlm_fw_transport_if (from the initiator)
  void b_transport(tlm::tlm_generic_payload& p, sc_core::sc_time& delay) override;
  tlm::tlm_sync_enum nb_transport_fw(tlm::tlm_generic_payload& p, tlm::tlm_phase& phase,
                                     sc_core::sc_time& delay) override;
  bool get_direct_mem_ptr(tlm::tlm_generic_payload& p, tlm::tlm_dmi& dmi) override;
  unsigned transport_dbg(tlm::tlm_generic_payload& p) override;
  // tlm_bw_transport_if (from the target)
  tlm::tlm_sync_enum nb_transport_bw(tlm::tlm_generic_payload& p, tlm::tlm_phase& phase,
                                     sc_core::sc_time& delay) override;
  void invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end) override;

private:
  // The attributes no one but the initiator may change while it owns the call.
  struct Attributes {
    tlm::tlm_command command;
    unsigned char* data;
    unsigned length;
    unsigned streaming_width;
    unsigned char* byte_enable;
    unsigned byte_enable_length;
  };
  static Attributes attributes_of(const tlm::tlm_generic_payload& p);
  enum class State { Request, RequestEnded, Response };
  struct InFlight {
    State state;
    Attributes attributes;
  };

  void violation(const char* rule, const std::string& what, const tlm::tlm_generic_payload& p);
  void check_request(const tlm::tlm_generic_payload& p);
  void check_unchanged(const Attributes& before, const tlm::tlm_generic_payload& p, const char* when);
  void begin_response(tlm::tlm_generic_payload& p, InFlight& f);
  void end_response(tlm::tlm_generic_payload& p);

  bool axi_;
  Mode mode_;
  std::vector<ProtocolViolation> violations_;
  std::uint64_t transactions_ = 0, dmi_requests_ = 0;
  std::map<const tlm::tlm_generic_payload*, InFlight> in_flight_;
  const tlm::tlm_generic_payload* open_request_ = nullptr;
  const tlm::tlm_generic_payload* open_response_ = nullptr;
};

} // namespace clothsoc::model
