// clothsim: the simulation binary.
#include "model/clock.hpp"

#include <CLI/CLI.hpp>
#include <systemc>

#include <cstdio>
#include <iostream>

namespace {

// Waits a given number of accelerator cycles: shows that SystemC was built and
// links, and that simulated time follows the accelerator clock.
SC_MODULE(Heartbeat) {
  clothsoc::model::Clock clock;
  std::uint64_t cycles;

  Heartbeat(sc_core::sc_module_name name, std::uint64_t n) : sc_core::sc_module(name), cycles(n) {
    SC_THREAD(run);
  }

  void run() {
    wait(clock.to_time(cycles));
  }
};

} // namespace

int sc_main(int argc, char* argv[]) {
  CLI::App app{"clothsim: SystemC TLM-2.0 model of a PBD cloth accelerator SoC"};
  app.set_version_flag("--version",
                       std::string("clothsim ") + CLOTHSOC_VERSION + " (SystemC " + sc_core::sc_release() + ")");
  std::uint64_t cycles = 1000;
  auto* demo = app.add_subcommand("demo", "run the accelerator clock for a number of cycles");
  demo->add_option("--cycles", cycles, "cycles to simulate")->check(CLI::PositiveNumber);
  app.require_subcommand(0, 1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  Heartbeat hb("heartbeat", cycles);
  sc_core::sc_start();
  std::printf("simulated %llu cycles of the %.0f MHz accelerator clock: %s\n",
              static_cast<unsigned long long>(hb.clock.to_cycles(sc_core::sc_time_stamp())), hb.clock.frequency_mhz(),
              sc_core::sc_time_stamp().to_string().c_str());
  return 0;
}
