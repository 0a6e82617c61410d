// AXI over TLM-2.0: the burst attributes of a transaction travel in a payload
// extension (as in libsystemctlm-soc); bursts are INCR, 1..256 beats of 4..128
// bytes (32..1024 bits), and never cross a 4 KB boundary.
#pragma once

#include <systemc>
#include <tlm>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace clothsoc::model {

inline constexpr std::uint64_t kAxi4kBoundary = 4096;
inline constexpr unsigned kAxiMaxBeats = 256;

enum class AxiBurstType : std::uint8_t { Fixed = 0, Incr = 1, Wrap = 2 };

// The AXI attributes of one burst. The payload's data length is beats *
// beat_bytes (the last beat may be partial: length > (beats-1) * beat_bytes).
// For a TLM_IGNORE_COMMAND payload (timing only, no data) `write` says which
// direction the burst would take.
struct AxiExtension : tlm::tlm_extension<AxiExtension> {
  AxiBurstType burst = AxiBurstType::Incr;
  unsigned beats = 1;
  unsigned beat_bytes = 4;
  unsigned id = 0;
  bool write = false;

  tlm::tlm_extension_base* clone() const override { return new AxiExtension(*this); }
  void copy_from(const tlm::tlm_extension_base& other) override { *this = static_cast<const AxiExtension&>(other); }
};

// An AXI4 memory-mapped port's configuration (Vitis m_axi defaults).
struct AxiPortConfig {
  unsigned data_bits = 256;      // 32..1024, a power of two
  unsigned max_burst_beats = 16; // 1..256
  unsigned max_outstanding = 16; // reads (and, separately, writes) in flight, >= 1
  unsigned beat_bytes() const { return data_bits / 8; }
};

struct AxiBurst {
  std::uint64_t address;
  std::uint32_t bytes;
  unsigned beats;
};

// Returns an empty string for a valid configuration, else what is wrong.
std::string validate(const AxiPortConfig& c);

// Splits [address, address + bytes) into INCR bursts of at most max_burst_beats
// beats of the port's width, none crossing a 4 KB boundary. Bytes need not be a
// multiple of the beat (the last beat is partial).
std::vector<AxiBurst> split_bursts(std::uint64_t address, std::uint64_t bytes, const AxiPortConfig& port);
// split_bursts(address, bytes, port).size(), in constant time.
std::size_t count_bursts(std::uint64_t address, std::uint64_t bytes, const AxiPortConfig& port);
// The port a train's bursts are split for.
inline AxiPortConfig train_port(unsigned beat_bytes, unsigned max_burst_beats) {
  return AxiPortConfig{beat_bytes * 8, max_burst_beats, 1};
}

// The same into `out` (cleared first), which keeps its storage between calls.
void split_bursts(std::uint64_t address, std::uint64_t bytes, const AxiPortConfig& port, std::vector<AxiBurst>& out);

// A burst train: one loosely timed payload standing for all the bursts of one
// transfer, so that a long DMA costs one call through the bus rather than one
// per burst, with the same timing to the picosecond. The payload covers the
// whole transfer (address of the first burst, the total length, streaming
// width = length, no byte enables) and carries an AxiExtension (the direction;
// beats and beat size of the first burst) and this extension: the port's
// longest burst, which with the beat size makes the bursts those of
// split_bursts(address, length, port), in order; their number; and the
// initiator's issue timing. Being a rule, not a list, a train is checked
// (check_burst) in constant time. A
// target that knows trains serves the bursts in order exactly as it would
// serve them one by one: for burst k it asks timing->issue(k) for its arrival
// (absolute), and tells timing->respond(k, t) the absolute time of its
// response; it sets `served` to the bursts it served. A burst it would refuse
// ends the train: `served` is its index, the payload carries the refusal, and
// the initiator issues the rest one burst a payload, which repeats the refusal
// exactly as without trains. An interconnect passes a train to a target that
// knows trains (AddressRange::accepts_trains) and answers every other train
// with served = 0 and TLM_GENERIC_ERROR_RESPONSE having done nothing, so that
// the initiator sends those bursts one by one. Trains are a loosely timed
// optimisation: an approximately timed transfer never uses one.
//
// Replay. A target whose answers to a train are those it gave an earlier train
// shifted in time (the same traffic from the same state: Ddr's epochs) may
// answer with the shift instead of burst by burst. While serving a train it
// may name it (`token`, non-zero, unique in the process); later it may call
// timing->replay(token, shift) instead of issue()/respond(): the initiator,
// if it kept what the named train came to, applies that shifted and returns
// true; otherwise it returns false and the target answers burst by burst.
class AxiTrainTiming {
public:
  virtual ~AxiTrainTiming() = default;
  // When burst k arrives at the target (absolute); called in order, once per
  // burst, after respond() for the burst before it.
  virtual sc_core::sc_time issue(std::size_t k) = 0;
  // The target's (absolute) response time for burst k, served without error.
  virtual void respond(std::size_t k, const sc_core::sc_time& at) = 0;
  // Every burst answered as in the train named `token`, `shift` later (after
  // issue(0) was called). False: not applied, nothing changed.
  virtual bool replay(std::uint64_t /*token*/, const sc_core::sc_time& /*shift*/) { return false; }
};

struct AxiTrainExtension : tlm::tlm_extension<AxiTrainExtension> {
  unsigned max_burst_beats = 0; // the port's; its beat is the AxiExtension's beat_bytes
  std::size_t count = 0;        // = count_bursts(address, length, port)
  AxiTrainTiming* timing = nullptr;
  // A digest of what, besides the bursts and the time of the first issue,
  // decides when the initiator issues each burst (its clock, its outstanding
  // window, its port): two trains with the same shape, address, length and
  // first issue relative to now issue alike given the same answers.
  std::uint64_t shape = 0;
  std::size_t served = 0;  // set by the target
  std::uint64_t token = 0; // set by a target that may replay this train later

  // A process-wide unique token for a target to name a train by.
  static std::uint64_t next_token();

  tlm::tlm_extension_base* clone() const override { return new AxiTrainExtension(*this); }
  void copy_from(const tlm::tlm_extension_base& other) override {
    *this = static_cast<const AxiTrainExtension&>(other);
  }
};

// Checks that a payload carrying an AxiExtension is a legal burst: INCR, beats in
// 1..256, beat_bytes a power of two in 4..128, data length consistent with beats,
// no 4 KB crossing, no byte enables, streaming width equal to the data length,
// and the extension's `write` agreeing with a READ or WRITE command.
// Returns TLM_OK_RESPONSE or TLM_BURST_ERROR_RESPONSE with the reason in *why
// (cleared when legal; why may be null). A payload without the extension is
// checked as a single-beat access: 1..128 bytes, the same boundary, byte-enable
// and streaming-width rules. A train (AxiTrainExtension, count > 0) is legal
// when its port is (INCR, beat size, burst length), its count is its range's,
// and it agrees with the command: then each of its bursts is legal by
// construction (split_bursts, tested).
tlm::tlm_response_status check_burst(const tlm::tlm_generic_payload& p, std::string* why);

} // namespace clothsoc::model
