// The accelerator's clock: converts between cycles and SystemC time. Every
// latency the model reports is a whole number of cycles of this clock.
#pragma once

#include <systemc>

#include <cstdint>

namespace clothsoc::model {

class Clock {
public:
  // The paper's target: 10 ns (100 MHz).
  static constexpr double kDefaultPeriodNs = 10.0;

  explicit Clock(sc_core::sc_time period = sc_core::sc_time(kDefaultPeriodNs, sc_core::SC_NS));

  const sc_core::sc_time& period() const { return period_; }
  double frequency_mhz() const;

  sc_core::sc_time to_time(std::uint64_t cycles) const { return period_ * static_cast<double>(cycles); }

  // Whole cycles in t. A time that is not a whole number of cycles is a modelling
  // error (some component annotated a delay off the clock grid): reported, not rounded.
  std::uint64_t to_cycles(const sc_core::sc_time& t) const;

private:
  sc_core::sc_time period_;
};

} // namespace clothsoc::model
