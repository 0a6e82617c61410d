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
#include "model/bus/axi.hpp"
#include "model/mem/busy_intervals.hpp"

#include <systemc>
#include <tlm>
#include <tlm_utils/peq_with_cb_and_phase.h>
#include <tlm_utils/simple_target_socket.h>

#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

namespace clothsoc::model {

struct DdrConfig {
  std::uint64_t capacity_bytes = 1ull << 30; // 1 GiB; calloc-backed, so untouched pages cost nothing
  unsigned channels = 4;                     // the U200's 4 DDR4-2400 channels
  double channel_gbytes_per_s = 19.25;       // each
  sc_core::sc_time latency = sc_core::sc_time(100, sc_core::SC_NS);
  std::uint64_t interleave_bytes = 4096;
  // Answer a repeated epoch of burst trains from the first one's answers
  // (shifted; the same to the picosecond). Off: every train burst by burst.
  bool replay = true;
};

class Ddr : public sc_core::sc_module {
public:
  tlm_utils::simple_target_socket<Ddr> socket;

  Ddr(sc_core::sc_module_name name, const DdrConfig& cfg = {});

  const DdrConfig& config() const { return cfg_; }
  std::uint64_t bytes_read() const { return bytes_read_; }
  std::uint64_t bytes_written() const { return bytes_written_; }
  std::uint64_t transactions() const { return transactions_; }
  // Burst trains served (burst by burst or replayed), and of those replayed.
  std::uint64_t trains_served() const { return trains_served_; }
  std::uint64_t trains_replayed() const { return trains_replayed_; }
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
  sc_core::sc_time serve_train(tlm::tlm_generic_payload& p, AxiTrainExtension& train);

  // Epochs. From a clean point (every channel idle from now on) the answers
  // to a sequence of trains depend only on the trains (their shape, addresses,
  // lengths and times relative to the epoch's start), not on absolute time.
  // The first time a sequence runs it is served burst by burst and recorded;
  // an epoch that starts alike later is answered from the record, shifted,
  // train by train while it matches. Its bookings stay virtual; any request
  // that leaves the recorded sequence first books them for real (materialize),
  // so what follows is served exactly as without the record.
  struct TrainKey {
    std::uint64_t shape, address, length;
    sc_dt::uint64 now_offset;   // now at arrival, from the epoch's origin
    sc_dt::uint64 start_offset; // the first issue, from now
    bool write;
    bool operator==(const TrainKey&) const = default;
    bool same_but_start(const TrainKey& o) const {
      return shape == o.shape && address == o.address && length == o.length && now_offset == o.now_offset &&
             write == o.write;
    }
  };
  struct TrainRecord {
    TrainKey key;
    AxiPortConfig port;                           // its bursts: split_bursts(key.address, key.length, port)
    std::vector<sc_dt::uint64> arrival, response; // from the epoch's origin
    std::uint64_t token;
    sc_dt::uint64 busy_end; // when its last booking ends, from the origin
  };
  struct Epoch {
    sc_dt::uint64 origin = 0; // absolute
    std::vector<TrainRecord> trains;
  };
  enum class EpochMode { None, Recording, Replaying, Off };
  static constexpr std::size_t kMemos = 8;
  sc_core::sc_time serve_train_bursts(tlm::tlm_generic_payload& p, const AxiExtension* ext, AxiTrainExtension& train,
                                      TrainRecord* record, const sc_core::sc_time* first_issue);
  sc_core::sc_time replay_train(tlm::tlm_generic_payload& p, const AxiExtension* ext, AxiTrainExtension& train,
                                const Epoch& e, const TrainRecord& r, const sc_core::sc_time& first_issue);
  bool at_clean_point(sc_dt::uint64 now);
  void close_epoch();
  void drop_recording();
  void materialize();
  EpochMode mode_ = EpochMode::None;
  sc_dt::uint64 origin_ = 0;                 // the current epoch's
  Epoch recording_;                          // Recording: the epoch so far
  std::vector<Epoch> memos_;                 // recorded epochs, the most recent last
  std::size_t replay_epoch_ = 0;             // Replaying: which...
  std::size_t replay_next_ = 0;              // ...and its next train
  sc_dt::uint64 virtual_end_ = 0;            // Replaying: when the replayed bookings end
  std::vector<const TrainRecord*> replayed_; // Replaying: in order, for materialize()
  std::vector<AxiBurst> bursts_;             // the train being served, split
  // The data and counters of one burst (a payload's, or a train's burst k).
  // `ext`: the payload's AxiExtension (or null); in a train the streaming width
  // is the train's, checked once.
  tlm::tlm_response_status access(const tlm::tlm_generic_payload& p, const AxiExtension* ext, bool in_train,
                                  std::uint64_t address, std::uint64_t length, std::uint8_t* data);
  // Calls f(channel, address, bytes) for each interleave-sized piece of
  // [address, address + length), in order.
  template <class F> void for_each_piece(std::uint64_t address, std::uint64_t length, F&& f) const;
  // The channels a served burst occupies; the absolute time of its response.
  sc_core::sc_time occupy(const tlm::tlm_generic_payload& p, const AxiExtension* ext, std::uint64_t address,
                          std::uint64_t length, const sc_core::sc_time& arrival);
  void send_response(tlm::tlm_generic_payload& p);
  void finish_response();

  DdrConfig cfg_;
  std::unique_ptr<std::uint8_t, void (*)(void*)> mem_; // calloc: pages are mapped on first touch
  sc_core::sc_time reserve(std::size_t channel, const sc_core::sc_time& arrival, const sc_core::sc_time& busy);
  std::vector<BusyIntervals> channel_busy_; // one per channel
  sc_core::sc_time busy_time(std::uint64_t bytes);
  std::uint64_t busy_bytes_ = ~std::uint64_t{0};
  sc_core::sc_time busy_;
  tlm_utils::peq_with_cb_and_phase<Ddr> peq_;
  tlm::tlm_generic_payload* resp_current_ = nullptr;   // AT: BEGIN_RESP sent, END_RESP awaited
  std::deque<tlm::tlm_generic_payload*> resp_waiting_; // AT: due, waiting for resp_current_ to end
  std::uint64_t bytes_read_ = 0, bytes_written_ = 0, transactions_ = 0;
  std::uint64_t trains_served_ = 0, trains_replayed_ = 0;
  ActivityObserver observer_;
};

} // namespace clothsoc::model
