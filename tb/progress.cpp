#include "tb/progress.hpp"

#include <cstdio>
#include <string>
#include <unistd.h>

namespace clothsoc::tb {

Progress::Progress(std::string what, std::uint64_t total, bool enabled)
    : what_(std::move(what)), total_(total), active_(enabled && ::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()), last_(start_ - std::chrono::seconds(1)) {}

std::string format_seconds(double s) {
  char buf[64];
  if (!(s >= 0.0)) {
    s = 0.0;
  }
  if (s < 60.0) {
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  } else if (s < 3600.0) {
    const auto whole = static_cast<long long>(s + 0.5);
    std::snprintf(buf, sizeof buf, "%lld min %02lld s", whole / 60, whole % 60);
  } else {
    const auto minutes = static_cast<long long>(s / 60.0 + 0.5);
    std::snprintf(buf, sizeof buf, "%lld h %02lld min", minutes / 60, minutes % 60);
  }
  return buf;
}

Progress::~Progress() {
  finish();
}

void Progress::update(std::uint64_t done, const std::string& detail) {
  if (!active_) {
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_ < std::chrono::milliseconds(100)) {
    return;
  }
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  // What is left: at the rate so far once a step is done; before that the
  // caller's estimate, if it gave one.
  std::string left;
  if (done > 0 && done < total_) {
    left =
        ", about " + format_seconds(elapsed / static_cast<double>(done) * static_cast<double>(total_ - done)) + " left";
  } else if (done == 0 && estimate_ > elapsed) {
    left = ", about " + format_seconds(estimate_ - elapsed) + " left (estimated)";
  }
  constexpr int kWidth = 24;
  const int filled = total_ > 0 ? static_cast<int>(kWidth * done / total_) : 0;
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  // \r and erase-to-end-of-line: the line is rewritten in place.
  std::fprintf(stderr, "\r%s [%s] %llu/%llu %s %s%s\033[K", what_.c_str(), bar.c_str(),
               static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_), detail.c_str(),
               format_seconds(elapsed).c_str(), left.c_str());
  std::fflush(stderr);
  shown_ = true;
}

void Progress::finish() {
  if (shown_) {
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
    shown_ = false;
  }
}

} // namespace clothsoc::tb
