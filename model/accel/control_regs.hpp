// The accelerator's AXI4-Lite control interface: 32-bit registers in the Vitis
// HLS layout, and the interrupt line. The offsets and bits are register_map.hpp
// (what the host's driver sees); this is the register file's behaviour.
//
//   0x00 CTRL   bit0 ap_start (R/W; reads 1 until the kernel takes it), bit1 ap_done
//               (RO, clear on read), bit2 ap_idle (RO), bit3 ap_ready (RO, clear on
//               read), bit7 auto_restart (R/W)
//   0x04 GIE    bit0 global interrupt enable
//   0x08 IER    bit0 done, bit1 ready
//   0x0C ISR    bit0 done, bit1 ready; writing 1 toggles a bit
//   0x10/0x14   vertices_in  (64-bit pointer, low/high word; 0x18 reserved)
//   0x1C/0x20   vertices_out (64-bit pointer, low/high word; 0x24 reserved)
//   0x28 resolution N        0x30 time_step (float bits)   0x38 iterations
//   0x40 bias (float bits)   0x48 constraint_two (float)   0x50 constraint_dia (float)
//   0x58 range (vertex count, must be N*N)
//   (each argument is followed by a reserved word, as Vitis lays them out)
//   0x60 ERROR  project extension, RO: the error bits (kErr*) of the last start,
//               sticky until the next accepted start; register-access errors are
//               added as they happen
//   0x64/0x68   CYCLES project extension, RO: kernel cycles of the last run (low/high)
//   0x6C FLAGS  project extension, an argument: bit0 no collider (skip the
//               collision stage), bit1 cull (skip an iteration's collision when
//               no vertex is inside); 0 is the paper's kernel
//   0x70 TOLERANCE project extension, an argument (float bits): end the solve
//               after an iteration whose largest position change is below it; 0: off
//   0x74 SLEEP_SPEED project extension, an argument (float bits): a vertex that
//               moved less than SLEEP_SPEED * time_step in each of its last
//               SLEEP_STEPS frames skips the next frame's update; 0: off
//   0x78 SLEEP_STEPS project extension, an argument: 1..255 when SLEEP_SPEED > 0
//   0x7C..0xC4  the textbook datapath's arguments (project extension; all 0 is
//               the paper's frame): MODEL (bit0 textbook, [2:1] order, [4:3]
//               rsqrt, bit5 sphere, bit6 plane, bit7 pins, bit8 no zero-length
//               guard, bit9 damping per frame), SUBSTEPS, GRAVITY x/y/z, DAMPING,
//               COMPLIANCE stretch/shear/bend, SPHERE x/y/z/radius, PLANE
//               normal x/y/z/offset (floats), PINS (64-bit pointer to the pin
//               bitmap). register_map.hpp has the bits; docs/soc.md the meaning.
//
// Access rules (TLM responses): a length or streaming width other than 4 ->
// TLM_BURST_ERROR_RESPONSE; byte enables -> TLM_BYTE_ENABLE_ERROR_RESPONSE; an
// unaligned address or one past 0xC4 -> TLM_ADDRESS_ERROR_RESPONSE; a write to a
// read-only or reserved word, or ap_start written while the kernel is busy ->
// TLM_COMMAND_ERROR_RESPONSE. Each of these also sets kErrRegisterAccess (or
// kErrStartWhileBusy) in ERROR. Every access is annotated with the AXI4-Lite
// access latency.
//
// Details the map above leaves open (Vitis semantics where it has them):
// - "Busy" means the kernel took a start and has not finished (ap_idle = 0). A
//   write of ap_start = 1 while busy is refused as a whole (auto_restart is not
//   changed either); one while a start is already pending is accepted and does
//   nothing more. Writing ap_start = 0 never cancels a pending start.
// - Bits 1-3 (and 4-6, 8-31) of a CTRL write are ignored, with an OK response.
// - Reading a reserved word returns 0 (OK); only writing one is an error.
// - ISR bits are set only for the events IER enables; the line is GIE && ISR != 0,
//   so toggling an ISR bit to 1 by hand raises it too, as in Vitis.
// - Timing (loosely timed): the register state changes when b_transport is called;
//   what the rest of the model sees of a write (the start event, the interrupt
//   line) happens at the access's completion time, sc_time_stamp() + the annotated
//   delay (the incoming delay plus the access latency). finish() and take_start()
//   act at the current time (the line moves a delta cycle later).
// - The kernel's loop: `if (!start_pending()) wait(start_event()); take_start();
//   ...; finish(...)`. take_start() without a pending start, or finish() without a
//   run, is reported with SC_REPORT_ERROR.
// - transport_dbg reads whole aligned words without clearing anything; a debug
//   write stores argument words only (no start, no toggle) and stops at the first
//   other word. It returns the bytes transferred. peek() of an offset outside the
//   map (or unaligned) is reported with SC_REPORT_ERROR and returns 0.
// - A legal TLM_IGNORE_COMMAND access is answered OK and changes nothing.
#pragma once

