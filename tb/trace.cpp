#include "tb/trace.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace clothsoc::tb {

SocTrace::SocTrace(const std::string& path, Soc& soc) {
  std::string base = path;
  if (base.size() > 4 && base.compare(base.size() - 4, 4, ".vcd") == 0) {
    base.resize(base.size() - 4);
  }
  path_ = base + ".vcd";
  // SystemC reports an unwritable trace file only once simulation starts: probe first.
  std::FILE* probe = std::fopen(path_.c_str(), "w");
  if (probe == nullptr) {
    throw std::runtime_error("cannot write the trace '" + path_ + "': " + std::strerror(errno));
  }
  std::fclose(probe);
  // The timescale is set on purpose: no need to say so on the terminal.
  sc_core::sc_report_handler::set_actions("tracing timescale unit set", sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  tf_ = sc_core::sc_create_vcd_trace_file(base.c_str());
  // One step of the time axis is one cycle of the paper's 10 ns clock when the
  // accelerator runs on it; any other clock gets 1 ps steps.
  if (soc.accelerator.config().clock == sc_core::sc_time(10, sc_core::SC_NS)) {
    tf_->set_time_unit(10, sc_core::SC_NS);
  } else {
    tf_->set_time_unit(1, sc_core::SC_PS);
  }
  model::Accelerator& a = soc.accelerator;
  sc_core::sc_trace(tf_, a.ap_start_port, "ap_start");
  sc_core::sc_trace(tf_, a.ap_done_port, "ap_done");
  sc_core::sc_trace(tf_, a.ap_idle_port, "ap_idle");
  sc_core::sc_trace(tf_, a.ap_ready_port, "ap_ready");
  sc_core::sc_trace(tf_, soc.irq, "interrupt");
  sc_core::sc_trace(tf_, a.phase_code, "phase");
  sc_core::sc_trace(tf_, a.iteration, "iteration");
  sc_core::sc_trace(tf_, a.bytes_moved, "axi_bytes_moved");
}

SocTrace::~SocTrace() {
  if (tf_ != nullptr) {
    sc_core::sc_close_vcd_trace_file(tf_);
  }
}

} // namespace clothsoc::tb
