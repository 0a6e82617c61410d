// AXI over TLM-2.0: the burst attributes of a transaction travel in a payload
// extension (as in libsystemctlm-soc); bursts are INCR, 1..256 beats of 4..128
// bytes (32..1024 bits), and never cross a 4 KB boundary.
#pragma once

#include <tlm>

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

// Returns an empty string for a valid configuration, else what is wrong.
std::string validate(const AxiPortConfig& c);

struct AxiBurst {
  std::uint64_t address;
  std::uint32_t bytes;
  unsigned beats;
};

// Splits [address, address + bytes) into INCR bursts of at most max_burst_beats
// beats of the port's width, none crossing a 4 KB boundary. Bytes need not be a
// multiple of the beat (the last beat is partial).
std::vector<AxiBurst> split_bursts(std::uint64_t address, std::uint64_t bytes, const AxiPortConfig& port);

// Checks that a payload carrying an AxiExtension is a legal burst: INCR, beats in
// 1..256, beat_bytes a power of two in 4..128, data length consistent with beats,
// no 4 KB crossing, no byte enables, streaming width equal to the data length,
// and the extension's `write` agreeing with a READ or WRITE command.
// Returns TLM_OK_RESPONSE or TLM_BURST_ERROR_RESPONSE with the reason in *why
// (cleared when legal; why may be null). A payload without the extension is
// checked as a single-beat access: 1..128 bytes, the same boundary, byte-enable
// and streaming-width rules.
tlm::tlm_response_status check_burst(const tlm::tlm_generic_payload& p, std::string* why);

} // namespace clothsoc::model
