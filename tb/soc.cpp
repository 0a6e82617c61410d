#include "tb/soc.hpp"

namespace clothsoc::tb {

namespace {
host::HostConfig with_map(host::HostConfig h) {
  h.ddr_base = kDdrBase;
  h.regs_base = kRegsBase;
  return h;
}
model::DdrConfig with_replay(model::DdrConfig d, bool trains) {
  d.replay = d.replay && trains;
  return d;
}
} // namespace

Soc::Soc(sc_core::sc_module_name name, const SocConfig& cfg, std::unique_ptr<hls::Schedule> schedule, host::HostJob job)
    : sc_core::sc_module(name), ddr("ddr", with_replay(cfg.ddr, cfg.trains)), bus("bus"),
      accelerator("accelerator", cfg.accelerator, std::move(schedule)),
      host("host", with_map(cfg.host), std::move(job)) {
  if (cfg.protocol_checkers) {
    using Mode = model::ProtocolChecker::Mode;
    for (const char* where : {"check_host", "check_m_axi", "check_ddr", "check_regs"}) {
      checkers.push_back(std::make_unique<model::ProtocolChecker>(where, true, Mode::Record));
    }
    host.bus.socket.bind(checkers[0]->target);
    checkers[0]->initiator.bind(bus.target);
    accelerator.m_axi.socket.bind(checkers[1]->target);
    checkers[1]->initiator.bind(bus.target);
    bus.initiator.bind(checkers[2]->target); // target 0
    checkers[2]->initiator.bind(ddr.socket);
    bus.initiator.bind(checkers[3]->target); // target 1
    checkers[3]->initiator.bind(accelerator.regs.socket);
  } else {
    host.bus.socket.bind(bus.target);
    accelerator.m_axi.socket.bind(bus.target);
    bus.initiator.bind(ddr.socket);              // target 0
    bus.initiator.bind(accelerator.regs.socket); // target 1
  }
  bus.map(0, {"ddr", kDdrBase, cfg.ddr.capacity_bytes, true});
  bus.map(1, {"accelerator.regs", kRegsBase, kRegsWindow});
  host.bus.use_trains(cfg.trains);
  accelerator.m_axi.use_trains(cfg.trains);
  accelerator.interrupt(irq);
  host.irq(irq);
}

} // namespace clothsoc::tb
