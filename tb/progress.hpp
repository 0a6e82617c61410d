// A status line for long runs: on a terminal (stderr is a TTY) and unless
// quiet, a line rewritten in place (at most ten times a second) with what is
// being done, how far it is, the time elapsed and an estimate of the time
// left (from the steps done so far; before the first, the caller's
// estimate); cleared when done. Nothing
// at all when stderr is not a terminal (CI logs, pipes) or with --quiet.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace clothsoc::tb {

// 12.3 s, 4 min 05 s, 2 h 10 min.
std::string format_seconds(double seconds);

class Progress {
public:
  // enabled: the caller's wish (false with --quiet); the line shows only on a TTY.
  Progress(std::string what, std::uint64_t total, bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // `done` of `total` steps finished; `detail` says what is running now.
  void update(std::uint64_t done, const std::string& detail = "");
  // The whole run's expected wall time, shown as what is left until the first step is done.
  void set_estimate(double seconds) { estimate_ = seconds; }
  // Clears the line (the caller then prints its results).
  void finish();
  bool active() const { return active_; }

private:
  std::string what_;
  std::uint64_t total_;
  bool active_;
  bool shown_ = false;
  double estimate_ = 0.0;
  std::chrono::steady_clock::time_point start_, last_;
};

} // namespace clothsoc::tb
