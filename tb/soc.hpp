// The SoC as the testbench wires it: the host CPU and the accelerator's AXI
// master port on one interconnect, DDR and the accelerator's AXI4-Lite control
// registers behind it, and the interrupt line from the accelerator to the host.
//
//   address map: DDR at 0x0000_0000 (its capacity), control registers at
//   0xA000_0000 (4 KB window)
#pragma once

#include "host/host_cpu.hpp"
#include "model/accel/accelerator.hpp"
#include "model/bus/interconnect.hpp"
#include "model/bus/protocol_checker.hpp"
#include "model/mem/ddr.hpp"

#include <systemc>

#include <memory>
#include <vector>

namespace clothsoc::tb {

inline constexpr std::uint64_t kDdrBase = 0x0000'0000;
inline constexpr std::uint64_t kRegsBase = 0xA000'0000;
inline constexpr std::uint64_t kRegsWindow = 0x1000;

struct SocConfig {
  model::DdrConfig ddr;
  model::AcceleratorConfig accelerator;
  host::HostConfig host;
  // A ProtocolChecker on each of the four connections (host and accelerator to
  // the interconnect, the interconnect to DDR and to the registers), recording
  // what it finds (Soc::checkers); for the tests.
  bool protocol_checkers = false;
  // Loosely timed DMA as burst trains, and DDR epochs replayed (AxiTrainExtension,
  // Ddr): the same timing to the picosecond, one call a transfer instead of one
  // a burst. Off: every burst a payload of its own (the reference the tests
  // hold trains to). Sets ddr.replay and both masters' use_trains.
  bool trains = true;
};

class Soc : public sc_core::sc_module {
public:
  model::Ddr ddr;
  model::Interconnect bus;
  model::Accelerator accelerator;
  host::HostCpu host;
  sc_core::sc_signal<bool> irq{"irq", false};
  // With SocConfig::protocol_checkers: host, accelerator m_axi, ddr, regs.
  std::vector<std::unique_ptr<model::ProtocolChecker>> checkers;

  Soc(sc_core::sc_module_name name, const SocConfig& cfg, std::unique_ptr<hls::Schedule> schedule, host::HostJob job);
};

} // namespace clothsoc::tb