#include "model/accel/register_map.hpp"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_target_socket.h>

#include <cstdint>
#include <deque>
#include <utility>

namespace clothsoc::model {

// The arguments as the kernel latches them at ap_start.
struct KernelArgs {
  std::uint64_t vertices_in = 0;
  std::uint64_t vertices_out = 0;
  std::uint32_t resolution = 0;
  float time_step = 0.0f;
  std::uint32_t iterations = 0;
  float bias = 0.0f;
  float constraint_two = 0.0f;
  float constraint_dia = 0.0f;
  std::uint32_t range = 0;
  std::uint32_t flags = 0;  // reg::kFlag*
  float tolerance = 0.0f;   // early exit; 0: off
  float sleep_speed = 0.0f; // sleeping; 0: off
  std::uint32_t sleep_steps = 0;
  // The textbook datapath (reg::kModel*; 0: the paper's frame, the rest unused).
  std::uint32_t model = 0;
  std::uint32_t substeps = 0;
  float gravity[3] = {0.0f, 0.0f, 0.0f};
  float damping = 0.0f;
  float compliance[3] = {0.0f, 0.0f, 0.0f};   // stretch, shear, bend (m/N)
  float sphere[4] = {0.0f, 0.0f, 0.0f, 0.0f}; // centre, radius
  float plane[4] = {0.0f, 0.0f, 0.0f, 0.0f};  // normal, offset
  std::uint64_t pins = 0;                     // the pin bitmap's address
  bool textbook() const { return (model & reg::kModelTextbook) != 0; }
};

class ControlRegs : public sc_core::sc_module {
public:
  tlm_utils::simple_target_socket<ControlRegs> socket;
  sc_core::sc_out<bool> interrupt;

  ControlRegs(sc_core::sc_module_name name, sc_core::sc_time access_latency);

  // ---- the kernel's side
  // Notified when the host sets ap_start while the kernel is idle (at the write's
  // completion time).
  const sc_core::sc_event& start_event() const { return start_event_; }
  // ap_start is set and has taken effect (its write has completed).
  bool start_pending() const;
  // The kernel takes the start: ap_start and ap_idle clear, ap_ready sets (ISR
  // ready if enabled), ERROR clears; returns the latched arguments.
  KernelArgs take_start();
  // The kernel is done: ap_done and ap_idle set, ISR done, ERROR |= error_bits,
  // CYCLES = cycles; the interrupt rises if GIE and IER allow. With
  // auto_restart set, ap_start is set again (the start event fires).
  void finish(std::uint32_t error_bits, std::uint64_t cycles);
  bool auto_restart() const;
  std::uint32_t error_bits() const { return error_; }
  std::uint32_t peek(std::uint32_t offset) const; // no side effects (for tests and the testbench's trace)

private:
  void b_transport(tlm::tlm_generic_payload& p, sc_core::sc_time& delay);
  unsigned transport_dbg(tlm::tlm_generic_payload& p);
  // `effect_delay`: from now until the access completes (when a write's start
  // event and interrupt change take effect).
  tlm::tlm_response_status access(tlm::tlm_command cmd, std::uint32_t offset, std::uint32_t& value, bool debug,
                                  const sc_core::sc_time& effect_delay);
  std::uint32_t read_word(std::uint32_t offset) const; // the value a read returns, without side effects
  std::uint32_t ctrl_value() const;
  // Schedules the line's new level (GIE && ISR != 0) at now + delay (never before
  // a level already scheduled), when it differs from the last scheduled one.
  void update_interrupt(const sc_core::sc_time& delay);
  void drive_interrupt(); // SC_METHOD: puts due levels of irq_schedule_ on the line

  sc_core::sc_time latency_;
  std::uint32_t words_[reg::kSize / 4] = {};
  bool start_ = false, done_ = false, idle_ = true, ready_ = false, auto_restart_ = false;
  sc_core::sc_time start_at_; // when the pending start takes effect (the kernel may take it)
  std::uint32_t gie_ = 0, ier_ = 0, isr_ = 0, error_ = 0;
  std::uint64_t cycles_ = 0;
  sc_core::sc_event start_event_;
  sc_core::sc_event irq_changed_;
  bool irq_level_ = false;                                     // the level last scheduled
  bool irq_line_ = false;                                      // the level on the line now
  std::deque<std::pair<sc_core::sc_time, bool>> irq_schedule_; // pending (absolute time, level), in time order
};

} // namespace clothsoc::model
