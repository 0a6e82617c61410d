#include "tb/trace.hpp"

#include <sysc/tracing/sc_vcd_trace.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unistd.h>
#include <vector>

namespace clothsoc::tb {

// Where SystemC's VCD writer puts its bytes: a file descriptor we own, every
// write checked. SystemC writes the trace with fprintf to its FILE* and
// ignores the results, and its destructor writes the last time stamp and
// fcloses the file unchecked; so its FILE* is replaced by one of fopencookie()
// that writes here and remembers the first error, and the close (by SystemC)
// fsyncs and closes the descriptor, checked too. The sink outlives the FILE*.
struct VcdSink {
  int fd = -1;
  int err = 0; // errno of the first failure
  bool closed = false;

  static ssize_t write(void* cookie, const char* buf, std::size_t size) {
    auto* sink = static_cast<VcdSink*>(cookie);
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::write(sink->fd, buf + done, size - done);
      if (n < 0) {
        if (errno == EINTR) {
          continue;
        }
        if (sink->err == 0) {
          sink->err = errno;
        }
        return done > 0 ? static_cast<ssize_t>(done) : -1;
      }
      done += static_cast<std::size_t>(n);
    }
    return static_cast<ssize_t>(done);
  }
  static int close(void* cookie) {
    auto* sink = static_cast<VcdSink*>(cookie);
    if (sink->fd >= 0) {
      if (::fsync(sink->fd) != 0 && errno != EINVAL && errno != EROFS && sink->err == 0) {
        sink->err = errno;
      }
      if (::close(sink->fd) != 0 && errno != EINTR && sink->err == 0) {
        sink->err = errno;
      }
      sink->fd = -1;
    }
    sink->closed = true;
    return 0;
  }
};

namespace {

// SystemC's VCD trace file with its FILE* replaced by one writing to a VcdSink
// (set before the file is initialized: SystemC then opens nothing itself).
class CheckedVcdTraceFile : public sc_core::vcd_trace_file {
public:
  CheckedVcdTraceFile(const std::string& base, VcdSink& sink) : sc_core::vcd_trace_file(base.c_str()) {
    cookie_io_functions_t io{};
    io.write = &VcdSink::write;
    io.close = &VcdSink::close;
    fp = ::fopencookie(&sink, "w", io);
    if (fp == nullptr) {
      sink.err = errno != 0 ? errno : ENOMEM;
    } else {
      std::setvbuf(fp, nullptr, _IOFBF, 1 << 16);
    }
  }
  // Flushes what SystemC wrote so far (the size check reads the file's size).
  void flush() {
    if (fp != nullptr) {
      std::fflush(fp);
    }
  }
};

} // namespace

std::string vcd_base(const std::string& path) {
  std::string base = path;
  if (base.size() > 4 && base.compare(base.size() - 4, 4, ".vcd") == 0) {
    base.resize(base.size() - 4);
  }
  return base;
}

TraceLevel parse_trace_level(const std::string& text) {
  if (text == "phase") {
    return TraceLevel::Phase;
  }
  if (text == "bus") {
    return TraceLevel::Bus;
  }
  if (text == "cycle") {
    return TraceLevel::Cycle;
  }
  throw std::invalid_argument("unknown trace level '" + text + "' for --vcd-level (expected phase, bus or cycle)");
}

const char* to_string(TraceLevel level) {
  switch (level) {
  case TraceLevel::Phase:
    return "phase";
  case TraceLevel::Bus:
    return "bus";
  case TraceLevel::Cycle:
    return "cycle";
  }
  return "?";
}

