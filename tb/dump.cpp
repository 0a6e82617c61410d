#include "tb/dump.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <unistd.h>

namespace clothsoc::tb {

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

DumpWriter::DumpWriter(std::string path) : out_(std::move(path), "dump") {
  f_ = std::fopen(out_.tmp().c_str(), "w");
  if (f_ == nullptr) {
    throw std::runtime_error("cannot write the dump '" + out_.target() + "': " + std::strerror(errno));
  }
  if (std::fputs("frame,index,x,y,z,vx,vy,vz\n", f_) < 0 && err_ == 0) {
    err_ = errno;
  }
}

DumpWriter::~DumpWriter() {
  if (f_ != nullptr) {
    std::fclose(f_);
  }
}

void DumpWriter::write_frame(int frame, const kernel::State& s) {
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(s.size()) && err_ == 0; ++i) {
    // The first failed write (a full disk) is kept for commit(): the rest is not written.
    errno = 0;
    if (std::fprintf(f_, "%d,%ld,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", frame, static_cast<long>(i), double(s.x[i]),
                     double(s.y[i]), double(s.z[i]), double(s.vx[i]), double(s.vy[i]), double(s.vz[i])) < 0) {
      err_ = errno != 0 ? errno : EIO;
    }
  }
}

void DumpWriter::commit() {
  // Every byte checked: the writes (err_), the flush, the fsync and the close.
  int err = err_;
  errno = 0;
  if (err == 0 && (std::fflush(f_) != 0 || std::ferror(f_) != 0)) {
    err = errno != 0 ? errno : EIO;
  }
  if (err == 0 && ::fsync(::fileno(f_)) != 0 && errno != EINVAL && errno != EROFS) {
    err = errno;
  }
  if (std::fclose(f_) != 0 && err == 0) {
    err = errno;
  }
  f_ = nullptr;
  if (err != 0) {
    out_.discard();
    throw std::runtime_error(out_.write_error(err));
  }
  out_.commit();
}

} // namespace clothsoc::tb
