#include "model/accel/clock.hpp"

#include <sstream>

namespace clothsoc::model {

namespace {
constexpr const char* kMsgType = "/clothsoc/model/clock";
}

Clock::Clock(sc_core::sc_time period) : period_(period) {
  if (period_ == sc_core::SC_ZERO_TIME) {
    SC_REPORT_ERROR(kMsgType, "clock period must be greater than zero");
  }
}

double Clock::frequency_mhz() const {
  return 1.0e-6 / period_.to_seconds();
}

std::uint64_t Clock::to_cycles(const sc_core::sc_time& t) const {
  const sc_dt::uint64 ticks = t.value();
  const sc_dt::uint64 per = period_.value();
  if (ticks % per != 0) {
    std::ostringstream os;
    os << "time " << t << " is not a whole number of " << period_ << " cycles";
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
  }
  return ticks / per;
}

} // namespace clothsoc::model