std::pair<sc_core::sc_time, sc_core::sc_time> parse_trace_window(const std::string& text) {
  const auto colon = text.find(':');
  const auto number = [&](const std::string& part) {
    std::size_t used = 0;
    double v = -1.0;
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (part.empty() || used != part.size() || !(v >= 0.0) || v > 1e12) {
      throw std::invalid_argument("bad --vcd-window '" + text +
                                  "' (expected FROM:TO in microseconds of simulated time, e.g. 0:500)");
    }
    return sc_core::sc_time(v, sc_core::SC_US);
  };
  if (colon == std::string::npos) {
    number("");
  }
  const sc_core::sc_time from = number(text.substr(0, colon));
  const sc_core::sc_time to = number(text.substr(colon + 1));
  if (to <= from) {
    throw std::invalid_argument("--vcd-window '" + text + "' ends before it starts");
  }
  return {from, to};
}

std::vector<std::pair<int, std::string>> phase_legend(const hls::Schedule& schedule) {
  std::set<hls::Phase> seen{hls::Phase::Idle, hls::Phase::Done};
  if (!schedule.streams()) {
    seen.insert({hls::Phase::Load, hls::Phase::Store});
  }
  // The phases of a frame do not depend on the mesh; with one iteration and a
  // collider every compute phase the design has shows.
  for (const hls::PlannedStep& step : schedule.plan(4, 1u)) {
    seen.insert(step.phase);
  }
  std::vector<std::pair<int, std::string>> legend;
  for (const hls::Phase p : seen) {
    // A streaming pass is the update, its fused iterations and their collisions at once.
    const bool pass = schedule.streams() && p == hls::Phase::Validate;
    legend.emplace_back(static_cast<int>(p), pass ? "pass" : hls::phase_name(p));
  }
  return legend;
}

std::string gtkwave_filter_file(const std::vector<std::pair<int, std::string>>& legend) {
  std::string text = "# accel.phase by name: a GTKWave translate filter (written by clothsim)\n";
  for (const auto& [code, name] : legend) {
    text += std::to_string(code) + " " + name + "\n";
  }
  return text;
}

std::string gtkwave_save_file(const std::vector<TraceGroup>& groups, const GtkwaveView& view) {
  // GTKWave's trace flags (its save-file format): 0x8 binary, 0x2 hex, 0x4
  // decimal, 0x400 signed, 0x20 right-justified, 0x2000 translated by the
  // filter file of the "^1" line before it; 0x200 a comment row, with
  // 0x800000 / 0x1000000 opening / closing a collapsible group.
  const auto flags = [](const TracedSignal& sig) -> std::string {
    if (!sig.filter.empty()) {
      return "@2024";
    }
    if (sig.format == "bin") {
      return "@28";
    }
    if (sig.format == "hex") {
      return "@22";
    }
    if (sig.format == "sdec") {
      return "@424";
    }
    return sig.format == "real" ? "@20" : "@24";
  };
  std::ostringstream os;
  os << "[*] clothsoc: the key signals of an SoC trace, grouped (written by clothsim; see traces/README.md)\n";
  if (!view.dumpfile.empty()) {
    os << "[dumpfile] \"" << view.dumpfile << "\"\n";
  }
  // GTKWave takes the dump file and the filters relative to this name's folder
  // when it sees the save file elsewhere (both relative: from the save file's own).
  if (!view.savefile.empty()) {
    os << "[savefile] \"" << view.savefile << "\"\n";
  }
  // GTKWave widens the signal pane to its longest name: asked that wide (at a
  // generous 9 px a character) the pane is what the zoom below assumes.
  std::size_t longest = 0;
  for (const TraceGroup& g : groups) {
    longest = std::max(longest, g.name.size());
    for (const TracedSignal& sig : g.signals) {
      longest = std::max(longest, sig.name.size() - sig.name.rfind('.') + 7); // the leaf and "[31:0]"
    }
  }
  const int pane = std::max(kGtkwaveSignalsWidth, static_cast<int>(9 * longest) + 40);
  // The window less the pane, the frames and the scroll bar (64 px, measured), and a margin.
  const int waves = kGtkwaveWindowWidth - pane - 64 - 36;
  os << "[timestart] 0\n[size] " << kGtkwaveWindowWidth << " " << kGtkwaveWindowHeight << "\n[pos] 0 0\n";
  if (view.end > 0) {
    // GTKWave's zoom z shows 2^-z units of time per 200 pixels: the whole run
    // in the wave area is z = -log2(200 * end / width).
    const double zoom = -std::log2(200.0 * static_cast<double>(view.end) / waves);
    // Then the primary marker and the named markers A, B, ... (-1: unset).
    os << "*" << std::fixed << std::setprecision(6) << zoom << " " << view.done_rise << " " << view.start_rise << " "
       << view.done_rise;
    for (int k = 2; k < 26; ++k) {
      os << " -1";
    }
    os << "\n";
    if (view.start_rise >= 0) {
      os << "[markername] Aap_start rises\n";
    }
    if (view.done_rise >= 0) {
      os << "[markername] Bap_done rises" << (view.latency.empty() ? "" : ": kernel latency " + view.latency) << "\n";
    }
  }
  os << "[sst_expanded] 0\n[signals_width] " << pane << "\n";
  for (const TraceGroup& g : groups) {
    os << "@800200\n-" << g.name << "\n";
    for (const TracedSignal& sig : g.signals) {
      os << flags(sig) << "\n";
      if (!sig.filter.empty()) {
        os << "^1 " << sig.filter << "\n";
      }
      os << "SystemC." << sig.name;
      if (sig.width > 1) {
        os << "[" << sig.width - 1 << ":0]";
      }
      os << "\n";
    }
    os << "@1000200\n-" << g.name << "\n";
  }
  return os.str();
}

