// The main of every GoogleTest binary that touches SystemC. SystemC elaborates
// once per process, so CTest runs each test case in a process of its own
// (gtest_discover_tests); here sc_main hands control to GoogleTest, and an
// SC_REPORT_ERROR or SC_REPORT_FATAL fails the running test instead of
// aborting the whole runner.
#include <gtest/gtest.h>
#include <systemc>

namespace {

void report_handler(const sc_core::sc_report& rep, const sc_core::sc_actions& actions) {
  const sc_core::sc_severity sev = rep.get_severity();
  if (sev == sc_core::SC_ERROR || sev == sc_core::SC_FATAL) {
    ADD_FAILURE_AT(rep.get_file_name() ? rep.get_file_name() : "?", rep.get_line_number())
        << "SystemC " << (sev == sc_core::SC_FATAL ? "fatal" : "error") << " [" << rep.get_msg_type() << "] at "
        << rep.get_time() << ": " << rep.get_msg();
    // Unwind out of the model (sc_start rethrows it) rather than abort the runner.
    sc_core::sc_report_handler::default_handler(rep, (actions & ~(sc_core::SC_ABORT | sc_core::SC_DISPLAY)) |
                                                         sc_core::SC_THROW);
    return;
  }
  sc_core::sc_report_handler::default_handler(rep, actions);
}

} // namespace

int sc_main(int argc, char* argv[]) {
  ::testing::InitGoogleTest(&argc, argv);
  sc_core::sc_report_handler::set_handler(report_handler);
  return RUN_ALL_TESTS();
}
