#include "tb/output.hpp"

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <pthread.h>
#include <stdexcept>
#include <unistd.h>

namespace clothsoc::tb {

namespace {

// The temporaries of the open PendingFiles, for the signal handler: slots of
// lock-free atomic pointers to each file's tmp_ buffer (which lives as long as
// the PendingFile and never changes). A path is registered before the file is
// created and unregistered only after it is renamed or removed, so a signal at
// any point leaves no temporary (an unlink of a path already gone is harmless).
std::array<std::atomic<const char*>, 32> g_tmp_paths{};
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

void install_output_signal_cleanup() {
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

PendingFile::PendingFile(std::string target, std::string what, const std::string& tmp_suffix)
    : target_(std::move(target)), what_(std::move(what)) {
  tmp_ = target_ + ".tmp." + std::to_string(::getpid()) + tmp_suffix;
  register_tmp(tmp_.c_str());
}

PendingFile::~PendingFile() {
  if (!done_) {
    std::remove(tmp_.c_str());
  }
  unregister_tmp(tmp_.c_str());
}

void PendingFile::discard() {
  std::remove(tmp_.c_str());
  done_ = true;
}

void PendingFile::commit() {
  if (done_) {
    throw std::runtime_error("the " + what_ + " '" + target_ + "' was discarded");
  }
  if (std::rename(tmp_.c_str(), target_.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp_.c_str());
    done_ = true;
    throw std::runtime_error("cannot move the " + what_ + " into place at '" + target_ + "': " + std::strerror(err));
  }
  done_ = true;
}

void write_file_atomically(const std::string& path, const std::string& text, const std::string& what) {
  PendingFile out(path, what);
  {
    std::ofstream f(out.tmp(), std::ios::binary | std::ios::trunc);
    if (!f) {
      throw std::runtime_error("cannot write the " + what + " '" + path + "': " + std::strerror(errno));
    }
    f << text;
    f.flush();
    if (!f) {
      throw std::runtime_error("writing the " + what + " '" + path + "' failed");
    }
  }
  out.commit();
}

void check_writable(const std::string& path, const std::string& what) {
  const std::string probe = path + ".tmp.probe." + std::to_string(::getpid());
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (f == nullptr) {
    throw std::runtime_error("cannot write the " + what + " '" + path + "': " + std::strerror(errno));
  }
  std::fclose(f);
  std::remove(probe.c_str());
}

} // namespace clothsoc::tb
