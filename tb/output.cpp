#include "tb/output.hpp"

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <fcntl.h>
#include <memory>
#include <pthread.h>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

namespace clothsoc::tb {

namespace {

// The temporaries of the open PendingFiles, for the signal handler: slots of
// lock-free atomic pointers to each file's tmp_ buffer (which lives as long as
// the PendingFile and never changes). A path is registered before the file is
// created and unregistered only after it is renamed or removed, so a signal at
// any point leaves no temporary (an unlink of a path already gone is harmless).
std::array<std::atomic<const char*>, 256> g_tmp_paths{};
std::atomic<bool> g_say_on_interrupt{false};
std::atomic<unsigned> g_sets_committed{0}; // by this process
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
  if (g_say_on_interrupt.load()) {
    // write(2) with constant strings: async-signal-safe.
    static const char nothing[] =
        "\nclothsim: interrupted: nothing was written; every file it would have replaced is as it was\n";
    static const char kept[] = "\nclothsim: interrupted: the outputs it had written (listed above) are kept\n";
    const bool any = g_sets_committed.load() > 0;
    const ssize_t ignored = ::write(STDERR_FILENO, any ? kept : nothing, (any ? sizeof kept : sizeof nothing) - 1);
    (void)ignored;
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

thread_local OutputSet* g_current_set = nullptr;

} // namespace

void forget_inherited_temporaries() {
  for (auto& slot : g_tmp_paths) {
    slot.store(nullptr);
  }
  g_say_on_interrupt.store(false);
}

void say_on_interrupt(bool on) {
  g_say_on_interrupt.store(on);
}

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

namespace {

std::string dir_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) {
    return ".";
  }
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string name_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The extension of a file name with its dot ("" when none).
std::string ext_of(const std::string& name) {
  const auto dot = name.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? std::string() : name.substr(dot);
}

// fsync of the folder holding path, so that the renames are durable too (best
// effort: not every file system can sync a folder).
void sync_dir(const std::string& path) {
  const int fd = ::open(dir_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

// Blocks the signals the cleanup handler catches while a set is renamed, so a
// set is never left half committed by SIGINT (the signal is delivered after).
class SignalsBlocked {
public:
  SignalsBlocked() {
    sigset_t set;
    sigemptyset(&set);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
      sigaddset(&set, sig);
    }
    ::pthread_sigmask(SIG_BLOCK, &set, &old_);
  }
  ~SignalsBlocked() { ::pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  SignalsBlocked(const SignalsBlocked&) = delete;
  SignalsBlocked& operator=(const SignalsBlocked&) = delete;

private:
  sigset_t old_;
};

} // namespace

void remove_stale_temporaries(const std::string& target) {
  const std::string base = name_of(target) + ".tmp.";
  const std::string ext = ext_of(name_of(target));
  DIR* d = ::opendir(dir_of(target).c_str());
  if (d == nullptr) {
    return;
  }
  const std::string dir = dir_of(target);
  const pid_t self = ::getpid();
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.compare(0, base.size(), base) != 0) {
      continue;
    }
    // TARGET.tmp.[probe.]<pid>[ext|.old]
    std::size_t i = base.size();
    if (name.compare(i, 6, "probe.") == 0) {
      i += 6;
    }
    const std::size_t digits = i;
    while (i < name.size() && name[i] >= '0' && name[i] <= '9') {
      ++i;
    }
    const std::string rest = name.substr(i);
    if (i == digits || i - digits > 9 || name[digits] == '0' || !(rest.empty() || rest == ".old" || rest == ext)) {
      continue;
    }
    const auto pid = static_cast<pid_t>(std::stol(name.substr(digits, i - digits)));
    if (pid == self) {
      continue;
    }
    if (::kill(pid, 0) != 0 && errno == ESRCH) {
      ::unlink((dir + "/" + name).c_str()); // a process that is gone (EPERM: alive, someone else's)
    }
  }
  ::closedir(d);
}

PendingFile::PendingFile(std::string target, std::string what, const std::string& tmp_suffix)
    : target_(std::move(target)), what_(std::move(what)) {
  remove_stale_temporaries(target_);
  tmp_ = target_ + ".tmp." + std::to_string(::getpid()) + tmp_suffix;
  register_tmp(tmp_.c_str());
}

PendingFile::PendingFile(std::string target, std::string what, std::string tmp, Adopt)
    : target_(std::move(target)), what_(std::move(what)), tmp_(std::move(tmp)) {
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

std::string PendingFile::write_error(int err) const {
  return "cannot write the " + what_ + " '" + target_ + "': " + std::strerror(err);
}

void PendingFile::write(const std::string& text) {
  const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) {
    throw std::runtime_error(write_error(errno));
  }
  int err = 0;
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0 && err == 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno != EINTR) {
        err = errno;
      }
      continue;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (err == 0 && ::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) {
    err = errno; // EINVAL/EROFS: a file that cannot be synced (a pipe), nothing lost
  }
  if (::close(fd) != 0 && err == 0 && errno != EINTR) {
    err = errno;
  }
  if (err != 0) {
    discard();
    throw std::runtime_error(write_error(err));
  }
}

void PendingFile::commit() {
  commit_together({this});
}

