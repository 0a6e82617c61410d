// Off-chip DDR memory: capacity, channels, bandwidth and latency, with counters.
// Timing of one burst that reaches channel c at time t (LT: t = now + the
// annotated delay; AT: the time of BEGIN_REQ):
//   begin = the first time >= t at which channel c is free for bytes / channel_bandwidth
//   (its busy intervals are kept; for arrivals in time order this is max(t, the
//   end of its last burst));  end = begin + bytes / channel_bandwidth
//   response at end + latency
// Channels interleave on `interleave_bytes` boundaries. LT (b_transport) and AT
// (nb_transport_fw, BEGIN_REQ -> BEGIN_RESP) give the same times for the same
// traffic. TLM_IGNORE_COMMAND payloads (with an AxiExtension saying the
// direction) cost the same time as the access they stand for and move no data:
// a DMI user issues them to keep its timing exact (they count in bytes_read /
// bytes_written and transactions like the access they stand for; an IGNORE
// payload without the extension costs nothing). DMI is granted for the whole
// array, read and write, with read and write latency `latency`. An access
// outside the capacity answers TLM_ADDRESS_ERROR_RESPONSE; a streaming width
// other than the data length TLM_BURST_ERROR_RESPONSE. Byte enables are honoured.
// AT: BEGIN_REQ is accepted at once (TLM_UPDATED, END_REQ, delay unchanged);
// BEGIN_RESP follows on the backward path at the response time, one response at
// a time (the next waits for END_RESP); an error answers TLM_COMPLETED at once.
#pragma once

#include "model/bus/activity.hpp"

#include <systemc>
#include <tlm>
#include <tlm_utils/peq_with_cb_and_phase.h>
#include <tlm_utils/simple_target_socket.h>

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <vector>

namespace clothsoc::model {

struct DdrConfig {
  std::uint64_t capacity_bytes = 1ull << 30; // 1 GiB; calloc-backed, so untouched pages cost nothing
  unsigned channels = 4;                     // the U200's 4 DDR4-2400 channels
  double channel_gbytes_per_s = 19.25;       // each
  sc_core::sc_time latency = sc_core::sc_time(100, sc_core::SC_NS);
  std::uint64_t interleave_bytes = 4096;
};

class Ddr : public sc_core::sc_module {
public:
  tlm_utils::simple_target_socket<Ddr> socket;

  Ddr(sc_core::sc_module_name name, const DdrConfig& cfg = {});

  const DdrConfig& config() const { return cfg_; }
  std::uint64_t bytes_read() const { return bytes_read_; }
  std::uint64_t bytes_written() const { return bytes_written_; }
  std::uint64_t transactions() const { return transactions_; }
  // Direct access for the testbench's checks (not a bus path).
  std::uint8_t* data() { return mem_.get(); }
  // Reports every piece of an access a channel serves (for tracing).
  void observe(ActivityObserver observer) { observer_ = std::move(observer); }

private:
  void b_transport(tlm::tlm_generic_payload& p, sc_core::sc_time& delay);
  tlm::tlm_sync_enum nb_transport_fw(tlm::tlm_generic_payload& p, tlm::tlm_phase& phase, sc_core::sc_time& delay);
  bool get_direct_mem_ptr(tlm::tlm_generic_payload& p, tlm::tlm_dmi& dmi);
  unsigned transport_dbg(tlm::tlm_generic_payload& p);
  void peq_cb(tlm::tlm_generic_payload& p, const tlm::tlm_phase& phase);
  // Executes the access (data and counters) for a burst that arrives at absolute
  // time `arrival` and returns the absolute time of its response.
  sc_core::sc_time serve(tlm::tlm_generic_payload& p, const sc_core::sc_time& arrival);
  void send_response(tlm::tlm_generic_payload& p);
  void finish_response();

  DdrConfig cfg_;
  std::unique_ptr<std::uint8_t, void (*)(void*)> mem_; // calloc: pages are mapped on first touch
  sc_core::sc_time reserve(std::size_t channel, const sc_core::sc_time& arrival, const sc_core::sc_time& busy);
  std::vector<std::map<sc_core::sc_time, sc_core::sc_time>> channel_busy_; // start -> end, merged
  tlm_utils::peq_with_cb_and_phase<Ddr> peq_;
  tlm::tlm_generic_payload* resp_current_ = nullptr;   // AT: BEGIN_RESP sent, END_RESP awaited
  std::deque<tlm::tlm_generic_payload*> resp_waiting_; // AT: due, waiting for resp_current_ to end
  std::uint64_t bytes_read_ = 0, bytes_written_ = 0, transactions_ = 0;
  ActivityObserver observer_;
};

} // namespace clothsoc::model
