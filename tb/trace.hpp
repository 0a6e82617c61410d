// VCD traces of an SoC run: the accelerator's ap_ctrl handshake, the interrupt,
// the state machine's phase and iteration, and the bytes its AXI port moved.
// No per-vertex signals, so the size grows with the number of phases, not the
// mesh. With no trace requested nothing is traced (no cost).
//
// Phase codes (signal "phase"): 0 idle, 1 load (copy in), 2 update, 3 validate,
// 4 collision, 5 store (copy out), 6 done.
#pragma once

#include "tb/soc.hpp"

#include <systemc>

#include <string>

namespace clothsoc::tb {

class SocTrace {
public:
  // path: the VCD file (".vcd" is added when missing). Throws std::runtime_error
  // naming the path when it cannot be written (checked before simulating).
  SocTrace(const std::string& path, Soc& soc);
  ~SocTrace();
  SocTrace(const SocTrace&) = delete;
  SocTrace& operator=(const SocTrace&) = delete;
  const std::string& path() const { return path_; }

private:
  std::string path_;
  sc_core::sc_trace_file* tf_ = nullptr;
};

} // namespace clothsoc::tb
