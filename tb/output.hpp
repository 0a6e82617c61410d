// Output files (dumps, traces, reports) are written to a temporary file beside
// the target and renamed into place when complete, so a failed or interrupted
// run leaves no half-written output: the temporary is removed on failure, and
// on SIGINT, SIGTERM or SIGHUP once install_output_signal_cleanup() is called.
#pragma once

#include <string>

namespace clothsoc::tb {

// Makes SIGINT, SIGTERM and SIGHUP remove the temporaries of every open
// PendingFile (with unlink() only, which is async-signal-safe), then end the
// process by the same signal (so a shell sees status 128 + signal, 130 for
// SIGINT). A signal ignored at start (nohup, a background job) stays ignored.
// For programs (clothsim); call it once, before the first PendingFile.
void install_output_signal_cleanup();

// A file being written: `tmp()` is where to write it (registered for removal on
// a signal), commit() renames it onto `target()`; destroyed uncommitted, the
// temporary is removed. `what` names the kind of output in messages ("dump").
class PendingFile {
public:
  // tmp_suffix goes after ".tmp.<pid>" (a writer that appends its own extension
  // can be handed the path without it).
  PendingFile(std::string target, std::string what, const std::string& tmp_suffix = "");
  ~PendingFile();
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;

  const std::string& target() const { return target_; }
  const std::string& tmp() const { return tmp_; }
  // Throws std::runtime_error naming the target when the rename fails.
  void commit();
  // Removes the temporary now (after a write error); commit() is then an error.
  void discard();

private:
  std::string target_, what_, tmp_;
  bool done_ = false;
};

// Writes text to path through a PendingFile. Throws std::runtime_error naming
// the path and the reason.
void write_file_atomically(const std::string& path, const std::string& text, const std::string& what = "report");

// Refuses, before anything is simulated, an output path that cannot be
// written: creates and removes a probe file beside it. Throws
// std::runtime_error naming the path and the reason.
void check_writable(const std::string& path, const std::string& what = "report");

} // namespace clothsoc::tb