// The first rise of the accelerator's ap_start and ap_done, for the save
// file's markers (its ports as the trace shows them).
class HandshakeMarks : public sc_core::sc_module {
public:
  HandshakeMarks(sc_core::sc_module_name name, model::Accelerator& a) : sc_core::sc_module(name), a_(a) {
    SC_METHOD(watch);
    sensitive << a.ap_start_port.value_changed_event() << a.ap_done_port.value_changed_event();
    dont_initialize();
  }
  std::optional<sc_core::sc_time> start, done;

private:
  void watch() {
    if (!start && a_.ap_start_port.read()) {
      start = sc_core::sc_time_stamp();
    }
    if (!done && a_.ap_done_port.read()) {
      done = sc_core::sc_time_stamp();
    }
  }
  model::Accelerator& a_;
};

std::string check_trace_path(const std::string& path) {
  const std::string file = vcd_base(path) + ".vcd";
  check_writable(file, "trace"); // SystemC would report it only once simulation starts
  return file;
}

// Replays the activity the AXI master and the DDR report (model/bus/activity.hpp)
// as signals at the times it happened: a loosely timed transfer is reported
// when it is issued, ahead of simulated time. Events update a shadow of the
// signals (several can land in one delta, where a signal's read() still gives
// the value before it); after each instant the shadow is written out while the
// bus detail is on (inside the window, under the size limit).
class BusActivityTrace : public sc_core::sc_module {
public:
  struct Channel {
    sc_core::sc_signal<std::uint32_t> addr;
    sc_core::sc_signal<unsigned> len;    // beats of the last burst issued
    sc_core::sc_signal<bool> valid;      // high in the cycle of each burst's address handshake
    sc_core::sc_signal<unsigned> active; // bursts issued and not yet through their last beat
    sc_core::sc_signal<std::uint32_t> bursts;
    std::uint32_t addr_now = 0, bursts_now = 0;
    unsigned len_now = 0, active_now = 0;
    bool valid_now = false;
    explicit Channel(const std::string& p)
        : addr((p + "_addr").c_str(), 0), len((p + "_len").c_str(), 0), valid((p + "_valid").c_str(), false),
          active((p + "_active").c_str(), 0), bursts((p + "_bursts").c_str(), 0) {}
    void sync() {
      addr.write(addr_now);
      len.write(len_now);
      valid.write(valid_now);
      active.write(active_now);
      bursts.write(bursts_now);
    }
  };

