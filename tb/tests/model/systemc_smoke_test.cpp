// SystemC elaborates and simulates under GoogleTest: a value through an
// sc_signal at a known time, the clock's cycle arithmetic, and an
// SC_REPORT_ERROR turned into a test failure.
#include "model/accel/clock.hpp"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>
#include <systemc>

namespace {

using sc_core::SC_NS;
using sc_core::sc_time;

// Writes a value after a known number of clock cycles; a method records when
// and what it sees.
SC_MODULE(DelayedWriter) {
  sc_core::sc_signal<int> sig{"sig"};
  clothsoc::model::Clock clock;
  int value_seen = 0;
  sc_time seen_at;
  int changes = 0;

  SC_CTOR(DelayedWriter) {
    SC_THREAD(drive);
    SC_METHOD(observe);
    sensitive << sig;
    dont_initialize();
  }

  void drive() {
    wait(clock.to_time(3));
    sig.write(42);
  }

  void observe() {
    value_seen = sig.read();
    seen_at = sc_core::sc_time_stamp();
    ++changes;
  }
};

TEST(SystemcSmoke, ValueThroughSignalAtKnownTime) {
  DelayedWriter dut("dut");
  sc_core::sc_start();
  EXPECT_EQ(dut.value_seen, 42);
  EXPECT_EQ(dut.changes, 1);
  EXPECT_EQ(dut.seen_at, sc_time(30, SC_NS));
  EXPECT_EQ(dut.clock.to_cycles(dut.seen_at), 3u);
  EXPECT_EQ(sc_core::sc_time_stamp(), sc_time(30, SC_NS));
}

TEST(SystemcSmoke, ClockConvertsCyclesAndTime) {
  const clothsoc::model::Clock clock;
  EXPECT_EQ(clock.period(), sc_time(10, SC_NS));
  EXPECT_DOUBLE_EQ(clock.frequency_mhz(), 100.0);
  EXPECT_EQ(clock.to_time(49855), sc_time(498550, SC_NS));
  EXPECT_EQ(clock.to_cycles(sc_time(498550, SC_NS)), 49855u);
}

// A time off the clock grid is reported as an error, which the test harness
// turns into a failure (and an exception that unwinds the caller).
void convert_off_grid_time() {
  const clothsoc::model::Clock clock;
  try {
    (void)clock.to_cycles(sc_time(15, SC_NS));
  } catch (const sc_core::sc_report&) {
  }
}

TEST(SystemcSmoke, ReportErrorFailsTheTest) {
  EXPECT_NONFATAL_FAILURE(convert_off_grid_time(), "is not a whole number of 10 ns cycles");
}

SC_MODULE(FailingProcess){SC_CTOR(FailingProcess){SC_THREAD(run);
} // namespace
void run() {
  wait(5, SC_NS);
  SC_REPORT_ERROR("/clothsoc/test", "boom inside a process");
}
}
;

void simulate_failing_process() {
  try {
    sc_core::sc_start();
  } catch (const sc_core::sc_report&) {
  }
}

TEST(SystemcSmoke, ReportErrorInsideProcessFailsTheTest) {
  FailingProcess dut("dut");
  EXPECT_NONFATAL_FAILURE(simulate_failing_process(), "boom inside a process");
  EXPECT_EQ(sc_core::sc_time_stamp(), sc_time(5, SC_NS));
}

} // namespace
