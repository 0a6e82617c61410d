// A hand-made TLM generic payload for the bus tests, with the AXI burst
// attributes in an AxiExtension it owns (the payload frees it): beats of 32 bytes.
#pragma once

#include "model/bus/axi.hpp"

#include <tlm>

#include <cstdint>

namespace clothsoc::testing {

// A payload that owns its model::AxiExtension (the payload frees it).
struct Payload {
  tlm::tlm_generic_payload p;
  model::AxiExtension* ext = nullptr;
  Payload(tlm::tlm_command cmd, std::uint64_t address, unsigned length, std::uint8_t* data = nullptr,
          bool with_ext = true) {
    p.set_command(cmd);
    p.set_address(address);
    p.set_data_ptr(data);
    p.set_data_length(length);
    p.set_streaming_width(length);
    p.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    if (with_ext) {
      ext = new model::AxiExtension;
      ext->beat_bytes = 32;
      ext->beats = (length + 31) / 32;
      ext->write = cmd == tlm::TLM_WRITE_COMMAND;
      p.set_extension(ext);
    }
  }
};

} // namespace clothsoc::testing
