// The SoC's interconnect: initiators (the host, the accelerator's m_axi port)
// reach targets (DDR, the accelerator's control registers) through an address
// map. An address no range claims answers TLM_ADDRESS_ERROR_RESPONSE; an access
// that straddles the end of a range too. Addresses are translated to
// target-local offsets (and back for DMI). b_transport, nb_transport (fw and bw),
// DMI and debug transport pass through; DMI invalidations are forwarded to every
// initiator (translated back to the initiator's view). Bursts are checked
// (check_burst) on the way through by b_transport and BEGIN_REQ (a payload
// without an AxiExtension as one beat): a bad one answers
// TLM_BURST_ERROR_RESPONSE without reaching the target. In AT an error answers
// TLM_COMPLETED at BEGIN_REQ. Debug transport is not burst-checked; one that
// runs past the end of its range is cut at the end.
#pragma once

#include "model/bus/axi.hpp"

#include <systemc>
#include <tlm>
#include <tlm_utils/multi_passthrough_initiator_socket.h>
#include <tlm_utils/multi_passthrough_target_socket.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace clothsoc::model {

struct AddressRange {
  std::string name;
  std::uint64_t base;
  std::uint64_t size;
  bool accepts_trains = false; // the target serves burst trains (AxiTrainExtension)
};

class Interconnect : public sc_core::sc_module {
public:
  tlm_utils::multi_passthrough_target_socket<Interconnect> target;       // bind initiators here
  tlm_utils::multi_passthrough_initiator_socket<Interconnect> initiator; // bind targets here, in map order

  explicit Interconnect(sc_core::sc_module_name name);

  // Target i of `initiator` (in binding order) serves this range. Overlapping
  // ranges are a modelling error (SC_REPORT_ERROR). Call before simulation.
  void map(unsigned target_index, const AddressRange& range);
  const std::vector<AddressRange>& ranges() const { return ranges_; }
  std::uint64_t decode_errors() const { return decode_errors_; }
  std::uint64_t burst_errors() const { return burst_errors_; }

private:
  struct Route {
    unsigned target;
    AddressRange range;
  };
  const Route* decode(std::uint64_t address, std::uint64_t length) const;
  void b_transport(int id, tlm::tlm_generic_payload& p, sc_core::sc_time& delay);
  tlm::tlm_sync_enum nb_transport_fw(int id, tlm::tlm_generic_payload& p, tlm::tlm_phase& phase,
                                     sc_core::sc_time& delay);
  tlm::tlm_sync_enum nb_transport_bw(int id, tlm::tlm_generic_payload& p, tlm::tlm_phase& phase,
                                     sc_core::sc_time& delay);
  bool get_direct_mem_ptr(int id, tlm::tlm_generic_payload& p, tlm::tlm_dmi& dmi);
  unsigned transport_dbg(int id, tlm::tlm_generic_payload& p);
  void invalidate_direct_mem_ptr(int id, sc_dt::uint64 start, sc_dt::uint64 end);

  std::vector<AddressRange> ranges_;
  std::vector<Route> routes_;
  // AT: a transaction between BEGIN_REQ and its end. Its address is target-local
  // from BEGIN_REQ until the response starts back to the initiator.
  struct Pending {
    int initiator;
    unsigned target;
    std::uint64_t address; // the initiator's
    std::uint64_t local;   // the target's
  };
  void end_of_elaboration() override;

  std::map<const tlm::tlm_generic_payload*, Pending> pending_;
  std::uint64_t decode_errors_ = 0, burst_errors_ = 0;
};

} // namespace clothsoc::model
