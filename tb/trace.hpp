// VCD traces of an SoC run (sc_trace; the signals and the phase legend are in
// traces/README.md, the GTKWave save file traces/clothsoc.gtkw groups them).
// Three levels, each with everything of the one before:
//   phase  the accelerator's ap_ctrl handshake, the interrupt, the state
//          machine's phase and iteration, the bytes its AXI port moved;
//   bus    every AXI burst (address, length, a pulse for its address
//          handshake, busy until its last beat) on the read and the write
//          channel, DDR traffic (bytes read and written, each channel busy),
//          the busy ports of every on-chip buffer (the running loop's rate);
//   cycle  the busy ports cycle by cycle (needs the cycle-stepped mode).
// No per-vertex signals: the size grows with the bursts and the phases (the
// bus detail can be limited to a window of time and stops at a size limit,
// 100 MB by default). With no trace requested nothing is observed or recorded.
//
// Phase codes (signal "accel.phase", hls::Phase): 0 idle, 1 load (copy in), 2
// update, 3 validate, 4 collision, 5 store (copy out), 6 done; a design shows
// only those it goes through (phase_legend), a streaming one 3 for each pass.
#pragma once

#include "tb/output.hpp"
#include "tb/soc.hpp"

#include <systemc>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace clothsoc::tb {

enum class TraceLevel { Phase = 0, Bus = 1, Cycle = 2 };

// "phase", "bus" or "cycle"; throws std::invalid_argument naming the choices.
TraceLevel parse_trace_level(const std::string& text);
const char* to_string(TraceLevel level);

// Checks that the trace file for `path` (".vcd" added when missing) can be
// written, before anything is simulated; returns the file's path. Throws
// std::runtime_error naming the path.
std::string check_trace_path(const std::string& path);

struct TraceOptions {
  TraceLevel level = TraceLevel::Bus;
  // The bus detail (AXI, DDR) only inside [first, second] of simulated time;
  // the handshake, phase and port signals are traced throughout.
  std::optional<std::pair<sc_core::sc_time, sc_core::sc_time>> window;
  // The bus detail stops (with a warning and a comment in the trace) once the
  // file reaches this size; 0: no limit.
  std::uint64_t limit_bytes = 100'000'000;
};

// "FROM:TO" in microseconds of simulated time (e.g. "0:500"); throws
// std::invalid_argument naming what is wrong.
std::pair<sc_core::sc_time, sc_core::sc_time> parse_trace_window(const std::string& text);

struct TracedSignal {
  std::string name;   // as traced ("accel.ap_start"); the VCD's scopes follow the dots
  int width = 1;      // bits; 0 for a real
  std::string format; // bin, hex, dec, sdec or real
  std::string filter; // a GTKWave translate filter file showing its values by name, or empty
};
struct TraceGroup {
  std::string name;
  std::vector<TracedSignal> signals;
};

// A trace's path without its ".vcd" (the save file is BASE.gtkw).
std::string vcd_base(const std::string& path);

// The phase codes a design's state machine goes through, with their names.
std::vector<std::pair<int, std::string>> phase_legend(const hls::Schedule& schedule);
// A GTKWave translate filter file: a "code name" line per entry.
std::string gtkwave_filter_file(const std::vector<std::pair<int, std::string>>& legend);

// What a save file opens on. Times are in GTKWave's unit for the trace (the
// timescale's: ns for 10 ns, ps for 1 ps).
struct GtkwaveView {
  // File names relative to the save file's folder; with `savefile` set GTKWave
  // resolves `dumpfile` and the filters from the folder the save file is in, so
  // the files can be copied elsewhere together. Empty dumpfile: none named.
  std::string dumpfile, savefile;
  std::uint64_t end = 0; // the run's end: the window is fitted to [0, end]
  // The first rise of ap_start and of ap_done (named markers, the primary on
  // ap_done), or -1; `latency` goes into the ap_done marker's name.
  std::int64_t start_rise = -1, done_rise = -1;
  std::string latency;
};
// A save file's window (GTKWave's [size]) and its narrowest signal pane; the
// zoom fits the run into the rest.
constexpr int kGtkwaveWindowWidth = 1600, kGtkwaveWindowHeight = 900, kGtkwaveSignalsWidth = 300;
// A GTKWave save file showing the groups (collapsible, in order) as `view` says.
std::string gtkwave_save_file(const std::vector<TraceGroup>& groups, const GtkwaveView& view);

class BusActivityTrace;
class HandshakeMarks;
struct VcdSink;

class SocTrace {
public:
  // Traces `soc` at `level` into path (".vcd" added when missing). For the bus
  // and cycle levels the accelerator must have been built with trace_ports (and
  // cycle_accurate for cycle): std::invalid_argument otherwise. Call during
  // elaboration, before sc_start.
  SocTrace(const std::string& path, Soc& soc, const TraceOptions& opt);
  ~SocTrace();
  SocTrace(const SocTrace&) = delete;
  SocTrace& operator=(const SocTrace&) = delete;
  const std::string& path() const { return path_; }
  // Closes the trace and moves it, its GTKWave save file (the same path with
  // .gtkw) and the save file's phase filter (.phases.txt) into place together
  // (the save file fitted to the run's end and marking the first ap_start and
  // ap_done, known by then); destroyed without it, all are removed. Every
  // byte SystemC wrote is checked (its FILE* writes through a descriptor of
  // ours): a failed write (a full disk) throws std::runtime_error naming the
  // path and the cause, and leaves none of the files.
  void commit();

private:
  void setup(Soc& soc, const TraceOptions& opt);
  std::string path_;
  std::unique_ptr<PendingFile> out_, gtkw_, filter_;
  sc_core::sc_time step_, unit_; // the trace's time step (10 ns or 1 ps) and GTKWave's unit (1 ns or 1 ps)
  sc_core::sc_time cycle_;
  std::unique_ptr<HandshakeMarks> marks_;
  std::unique_ptr<VcdSink> sink_; // declared before tf_'s users: outlives the FILE* SystemC closes
  std::vector<TraceGroup> groups_;
  sc_core::sc_trace_file* tf_ = nullptr;
  std::unique_ptr<BusActivityTrace> bus_;
};

} // namespace clothsoc::tb
