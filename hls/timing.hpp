// The timing framework: a kernel variant declares its structure (pipelined
// loops with trip counts, the operations of one iteration as a dataflow graph,
// the accesses per array and the ports that serve them, loop-carried
// recurrences), and this derives cycles the way Vitis HLS schedules them:
//
//   IL  = the longest path through the iteration's dataflow graph, each
//         operation taking its latency from the operator table;
//   II  = max(the requested II, ceil(accesses / ports) for every array,
//         ceil(recurrence latency / dependence distance) for every recurrence);
//   cycles = II * (TC - 1) + max(IL - 1, 1), plus 2 for an outlined instance;
//   DSP = sum over operation kinds of ceil(count / II) * DSP per operator
//         (an operator is shared by the iterations an II leaves it idle).
//
// The operator table and the clock are parameters, so a user can ask "what if
// fdiv took 12 cycles" (clothsim --op fdiv=12).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace clothsoc::hls {

struct OpSpec {
  unsigned latency = 0; // cycles
  unsigned dsp = 0;     // DSP slices per operator instance
  unsigned lut = 0;     // rough fabric cost per instance
  unsigned ff = 0;
};

class OperatorTable {
public:
  // Vitis HLS at 10 ns on UltraScale+ (shared/spec/hls-timing.md): fadd/fsub 3
  // (2 DSP), fmul 2 (3 DSP), fdiv 8, fsqrt 7, frsqrt 9, fcmp 1, sitofp 3; a BRAM
  // load 2 (internal), a store 1, a select 1; an interface read (load_if) 1; the
  // write-to-read turnaround of a BRAM (raw) 1.
  static OperatorTable vitis_ultrascale_plus();

  const OpSpec& at(const std::string& op) const; // throws std::invalid_argument for an unknown op
  void set_latency(const std::string& op, unsigned latency);
  // Parses "fdiv=12"; throws std::invalid_argument naming what is wrong.
  void apply_override(const std::string& assignment);
  const std::map<std::string, OpSpec>& ops() const { return ops_; }

private:
  std::map<std::string, OpSpec> ops_;
};

// The operations of one loop iteration and their dependences.
class Dataflow {
public:
  // Adds an operation that starts when all of `after` are done; returns its id.
  int add(const std::string& op, std::vector<int> after = {});
  // Adds `count` independent copies of op (e.g. the x, y, z lanes); returns their ids.
  std::vector<int> lanes(const std::string& op, int count, std::vector<int> after = {});
  // The longest path (sum of latencies) from any source to any sink.
  unsigned latency(const OperatorTable& t) const;
  std::map<std::string, unsigned> op_counts() const;
  bool empty() const { return nodes_.empty(); }

private:
  struct Node {
    std::string op;
    std::vector<int> after;
  };
  std::vector<Node> nodes_;
};

struct ArrayUse {
  std::string array;
  unsigned accesses; // per iteration, reads and writes
  unsigned ports;    // ports serving the array (2 per bank)
  // The on-chip buffers (BufferSpec names) whose ports these accesses take, each
  // `accesses` per iteration; empty for a port of the memory interface. Only
  // traced (busy ports per buffer), never timed.
  std::vector<std::string> buffers = {};
};

struct Recurrence {
  std::string why;
  Dataflow chain;        // the operations on the loop-carried path
  unsigned distance = 1; // iterations between the write and the read
};

// What a loop does in a frame. The framework, the accelerator and the reports
// decide by role, never by a loop's name (names are labels: "validate.relax3").
enum class LoopRole : std::uint8_t {
  Other,
  CopyIn,     // the vertices from the memory interface into the buffers
  Update,     // the integration
  Prologue,   // once per frame before the iterations (the paper's memcpy)
  Relax,      // constraint projections of one iteration
  Seam,       // projections across processing elements' strips
  Bounds,     // the culling test before a collision loop
  Collision,  // a collision loop of its own (left out or culled with the scene)
  CopyOut,    // the buffers back to the memory interface
  StreamPass, // a streaming design's pass: the mesh read, fused iterations, written
};

struct LoopSpec {
  std::string name;
  LoopRole role = LoopRole::Other;
  std::uint64_t trips = 0;
  unsigned min_ii = 1;        // the pipeline pragma's II
  Dataflow body;              // one iteration
  unsigned extra_latency = 0; // cycles of the iteration not in `body` (e.g. an interface's fixed delay)
  std::vector<ArrayUse> arrays;
  std::vector<Recurrence> recurrences;
  bool instance = true; // an outlined *_Pipeline_* instance: +2 cycles
  // Loops with the same non-empty unit run on one set of operators (one
  // processing element stepping through several ranges); resources count it once.
  std::string unit;
  unsigned copies = 1; // identical hardware running in parallel (processing elements)
};

struct LoopTiming {
  std::string name;
  std::string unit;
  std::uint64_t trips = 0;
  unsigned ii = 1;
  unsigned il = 0;
  std::uint64_t cycles = 0;
  std::string ii_bound; // what sets the II: "pragma", "ports of ARRAY", "recurrence: WHY"
  unsigned dsp = 0;
  unsigned lut = 0;
  unsigned ff = 0;
};

LoopTiming time_loop(const LoopSpec& loop, const OperatorTable& ops);

// The ports of each on-chip buffer the loop keeps busy on average while it runs
// at initiation interval ii: accesses x copies / ii per buffer, summed over the
// loop's ArrayUses, in the order the buffers first appear.
std::vector<std::pair<std::string, double>> buffer_ports_busy(const LoopSpec& loop, unsigned ii);

// Vitis's rule for one pipelined loop (UG1399; the spec's example: tc 1024, il 7,
// ii 1 gives 1029 cycles in a 1031-cycle instance); tc = 0 costs nothing.
std::uint64_t pipelined_cycles(std::uint64_t tc, std::uint64_t ii, std::uint64_t il);

} // namespace clothsoc::hls