  Channel rd{"axi_rd"}, wr{"axi_wr"};
  sc_core::sc_signal<sc_dt::uint64> ddr_read{"ddr_read_bytes", 0}, ddr_written{"ddr_written_bytes", 0};
  std::vector<std::unique_ptr<sc_core::sc_signal<bool>>> ddr_busy;
  sc_core::sc_signal<bool> detail{"detail", false}; // high while the bus detail is recorded

  BusActivityTrace(sc_core::sc_module_name name, Soc& soc, const TraceOptions& opt, sc_core::sc_trace_file* tf,
                   std::string file)
      : sc_core::sc_module(name), cycle_(soc.accelerator.config().clock), opt_(opt), tf_(tf), file_(std::move(file)) {
    const unsigned channels = soc.ddr.config().channels;
    for (unsigned c = 0; c < channels; ++c) {
      ddr_busy.push_back(std::make_unique<sc_core::sc_signal<bool>>(("ddr_ch" + std::to_string(c)).c_str(), false));
    }
    ddr_pieces_.assign(channels, 0);
    soc.accelerator.m_axi.observe([this](const model::Activity& a) { on_burst(a); });
    soc.ddr.observe([this](const model::Activity& a) { on_ddr(a); });
    SC_THREAD(replay);
  }

  // Where the detail stopped at the size limit (SC_ZERO_TIME: it did not).
  const sc_core::sc_time& stopped_at() const { return stopped_at_; }

private:
  // Queues f for time t, taken to the first edge of the accelerator's clock at
  // or after it: the trace shows the bus on that clock (DDR pieces end between
  // edges, which the trace's time unit of one cycle cannot show).
  void at(const sc_core::sc_time& when, std::function<void()> f) {
    const sc_dt::uint64 period = cycle_.value();
    const sc_core::sc_time t = sc_core::sc_time::from_value((when.value() + period - 1) / period * period);
    const bool earlier = events_.empty() || t < events_.begin()->first;
    events_.emplace(t, std::move(f)); // equal times keep their order
    if (earlier) {
      added_.notify(sc_core::SC_ZERO_TIME);
    }
  }

  void on_burst(const model::Activity& a) {
    Channel& ch = a.write ? wr : rd;
    if (a.kind != model::Activity::Kind::AxiDone) {
      const auto addr = static_cast<std::uint32_t>(a.address);
      const unsigned beats = a.beats;
      // Lowered a cycle later; the next burst's handshake in that cycle, queued
      // after this, raises it again (no change shows).
      at(a.start, [&ch, addr, beats] {
        ch.addr_now = addr;
        ch.len_now = beats;
        ch.valid_now = true;
        ++ch.active_now;
        ++ch.bursts_now;
      });
      at(a.start + cycle_, [&ch] { ch.valid_now = false; });
    }
    if (a.kind != model::Activity::Kind::AxiIssue) {
      at(a.end, [&ch] { --ch.active_now; });
    }
  }

  void on_ddr(const model::Activity& a) {
    const unsigned c = a.channel;
    const std::uint64_t bytes = a.bytes;
    const bool write = a.write;
    at(a.start, [this, c] { ++ddr_pieces_[c]; });
    at(a.end, [this, c, bytes, write] {
      --ddr_pieces_[c];
      (write ? written_now_ : read_now_) += bytes;
    });
  }

  bool in_window(const sc_core::sc_time& t) const {
    return !opt_.window || (t >= opt_.window->first && t <= opt_.window->second);
  }

  void sync() {
    rd.sync();
    wr.sync();
    ddr_read.write(read_now_);
    ddr_written.write(written_now_);
    for (std::size_t c = 0; c < ddr_busy.size(); ++c) {
      ddr_busy[c]->write(ddr_pieces_[c] > 0);
    }
  }

