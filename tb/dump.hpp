// The frame dump: CSV with the header frame,index,x,y,z,vx,vy,vz, one row per
// vertex for each listed frame, numbers as %.9g (which round-trips a float).
// Written through a PendingFile (tb/output.hpp) renamed into place by commit(),
// so an interrupted or failed run leaves no half-written dump.
#pragma once

#include "kernel/state.hpp"
#include "tb/output.hpp"

#include <cstdio>
#include <set>
#include <string>

namespace clothsoc::tb {

// Parses "1,10,100" into frame numbers (>= 0). Throws std::invalid_argument
// naming the bad entry.
std::set<int> parse_frame_list(const std::string& list);

// Throws std::invalid_argument when a listed frame lies beyond a run of `frames`.
void check_dump_frames(const std::set<int>& dump_frames, int frames);

class DumpWriter {
public:
  // Opens the temporary file now, so an unwritable path is refused before any
  // simulation. Throws std::runtime_error naming the path and the reason.
  explicit DumpWriter(std::string path);
  ~DumpWriter();
  DumpWriter(const DumpWriter&) = delete;
  DumpWriter& operator=(const DumpWriter&) = delete;

  void write_frame(int frame, const kernel::State& s);
  // Flushes, fsyncs, closes and renames the temporary file onto the target
  // path; any write that failed (a full disk) makes it throw
  // std::runtime_error naming the path and the cause, leaving no file.
  void commit();

  const std::string& path() const { return out_.target(); }

private:
  PendingFile out_;
  std::FILE* f_ = nullptr;
  int err_ = 0; // errno of the first failed write
};

} // namespace clothsoc::tb
