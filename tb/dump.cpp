#include "tb/dump.hpp"

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <pthread.h>
#include <stdexcept>
#include <unistd.h>

namespace clothsoc::tb {

namespace {

// The temporary files of the open DumpWriters, for the signal handler: slots of
// lock-free atomic pointers to each writer's tmp_ buffer (which lives as long as
// the writer and never changes). A path is registered before the file is created
// and unregistered only after it is renamed or removed, so a signal at any point
// leaves no temporary file (an unlink of a path already gone is harmless).
std::array<std::atomic<const char*>, 16> g_tmp_paths{};
static_assert(std::atomic<const char*>::is_always_lock_free);

void register_tmp(const char* path) {
  for (auto& slot : g_tmp_paths) {
    const char* expected = nullptr;
    if (slot.compare_exchange_strong(expected, path)) {
      return;
    }
  }
  // All slots taken: this file is then not removed on a signal (still on errors).
}

void unregister_tmp(const char* path) {
  for (auto& slot : g_tmp_paths) {
    const char* expected = path;
    if (slot.compare_exchange_strong(expected, nullptr)) {
      return;
    }
  }
}

extern "C" void remove_tmp_and_die(int sig) {
  for (auto& slot : g_tmp_paths) {
    if (const char* p = slot.load()) {
      ::unlink(p);
    }
  }
  // End by the same signal, as if uncaught: back to the default action, raised
  // again (pending, as the handler blocks it) and unblocked, which delivers it.
  // _exit is only the fallback. All of these are async-signal-safe.
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  ::raise(sig);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, sig);
  ::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  ::_exit(128 + sig);
}

} // namespace

void install_dump_signal_cleanup() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) {
      continue; // ignored on entry (nohup, background job): keep it so
    }
    struct sigaction sa {};
    sa.sa_handler = remove_tmp_and_die;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    ::sigaction(sig, &sa, nullptr);
  }
}

std::set<int> parse_frame_list(const std::string& list) {
  std::set<int> frames;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t end = std::min(list.find(',', start), list.size());
    const std::string item = list.substr(start, end - start);
    std::size_t used = 0;
    long value = -1;
    try {
      value = std::stol(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (item.empty() || used != item.size() || value < 0 || value > 1'000'000'000) {
      throw std::invalid_argument("bad frame '" + item + "' in frame list '" + list +
                                  "' (expected comma-separated frame numbers >= 0, e.g. 1,10,100)");
    }
    frames.insert(static_cast<int>(value));
    start = end + 1;
  }
  return frames;
}

void check_dump_frames(const std::set<int>& dump_frames, int frames) {
  for (int f : dump_frames) {
    if (f > frames) {
      throw std::invalid_argument("--dump-frames lists frame " + std::to_string(f) + " but the run has only " +
                                  std::to_string(frames) + " frames");
    }
  }
}

DumpWriter::DumpWriter(std::string path) : path_(std::move(path)) {
  tmp_ = path_ + ".tmp." + std::to_string(::getpid());
  register_tmp(tmp_.c_str());
  f_ = std::fopen(tmp_.c_str(), "w");
  if (f_ == nullptr) {
    const int err = errno;
    unregister_tmp(tmp_.c_str());
    errno = err;
    throw std::runtime_error("cannot write the dump '" + path_ + "': " + std::strerror(errno));
  }
  std::fputs("frame,index,x,y,z,vx,vy,vz\n", f_);
}

DumpWriter::~DumpWriter() {
  if (f_ != nullptr) {
    std::fclose(f_);
    std::remove(tmp_.c_str());
  }
  unregister_tmp(tmp_.c_str());
}

void DumpWriter::write_frame(int frame, const kernel::State& s) {
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(s.size()); ++i) {
    std::fprintf(f_, "%d,%ld,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", frame, static_cast<long>(i), double(s.x[i]),
                 double(s.y[i]), double(s.z[i]), double(s.vx[i]), double(s.vy[i]), double(s.vz[i]));
  }
}

void DumpWriter::commit() {
  const bool ok = std::fflush(f_) == 0 && std::ferror(f_) == 0;
  const int err = errno;
  std::fclose(f_);
  f_ = nullptr;
  if (!ok) {
    std::remove(tmp_.c_str());
    unregister_tmp(tmp_.c_str());
    throw std::runtime_error("writing the dump '" + path_ + "' failed: " + std::strerror(err));
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int rerr = errno;
    std::remove(tmp_.c_str());
    unregister_tmp(tmp_.c_str());
    throw std::runtime_error("cannot move the dump into place at '" + path_ + "': " + std::strerror(rerr));
  }
  unregister_tmp(tmp_.c_str());
}

} // namespace clothsoc::tb