  void check_size() {
    if (opt_.limit_bytes == 0 || ++syncs_ % 1024 != 0) {
      return;
    }
    static_cast<CheckedVcdTraceFile*>(tf_)->flush();
    std::error_code ec;
    const auto size = std::filesystem::file_size(file_, ec);
    if (!ec && size >= opt_.limit_bytes) {
      stopped_at_ = sc_core::sc_time_stamp();
      std::ostringstream os;
      os << "bus detail stopped at " << stopped_at_.to_seconds() * 1e6
         << " us of simulated time (--vcd-window takes microseconds): the trace reached its size limit of "
         << static_cast<double>(opt_.limit_bytes) / 1e6 << " MB (--vcd-limit; --vcd-window picks the part to see)";
      tf_->write_comment(os.str());
      SC_REPORT_WARNING("/clothsoc/tb/trace", os.str().c_str());
    }
  }

  void replay() {
    if (opt_.window && opt_.window->first > sc_core::SC_ZERO_TIME) {
      at(opt_.window->first, [] {}); // an instant to write the shadow out at
    }
    if (opt_.window) {
      at(opt_.window->second, [] {});
    }
    for (;;) {
      if (events_.empty()) {
        wait(added_);
        continue;
      }
      const sc_core::sc_time next = events_.begin()->first;
      const sc_core::sc_time now = sc_core::sc_time_stamp();
      if (next > now) {
        wait(next - now, added_);
        continue;
      }
      // Everything due now (or, never expected, already past) in one delta.
      while (!events_.empty() && events_.begin()->first <= now) {
        auto f = std::move(events_.begin()->second);
        events_.erase(events_.begin());
        f();
      }
      const bool on = in_window(now) && stopped_at_ == sc_core::SC_ZERO_TIME;
      detail.write(on);
      if (on) {
        sync();
        check_size();
      }
    }
  }

  sc_core::sc_time cycle_;
  TraceOptions opt_;
  sc_core::sc_trace_file* tf_;
  std::string file_;
  std::multimap<sc_core::sc_time, std::function<void()>> events_;
  sc_core::sc_event added_;
  std::vector<unsigned> ddr_pieces_;
  std::uint64_t read_now_ = 0, written_now_ = 0, syncs_ = 0;
  sc_core::sc_time stopped_at_ = sc_core::SC_ZERO_TIME;
};

