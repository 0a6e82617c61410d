// The initiator side of an AXI4 memory-mapped port: moves a block of bytes as
// a sequence of bursts (split by split_bursts) with the port's timing:
//   - one address phase per cycle, at most max_outstanding bursts in flight
//     (a burst issues no earlier than the completion of the burst
//     max_outstanding places before it);
//   - data beats at most one per cycle, in order: a burst completes at
//     max(its response from the target, previous completion + beats cycles);
//   issue_k = max(issue_{k-1} + 1 cycle, done_{k-max_outstanding}).
// Loosely timed (default): b_transport with annotated delays, no wait. The
// caller passes its local time offset and gets it back advanced to the
// completion of the last burst. Approximately timed: nb_transport_fw with
// BEGIN_REQ / END_REQ / BEGIN_RESP / END_RESP and real waits; the same
// completion time for the same traffic (tested).
// A response is taken at the first edge of the port's clock (a whole multiple
// of clock_period from time 0) at or after it arrives: the port is synchronous,
// so with a caller on the clock grid every completion is a whole cycle.
// Each burst is a payload with an AxiExtension (INCR, beats, beat_bytes = the
// port's width, write) and a memory manager (acquire / release as in the base
// protocol). AT: BEGIN_REQ waits for the previous END_REQ; a BEGIN_RESP on the
// backward path is answered TLM_UPDATED with END_RESP; a target that returns
// TLM_UPDATED (END_REQ or BEGIN_RESP) or TLM_COMPLETED is handled as well. A
// burst without END_REQ or a response 1 s (simulated) after its issue is an
// SC_REPORT_ERROR and the transfer returns TLM_GENERIC_ERROR_RESPONSE.
// Errors: a response other than TLM_OK_RESPONSE stops the transfer (no further
// burst issues; in AT the ones in flight are awaited) and is returned, with
// the failing burst's address; `bursts` counts the bursts issued. In AT a
// master carries one transfer at a time (a second one from another thread is
// an error); in LT transfers are independent.
#pragma once

#include "model/bus/activity.hpp"
#include "model/bus/axi.hpp"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include <cstdint>
#include <cstdlib>
#include <map>
#include <memory>
#include <vector>

namespace clothsoc::model {

enum class TimingStyle { LooselyTimed, ApproximatelyTimed };

struct AxiTransferResult {
  tlm::tlm_response_status status = tlm::TLM_OK_RESPONSE;
  std::uint64_t failed_address = 0;
  unsigned bursts = 0;
  bool ok() const { return status == tlm::TLM_OK_RESPONSE; }
};

class AxiMaster : public sc_core::sc_module {
public:
  tlm_utils::simple_initiator_socket<AxiMaster> socket;

  AxiMaster(sc_core::sc_module_name name, const AxiPortConfig& port, sc_core::sc_time clock_period,
            TimingStyle style = TimingStyle::LooselyTimed);

  // Reads bytes at address into data (or, with data == nullptr, issues timing-only
  // TLM_IGNORE_COMMAND bursts). `local` is the caller's time offset from
  // sc_time_stamp() (LT); in AT mode it should be zero on entry (a non-zero one
  // is waited out first) and the call waits, returning with local = 0 at the
  // completion time. Must be called from an SC_THREAD.
  AxiTransferResult read(std::uint64_t address, std::uint8_t* data, std::uint64_t bytes, sc_core::sc_time& local);
  AxiTransferResult write(std::uint64_t address, const std::uint8_t* data, std::uint64_t bytes,
                          sc_core::sc_time& local);

  const AxiPortConfig& port() const { return port_; }
  TimingStyle style() const { return style_; }
  std::uint64_t bytes_moved() const { return bytes_; }
  std::uint64_t bursts_issued() const { return bursts_; }
  // Loosely timed transfers of several bursts go as burst trains (AxiTrainExtension)
  // where the path takes them: the same timing, one call instead of one per
  // burst. Off: every burst is a payload of its own (for tests and for targets
  // behind components that copy payloads).
  void use_trains(bool on) { trains_ = on; }
  bool uses_trains() const { return trains_; }
  // Reports every completed burst (its address handshake and last beat) for tracing.
  void observe(ActivityObserver observer) { observer_ = std::move(observer); }

private:
  // Payloads with a memory manager, each carrying its AxiExtension for life.
  class PayloadPool : public tlm::tlm_mm_interface {
  public:
    tlm::tlm_generic_payload* allocate();
    void free(tlm::tlm_generic_payload* p) override { free_.push_back(p); }