void commit_together(const std::vector<PendingFile*>& files) {
  for (PendingFile* f : files) {
    if (f->done_) {
      throw std::runtime_error("the " + f->what_ + " '" + f->target_ + "' was discarded");
    }
  }
  if (OutputSet* set = OutputSet::current()) {
    for (PendingFile* f : files) {
      // The set's copy is registered before the original unregisters: a signal
      // in between still finds the temporary.
      set->files_.push_back(std::unique_ptr<PendingFile>(new PendingFile(f->target_, f->what_, f->tmp_, {})));
      f->done_ = true;
    }
    return;
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (files[i]->target_ == files[j]->target_) {
        const std::string failure = "the " + files[j]->what_ + " and the " + files[i]->what_ + " are both '" +
                                    files[i]->target_ + "': give each output its own path";
        for (PendingFile* f : files) {
          f->discard();
        }
        throw std::runtime_error(failure);
      }
    }
  }
  const SignalsBlocked blocked;
  const std::string pid = std::to_string(::getpid());
  struct Step {
    std::string backup; // empty: there was no file at the target
    bool moved = false; // the old file was renamed to the backup (no hard link)
  };
  std::vector<Step> steps;
  std::string failure;
  for (PendingFile* f : files) {
    Step step;
    struct stat st {};
    if (::lstat(f->target_.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
      failure = "cannot move the " + f->what_ + " into place at '" + f->target_ + "': " + std::strerror(EISDIR);
      break;
    }
    if (::lstat(f->target_.c_str(), &st) == 0) {
      step.backup = f->target_ + ".tmp." + pid + ".old";
      ::unlink(step.backup.c_str());
      if (::link(f->target_.c_str(), step.backup.c_str()) != 0) {
        // No hard links here: move it aside.
        if (::rename(f->target_.c_str(), step.backup.c_str()) != 0) {
          failure = "cannot move the " + f->what_ + " into place at '" + f->target_ + "': " + std::strerror(errno);
          break;
        }
        step.moved = true;
      }
    }
    steps.push_back(step);
    if (std::rename(f->tmp_.c_str(), f->target_.c_str()) != 0) {
      failure = "cannot move the " + f->what_ + " into place at '" + f->target_ + "': " + std::strerror(errno);
      if (!step.moved) {
        steps.pop_back(); // the target is untouched
        if (!step.backup.empty()) {
          ::unlink(step.backup.c_str());
        }
      }
      break;
    }
  }
  if (!failure.empty()) {
    // Back to the previous set: each replaced target gets its old file back, or
    // is removed when there was none.
    for (std::size_t k = steps.size(); k-- > 0;) {
      const std::string& target = files[k]->target_;
      if (steps[k].backup.empty()) {
        ::unlink(target.c_str());
      } else {
        ::rename(steps[k].backup.c_str(), target.c_str());
      }
    }
    for (PendingFile* f : files) {
      f->discard();
    }
    throw std::runtime_error(failure);
  }
  for (std::size_t k = 0; k < files.size(); ++k) {
    files[k]->done_ = true;
    if (!steps[k].backup.empty()) {
      ::unlink(steps[k].backup.c_str());
    }
  }
  g_sets_committed.fetch_add(1);
  for (PendingFile* f : files) {
    sync_dir(f->target_);
  }
}

OutputSet::OutputSet() : outer_(g_current_set) {
  g_current_set = this;
}

OutputSet::~OutputSet() {
  close(); // files_ removes the temporaries still held
}

OutputSet* OutputSet::current() {
  return g_current_set;
}

void OutputSet::close() {
  if (open_) {
    open_ = false;
    g_current_set = outer_;
  }
}

void OutputSet::commit() {
  close();
  std::vector<PendingFile*> set;
  for (const auto& f : files_) {
    set.push_back(f.get());
  }
  commit_together(set);
}

std::vector<OutputSet::Handed> OutputSet::release() {
  close();
  std::vector<Handed> out;
  for (const auto& f : files_) {
    out.push_back({f->target_, f->what_, f->tmp_});
    f->done_ = true; // kept on disk for the process it is handed to
  }
  files_.clear();
  return out;
}

void OutputSet::adopt(const Handed& file) {
  // TARGET.tmp.<pid>[SUFFIX], as PendingFile names it: nothing else is renamed.
  const std::string prefix = file.target + ".tmp.";
  std::size_t i = prefix.size();
  const bool ours = file.tmp.compare(0, prefix.size(), prefix) == 0;
  while (ours && i < file.tmp.size() && file.tmp[i] >= '0' && file.tmp[i] <= '9') {
    ++i;
  }
  if (!ours || i == prefix.size()) {
    throw std::runtime_error("cannot take over the " + file.what + " '" + file.target + "': '" + file.tmp +
                             "' is not one of its temporaries");
  }
  auto own = std::unique_ptr<PendingFile>(
      new PendingFile(file.target, file.what, prefix + std::to_string(::getpid()) + file.tmp.substr(i), {}));
  if (std::rename(file.tmp.c_str(), own->tmp_.c_str()) != 0) {
    const int err = errno;
    std::remove(file.tmp.c_str());
    own->done_ = true; // nothing of ours to remove
    throw std::runtime_error("cannot take over the " + file.what + " '" + file.target + "': " + std::strerror(err));
  }
  files_.push_back(std::move(own));
}

void write_files_together(const std::vector<OutputText>& files) {
  std::vector<std::unique_ptr<PendingFile>> pending;
  std::vector<PendingFile*> set;
  for (const OutputText& t : files) {
    pending.push_back(std::make_unique<PendingFile>(t.path, t.what.empty() ? "report" : t.what));
    pending.back()->write(t.text);
    set.push_back(pending.back().get());
  }
  commit_together(set);
}

void write_file_atomically(const std::string& path, const std::string& text, const std::string& what) {
  write_files_together({{path, text, what}});
}

void check_writable(const std::string& path, const std::string& what) {
  remove_stale_temporaries(path);
  const std::string probe = path + ".tmp.probe." + std::to_string(::getpid());
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (f == nullptr) {
    throw std::runtime_error("cannot write the " + what + " '" + path + "': " + std::strerror(errno));
  }
  std::fclose(f);
  std::remove(probe.c_str());
}

} // namespace clothsoc::tb