SocTrace::SocTrace(const std::string& path, Soc& soc, const TraceOptions& opt) {
  const TraceLevel level = opt.level;
  model::Accelerator& a = soc.accelerator;
  if (level >= TraceLevel::Bus && !a.config().trace_ports) {
    throw std::invalid_argument("a " + std::string(to_string(level)) +
                                "-level trace needs the accelerator built with trace_ports");
  }
  if (level == TraceLevel::Cycle && !a.config().cycle_accurate) {
    throw std::invalid_argument("a cycle-level trace needs the cycle-stepped mode (--cycle-accurate)");
  }
  path_ = check_trace_path(path);
  // Written under a temporary name (SystemC adds the ".vcd") and renamed by commit().
  out_ = std::make_unique<PendingFile>(path_, "trace", ".vcd");
  sink_ = std::make_unique<VcdSink>();
  sink_->fd = ::open(out_->tmp().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (sink_->fd < 0) {
    throw std::runtime_error(out_->write_error(errno));
  }
  // The timescale is set on purpose: no need to say so on the terminal. And the
  // approximately timed DDR answers between clock edges (its latency and
  // bandwidth are not whole cycles), where no traced signal changes: every
  // traced writer acts on the accelerator's clock, the bus replay included.
  sc_core::sc_report_handler::set_actions("tracing timescale unit set", sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  sc_core::sc_report_handler::set_actions("current kernel time is not representable in VCD time units",
                                          sc_core::SC_DO_NOTHING);
  tf_ = new CheckedVcdTraceFile(vcd_base(out_->tmp()), *sink_);
  if (sink_->err != 0) {
    throw std::runtime_error(out_->write_error(sink_->err));
  }
  try {
    setup(soc, opt);
  } catch (...) {
    sc_core::sc_close_vcd_trace_file(tf_); // its FILE* writes to sink_, which goes with this
    tf_ = nullptr;
    throw;
  }
}

void SocTrace::setup(Soc& soc, const TraceOptions& opt) {
  const TraceLevel level = opt.level;
  model::Accelerator& a = soc.accelerator;
  // One step of the time axis is one cycle of the paper's 10 ns clock when the
  // accelerator runs on it; any other clock gets 1 ps steps. GTKWave counts in
  // the timescale's unit without its multiplier.
  cycle_ = a.config().clock;
  if (cycle_ == sc_core::sc_time(10, sc_core::SC_NS)) {
    tf_->set_time_unit(10, sc_core::SC_NS);
    step_ = sc_core::sc_time(10, sc_core::SC_NS);
    unit_ = sc_core::sc_time(1, sc_core::SC_NS);
  } else {
    tf_->set_time_unit(1, sc_core::SC_PS);
    step_ = unit_ = sc_core::sc_time(1, sc_core::SC_PS);
  }
  marks_ = std::make_unique<HandshakeMarks>("handshake_marks", a);
  // The save file and its filter name each other and the trace by file name:
  // all three sit in one folder.
  const std::string base = vcd_base(path_);
  const std::string filter = std::filesystem::path(base).filename().string() + ".phases.txt";
  // Dots make the VCD's scopes (GTKWave shows them as a tree); each signal also
  // goes into its group of the GTKWave save file written beside the trace.
  const auto trace = [&](const auto& signal, const std::string& name, const std::string& group, int width,
                         const char* format, const std::string& translate = "") {
    sc_core::sc_trace(tf_, signal, name);
    if (groups_.empty() || groups_.back().name != group) {
      groups_.push_back({group, {}});
    }
    groups_.back().signals.push_back({name, width, format, translate});
  };
  trace(a.ap_start_port, "accel.ap_start", "ap_ctrl handshake", 1, "bin");
  trace(a.ap_done_port, "accel.ap_done", "ap_ctrl handshake", 1, "bin");
  trace(a.ap_idle_port, "accel.ap_idle", "ap_ctrl handshake", 1, "bin");
  trace(a.ap_ready_port, "accel.ap_ready", "ap_ctrl handshake", 1, "bin");
  trace(soc.irq, "accel.interrupt", "ap_ctrl handshake", 1, "bin");
  const std::vector<std::pair<int, std::string>> legend = phase_legend(a.schedule());
  // The legend is the filter's (the phase trace shows names), not the title's:
  // a long title widens the signal pane and narrows the waves.
  const std::string machine = "state machine (phase by name)";
  trace(a.phase_code, "accel.phase", machine, 32, "dec", filter);
  trace(a.iteration, "accel.iteration", machine, 32, "sdec");
  if (a.schedule().datapath().textbook) {
    trace(a.substep, "accel.substep", machine, 32, "sdec");
  }
  trace(a.bytes_moved, "accel.axi_bytes_moved", machine, 64, "dec");
  for (std::size_t k = 0; k < a.pe_busy.size(); ++k) {
    trace(*a.pe_busy[k], "accel.pe" + std::to_string(k) + "_busy", "processing elements (busy)", 1, "bin");
  }
  if (level != TraceLevel::Phase) {
    bus_ = std::make_unique<BusActivityTrace>("bus_trace", soc, opt, tf_, out_->tmp());
    for (auto* ch : {&bus_->rd, &bus_->wr}) {
      const bool rd = ch == &bus_->rd;
      const std::string p = rd ? "axi.read." : "axi.write.";
      const char* g = rd ? "AXI read channel (m_axi)" : "AXI write channel (m_axi)";
      trace(ch->valid, p + "valid", g, 1, "bin");
      trace(ch->addr, p + "addr", g, 32, "hex");
      trace(ch->len, p + "len", g, 32, "dec");
      trace(ch->active, p + "active", g, 32, "dec");
      trace(ch->bursts, p + "bursts", g, 32, "dec");
    }
    trace(bus_->ddr_read, "ddr.read_bytes", "DDR", 64, "dec");
    trace(bus_->ddr_written, "ddr.written_bytes", "DDR", 64, "dec");
    for (std::size_t c = 0; c < bus_->ddr_busy.size(); ++c) {
      trace(*bus_->ddr_busy[c], "ddr.ch" + std::to_string(c) + "_busy", "DDR", 1, "bin");
    }
    // A streaming design's only buffers are its stages' line buffers: their
    // ports are the stages at work (a pass with fewer iterations than stages
    // leaves the last ones idle).
    const char* buffers =
        a.schedule().streams() ? "pipeline stages (line buffer ports)" : "busy BRAM/URAM ports per buffer";
    for (std::size_t k = 0; k < a.ports_busy.size(); ++k) {
      trace(*a.ports_busy[k], "bram." + a.port_buffers()[k], buffers, 0, "real");
    }
    trace(bus_->detail, "trace.bus_detail", "trace", 1, "bin");
  }
  // The filter is known now; the save file is written by commit(), when the
  // run's end and markers are; all move into place with the trace.
  filter_ = std::make_unique<PendingFile>(base + ".phases.txt", "GTKWave phase filter");
  filter_->write(gtkwave_filter_file(legend));
  gtkw_ = std::make_unique<PendingFile>(base + ".gtkw", "GTKWave save file");
}

void SocTrace::commit() {
  // The run's end: where SystemC's last time stamp goes when it closes the trace.
  const sc_core::sc_time end = sc_core::sc_time_stamp();
  if (tf_ != nullptr) {
    sc_core::sc_close_vcd_trace_file(tf_); // writes the last time stamp, then closes the sink
    tf_ = nullptr;
  }
  if (!sink_->closed && sink_->err == 0) {
    sink_->err = EIO; // never expected: SystemC did not close its file
  }
  if (sink_->err != 0) {
    out_->discard();
    gtkw_->discard();
    filter_->discard();
    throw std::runtime_error(out_->write_error(sink_->err));
  }
  // As the trace has them: whole steps, in GTKWave's unit.
  const auto units = [&](const sc_core::sc_time& t) {
    return static_cast<std::int64_t>(t.value() / step_.value() * (step_.value() / unit_.value()));
  };
  GtkwaveView view;
  view.dumpfile = std::filesystem::path(path_).filename().string();
  view.savefile = std::filesystem::path(gtkw_->target()).filename().string();
  view.end = static_cast<std::uint64_t>(units(end));
  if (marks_->start) {
    view.start_rise = units(*marks_->start);
  }
  if (marks_->done) {
    view.done_rise = units(*marks_->done);
  }
  if (marks_->start && marks_->done && *marks_->done >= *marks_->start) {
    view.latency = std::to_string((*marks_->done - *marks_->start).value() / cycle_.value()) + " cycles";
  }
  gtkw_->write(gtkwave_save_file(groups_, view));
  // The trace, its save file and the save file's filter together: all or none.
  commit_together({out_.get(), gtkw_.get(), filter_.get()});
}

SocTrace::~SocTrace() {
  if (tf_ != nullptr) {
    sc_core::sc_close_vcd_trace_file(tf_); // uncommitted: out_ removes it
  }
  if (sink_ && sink_->fd >= 0) {
    ::close(sink_->fd); // the trace file was never created
  }
}

} // namespace clothsoc::tb
