// Output files (dumps, traces, reports) are written to a temporary file beside
// the target and renamed into place when complete, so a failed or interrupted
// run leaves no half-written output: the temporary is removed on failure, and
// on SIGINT, SIGTERM or SIGHUP once install_output_signal_cleanup() is called.
//
// Nothing is lost silently: every write is checked, the temporary is fsync'ed
// and closed (both checked) before it is renamed, and a failure (a full disk,
// an I/O error) throws std::runtime_error naming the target and the cause
// ("No space left on device"), leaving neither the target nor the temporary.
//
// Temporaries are named TARGET.tmp.<pid>[SUFFIX] (the probes of
// check_writable() TARGET.tmp.probe.<pid>, the backups of a set being
// committed TARGET.tmp.<pid>.old). A process killed by SIGKILL cannot remove
// its own: the next PendingFile (or check_writable()) for the same target
// removes those of processes that no longer exist (kill(pid, 0) fails with
// ESRCH) and keeps those of live ones (a concurrent run); nothing else is
// touched (only names of exactly this pattern for exactly this target).
//
// A set of files (the CSVs and the JSON of one report) is committed together
// by commit_together(): every temporary is written and checked first; then,
// with SIGINT/SIGTERM/SIGHUP blocked, each existing target is kept as a backup
// (a hard link TARGET.tmp.<pid>.old, or a rename where links are not
// supported) and the temporary renamed onto it. If a rename fails midway the
// targets already replaced are rolled back (the backup renamed back, or the
// new file removed where there was none), so the set is either all new or all
// as before; the backups are removed once the whole set is in place.
//
// Everything one command writes (a run's dump, trace and report) is one set too:
// while an OutputSet is open, commits are handed to it and made by its commit().
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace clothsoc::tb {

// In a child after fork(): the registered temporaries are the parent's, which
// a signal in the child must not remove.
void forget_inherited_temporaries();

// Makes SIGINT, SIGTERM and SIGHUP remove the temporaries of every open
// PendingFile (with unlink() only, which is async-signal-safe), then end the
// process by the same signal (so a shell sees status 128 + signal, 130 for
// SIGINT). A signal ignored at start (nohup, a background job) stays ignored.
// For programs (clothsim); call it once, before the first PendingFile.
void install_output_signal_cleanup();
// With it on, such a signal also says on stderr what was kept: nothing written
// yet (every file the command would replace is as it was), or the outputs it
// had already committed. A sweep's point processes say nothing (their parent
// speaks): forget_inherited_temporaries() turns it off.
void say_on_interrupt(bool on);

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
  // Writes text to tmp() (replacing it) with checked writes, fsync and close.
  // On failure removes the temporary and throws std::runtime_error naming the
  // target and the cause.
  void write(const std::string& text);
  // Throws std::runtime_error naming the target when the rename fails (the
  // temporary is then removed). The temporary must be complete and closed.
  void commit();
  // Removes the temporary now (after a write error); commit() is then an error.
  void discard();

  // "cannot write the <what> '<target>': <strerror(err)>"
  std::string write_error(int err) const;

private:
  friend void commit_together(const std::vector<PendingFile*>& files);
  friend class OutputSet;
  struct Adopt {};
  // Takes over an existing temporary (no stale cleanup: it would be one).
  PendingFile(std::string target, std::string what, std::string tmp, Adopt);
  std::string target_, what_, tmp_;
  bool done_ = false;
};

// Gathers the commits of the parts of one command into one set. While it is
// open (the innermost one on this thread), commit_together() and
// PendingFile::commit() hand their files to it instead of renaming them, so the
// parts need not know about each other; commit() then commits them all with
// commit_together(). Destroyed uncommitted (an error in a later part), it
// removes every temporary it holds, and the targets are as before.
class OutputSet {
public:
  OutputSet();
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // Closes the set, then commits what it holds as one set (see commit_together).
  void commit();
  // The innermost open set, or nullptr.
  static OutputSet* current();

  // A temporary handed from one process to another (a sweep point's trace):
  // what release() gives and adopt() takes.
  struct Handed {
    std::string target, what, tmp;
  };
  // Gives up the files uncommitted, without removing their temporaries, for a
  // process that hands them to its parent; closes the set.
  std::vector<Handed> release();
  // Takes over a temporary another process wrote for `target` (the name it got
  // from its PendingFile, TARGET.tmp.<pid>[SUFFIX]), renamed to one of this
  // process so that the stale cleanup leaves it alone. Throws
  // std::runtime_error naming the target when the name is not such a
  // temporary or the rename fails.
  void adopt(const Handed& file);

  std::size_t size() const { return files_.size(); }

private:
  friend void commit_together(const std::vector<PendingFile*>& files);
  void close();
  std::vector<std::unique_ptr<PendingFile>> files_;
  OutputSet* outer_ = nullptr;
  bool open_ = true;
};

// Renames the (complete, closed) temporaries of `files` onto their targets as
// one set: all or none (see the top of this file). Throws std::runtime_error
// naming the target that failed and the cause; every temporary is then removed
// and every target is as it was before. Two files for one target are refused
// (the second would replace the first, and the backup of the old one). With an
// OutputSet open the files are handed to it instead (see OutputSet).
void commit_together(const std::vector<PendingFile*>& files);

struct OutputText {
  std::string path, text, what;
};
// Writes each text to its path through PendingFiles: all written and checked,
// then committed together. Throws std::runtime_error naming the path and the
// cause; nothing of the set is then left (and earlier versions are kept).
void write_files_together(const std::vector<OutputText>& files);

// Removes the stale temporaries of `target` (see the top of this file): those
// named by this file's pattern whose process no longer exists.
void remove_stale_temporaries(const std::string& target);

// Writes text to path through a PendingFile. Throws std::runtime_error naming
// the path and the reason.
void write_file_atomically(const std::string& path, const std::string& text, const std::string& what = "report");

// Refuses, before anything is simulated, an output path that cannot be
// written: creates and removes a probe file beside it. Throws
// std::runtime_error naming the path and the reason.
void check_writable(const std::string& path, const std::string& what = "report");

} // namespace clothsoc::tb