  private:
    std::vector<std::unique_ptr<tlm::tlm_generic_payload>> all_;
    std::vector<tlm::tlm_generic_payload*> free_;
  };
  // AT: one burst of the transfer in progress.
  struct Flight {
    tlm::tlm_generic_payload* payload = nullptr;
    std::uint64_t address = 0;
    sc_core::sc_time issue, response, done;
    tlm::tlm_response_status status = tlm::TLM_INCOMPLETE_RESPONSE;
    bool answered = false;
  };

  AxiTransferResult transfer(bool write, std::uint64_t address, std::uint8_t* data, std::uint64_t bytes,
                             sc_core::sc_time& local);
  AxiTransferResult transfer_lt(bool write, std::uint64_t address, std::uint8_t* data,
                                const std::vector<AxiBurst>& bursts, sc_core::sc_time& local);
  class LtSchedule;
  // Sends bursts as one train; returns how many of them it served (the rest go one by one).
  std::size_t send_train(bool write, std::uint64_t address, std::uint8_t* data, const std::vector<AxiBurst>& bursts,
                         AxiTrainTiming& timing);
  std::uint8_t* ignore_train_data(std::uint64_t bytes);
  AxiTransferResult transfer_at(bool write, std::uint64_t address, std::uint8_t* data,
                                const std::vector<AxiBurst>& bursts);
  void prepare(tlm::tlm_generic_payload& p, bool write, std::uint8_t* data, std::uint64_t offset,
               const AxiBurst& b) const;
  sc_core::sc_time next_edge(const sc_core::sc_time& t) const;
  sc_core::sc_time beats_time(unsigned beats) const;
  void answer(std::size_t k, const sc_core::sc_time& at);
  // Waits until flight k is answered (or, with request = true, until the open
  // request has ended), at most until 1 s after its issue; false on timeout.
  bool await(std::size_t k, bool request);
  tlm::tlm_sync_enum nb_transport_bw(tlm::tlm_generic_payload& p, tlm::tlm_phase& phase, sc_core::sc_time& delay);

  AxiPortConfig port_;
  sc_core::sc_time cycle_;
  TimingStyle style_;
  // The data pointer of a timing-only burst (TLM_IGNORE_COMMAND): a valid,
  // zeroed buffer as long as the longest burst, so a component that reads or
  // copies the payload's data (a protocol checker, a monitor) never follows a
  // null pointer. Targets do not write an IGNORE payload's data; should one, it
  // writes here and nowhere that matters.
  mutable std::vector<std::uint8_t> ignore_data_;
  // The same for a timing-only train, as long as the longest transfer (calloc'd).
  struct Free {
    void operator()(std::uint8_t* q) const { std::free(q); }
  };
  std::unique_ptr<std::uint8_t, Free> ignore_train_;
  std::uint64_t ignore_train_bytes_ = 0;
  bool trains_ = true;
  // LT: the burst lists of the last few blocks moved, and the current
  // transfer's completion times, kept between transfers (nothing in an LT
  // transfer waits, so one is over before the next starts).
  struct SplitCache {
    std::uint64_t address, bytes;
    std::vector<AxiBurst> bursts;
  };
  static constexpr std::size_t kSplitCache = 4;
  std::vector<SplitCache> lt_split_;
  const std::vector<AxiBurst>& lt_bursts(std::uint64_t address, std::uint64_t bytes);
  std::vector<sc_dt::uint64> lt_done_;
  // Trains a target named (AxiTrainExtension::token): what each came to.
  struct Replayed {
    std::uint64_t token;
    std::size_t bursts;
    std::uint64_t bytes;
    sc_dt::uint64 end; // absolute, raw
  };
  static constexpr std::size_t kReplayed = 16;
  std::vector<Replayed> replayed_;
  std::uint64_t shape_ = 0xcbf29ce484222325ull;
  AxiTrainExtension train_;
  std::uint64_t bytes_ = 0, bursts_ = 0;
  ActivityObserver observer_;
  void report(Activity::Kind kind, bool write, const AxiBurst& b, const sc_core::sc_time& issue,
              const sc_core::sc_time& done) const;
  PayloadPool pool_;
  std::vector<Flight> flights_;
  std::map<const tlm::tlm_generic_payload*, std::size_t> flight_of_;
  sc_core::sc_event answered_;
  bool request_open_ = false;        // AT: BEGIN_REQ sent, END_REQ not yet seen...
  std::size_t request_flight_ = 0;   // ...for this flight
  sc_core::sc_time request_free_at_; // AT: when the last END_REQ takes effect
};

} // namespace clothsoc::model
