#include "model/accel/control_regs.hpp"

#include <bit>
#include <cstring>
#include <sstream>

namespace clothsoc::model {

namespace {

constexpr const char* kMsgType = "/clothsoc/model/control_regs";

// The argument words (read/write storage, latched at take_start).
bool is_arg_word(std::uint64_t offset) {
  switch (offset) {
  case reg::kVerticesInLo:
  case reg::kVerticesInHi:
  case reg::kVerticesOutLo:
  case reg::kVerticesOutHi:
  case reg::kResolution:
  case reg::kTimeStep:
  case reg::kIterations:
  case reg::kBias:
  case reg::kConstraintTwo:
  case reg::kConstraintDia:
  case reg::kRange:
  case reg::kFlags:
  case reg::kTolerance:
  case reg::kSleepSpeed:
  case reg::kSleepSteps:
    return true;
  default:
    return offset >= reg::kModel && offset < reg::kSize && offset % 4 == 0; // the textbook words, all arguments
  }
}

bool in_map(std::uint64_t offset) {
  return offset % 4 == 0 && offset < reg::kSize;
}

} // namespace

ControlRegs::ControlRegs(sc_core::sc_module_name name, sc_core::sc_time access_latency)
    : sc_core::sc_module(name), socket("socket"), interrupt("interrupt"), latency_(access_latency) {
  socket.register_b_transport(this, &ControlRegs::b_transport);
  socket.register_transport_dbg(this, &ControlRegs::transport_dbg);
  // Runs once at initialisation (drives the line low), then whenever a scheduled
  // level falls due.
  SC_METHOD(drive_interrupt);
  sensitive << irq_changed_;
}

bool ControlRegs::start_pending() const {
  return start_ && sc_core::sc_time_stamp() >= start_at_;
}

bool ControlRegs::auto_restart() const {
  return auto_restart_;
}

KernelArgs ControlRegs::take_start() {
  if (!start_pending() || !idle_) {
    SC_REPORT_ERROR(kMsgType, !idle_   ? "take_start() while the kernel is still running"
                              : start_ ? "take_start() before the ap_start write has completed"
                                       : "take_start() without a pending ap_start");
    return {};
  }
  start_ = false;
  idle_ = false;
  ready_ = true;
  if (ier_ & reg::kIrqReady) {
    isr_ |= reg::kIrqReady;
  }
  error_ = 0;
  update_interrupt(sc_core::SC_ZERO_TIME);

  const auto word = [this](std::uint32_t offset) { return words_[offset / 4]; };
  const auto pointer = [&](std::uint32_t lo, std::uint32_t hi) {
    return (static_cast<std::uint64_t>(word(hi)) << 32) | word(lo);
  };
  KernelArgs a;
  a.vertices_in = pointer(reg::kVerticesInLo, reg::kVerticesInHi);
  a.vertices_out = pointer(reg::kVerticesOutLo, reg::kVerticesOutHi);
  a.resolution = word(reg::kResolution);
  a.time_step = std::bit_cast<float>(word(reg::kTimeStep));
  a.iterations = word(reg::kIterations);
  a.bias = std::bit_cast<float>(word(reg::kBias));
  a.constraint_two = std::bit_cast<float>(word(reg::kConstraintTwo));
  a.constraint_dia = std::bit_cast<float>(word(reg::kConstraintDia));
  a.range = word(reg::kRange);
  a.flags = word(reg::kFlags);
  a.tolerance = std::bit_cast<float>(word(reg::kTolerance));
  a.sleep_speed = std::bit_cast<float>(word(reg::kSleepSpeed));
  a.sleep_steps = word(reg::kSleepSteps);
  const auto real = [&](std::uint32_t offset) { return std::bit_cast<float>(word(offset)); };
  a.model = word(reg::kModel);
  a.substeps = word(reg::kSubsteps);
  for (std::uint32_t k = 0; k < 3; ++k) {
    a.gravity[k] = real(reg::kGravityX + 4 * k);
    a.compliance[k] = real(reg::kComplianceStretch + 4 * k);
  }
  a.damping = real(reg::kDamping);
  for (std::uint32_t k = 0; k < 4; ++k) {
    a.sphere[k] = real(reg::kSphereX + 4 * k);
    a.plane[k] = real(reg::kPlaneX + 4 * k);
  }
  a.pins = pointer(reg::kPinsLo, reg::kPinsHi);
  return a;
}

void ControlRegs::finish(std::uint32_t error_bits, std::uint64_t cycles) {
  if (idle_) {
    SC_REPORT_ERROR(kMsgType, "finish() without a run (the kernel is idle)");
    return;
  }
  done_ = true;
  idle_ = true;
  if (ier_ & reg::kIrqDone) {
    isr_ |= reg::kIrqDone;
  }
  error_ |= error_bits;
  cycles_ = cycles;
  update_interrupt(sc_core::SC_ZERO_TIME);
  if (auto_restart_ && !start_) {
    start_ = true;
    start_at_ = sc_core::sc_time_stamp();
    start_event_.notify(sc_core::SC_ZERO_TIME); // a delta later, so a kernel that waits right after finish() sees it
  }
}

std::uint32_t ControlRegs::peek(std::uint32_t offset) const {
  if (!in_map(offset)) {
    std::ostringstream os;
    os << "peek(0x" << std::hex << offset << "): not a register offset (aligned, below 0x" << reg::kSize << ")";
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
    return 0;
  }
  return read_word(offset);
}

std::uint32_t ControlRegs::ctrl_value() const {
  std::uint32_t v = 0;
  if (start_) {
    v |= reg::kApStart;
  }
  if (done_) {
    v |= reg::kApDone;
  }
  if (idle_) {
    v |= reg::kApIdle;
  }
  if (ready_) {
    v |= reg::kApReady;
  }
  if (auto_restart_) {
    v |= reg::kAutoRestart;
  }
  return v;
}

std::uint32_t ControlRegs::read_word(std::uint32_t offset) const {
  switch (offset) {
  case reg::kCtrl:
    return ctrl_value();
  case reg::kGie:
    return gie_;
  case reg::kIer:
    return ier_;
  case reg::kIsr:
    return isr_;
  case reg::kError:
    return error_;
  case reg::kCyclesLo:
    return static_cast<std::uint32_t>(cycles_);
  case reg::kCyclesHi:
    return static_cast<std::uint32_t>(cycles_ >> 32);
  default:
    return is_arg_word(offset) ? words_[offset / 4] : 0; // reserved words read 0
  }
}

tlm::tlm_response_status ControlRegs::access(tlm::tlm_command cmd, std::uint32_t offset, std::uint32_t& value,
                                             bool debug, const sc_core::sc_time& effect_delay) {
  if (cmd == tlm::TLM_READ_COMMAND) {
    value = read_word(offset);
    if (!debug && offset == reg::kCtrl) { // ap_done and ap_ready clear on read
      done_ = false;
      ready_ = false;
    }
    return tlm::TLM_OK_RESPONSE;
  }
  if (cmd != tlm::TLM_WRITE_COMMAND) {
    return tlm::TLM_OK_RESPONSE;
  }
  if (debug) { // plain storage only: nothing starts, toggles or clears
    if (!is_arg_word(offset)) {
      return tlm::TLM_COMMAND_ERROR_RESPONSE;
    }
    words_[offset / 4] = value;
    return tlm::TLM_OK_RESPONSE;
  }
  switch (offset) {
  case reg::kCtrl:
    if ((value & reg::kApStart) && !idle_) {
      error_ |= kErrStartWhileBusy;
      return tlm::TLM_COMMAND_ERROR_RESPONSE;
    }
    auto_restart_ = (value & reg::kAutoRestart) != 0;
    if ((value & reg::kApStart) && !start_) {
      start_ = true;
      start_at_ = sc_core::sc_time_stamp() + effect_delay;
      start_event_.notify(effect_delay);
    }
    return tlm::TLM_OK_RESPONSE;
  case reg::kGie:
    gie_ = value & 1u;
    update_interrupt(effect_delay);
    return tlm::TLM_OK_RESPONSE;
  case reg::kIer:
    ier_ = value & (reg::kIrqDone | reg::kIrqReady);
    return tlm::TLM_OK_RESPONSE;
  case reg::kIsr:
    isr_ ^= value & (reg::kIrqDone | reg::kIrqReady);
    update_interrupt(effect_delay);
    return tlm::TLM_OK_RESPONSE;
  default:
    if (is_arg_word(offset)) {
      words_[offset / 4] = value;
      return tlm::TLM_OK_RESPONSE;
    }
    // ERROR, CYCLES and the reserved words.
    error_ |= kErrRegisterAccess;
    return tlm::TLM_COMMAND_ERROR_RESPONSE;
  }
}

void ControlRegs::b_transport(tlm::tlm_generic_payload& p, sc_core::sc_time& delay) {
  delay += latency_;
  const auto refuse = [&](tlm::tlm_response_status status) {
    error_ |= kErrRegisterAccess;
    p.set_response_status(status);
  };
  if (p.get_data_length() != 4 || p.get_streaming_width() != 4) {
    refuse(tlm::TLM_BURST_ERROR_RESPONSE);
    return;
  }
  if (p.get_byte_enable_ptr() != nullptr) {
    refuse(tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    return;
  }
  const sc_dt::uint64 address = p.get_address();
  if (!in_map(address)) {
    refuse(tlm::TLM_ADDRESS_ERROR_RESPONSE);
    return;
  }
  const tlm::tlm_command cmd = p.get_command();
  if (cmd == tlm::TLM_IGNORE_COMMAND) {
    p.set_response_status(tlm::TLM_OK_RESPONSE);
    return;
  }
  const auto offset = static_cast<std::uint32_t>(address);
  std::uint32_t value = 0;
  if (cmd == tlm::TLM_WRITE_COMMAND) {
    std::memcpy(&value, p.get_data_ptr(), sizeof value);
  }
  const tlm::tlm_response_status status = access(cmd, offset, value, false, delay);
  if (cmd == tlm::TLM_READ_COMMAND && status == tlm::TLM_OK_RESPONSE) {
    std::memcpy(p.get_data_ptr(), &value, sizeof value);
  }
  p.set_response_status(status);
}

unsigned ControlRegs::transport_dbg(tlm::tlm_generic_payload& p) {
  const sc_dt::uint64 address = p.get_address();
  const unsigned length = p.get_data_length();
  unsigned char* data = p.get_data_ptr();
  const tlm::tlm_command cmd = p.get_command();
  if (p.get_byte_enable_ptr() != nullptr || data == nullptr || address % 4 != 0 || length % 4 != 0 ||
      cmd == tlm::TLM_IGNORE_COMMAND) {
    return 0;
  }
  unsigned done = 0;
  for (; done < length; done += 4) {
    const sc_dt::uint64 at = address + done;
    if (!in_map(at)) {
      break;
    }
    std::uint32_t value = 0;
    if (cmd == tlm::TLM_WRITE_COMMAND) {
      std::memcpy(&value, data + done, sizeof value);
    }
    if (access(cmd, static_cast<std::uint32_t>(at), value, true, sc_core::SC_ZERO_TIME) != tlm::TLM_OK_RESPONSE) {
      break;
    }
    if (cmd == tlm::TLM_READ_COMMAND) {
      std::memcpy(data + done, &value, sizeof value);
    }
  }
  return done;
}

void ControlRegs::update_interrupt(const sc_core::sc_time& delay) {
  const bool level = gie_ != 0 && isr_ != 0;
  if (level == irq_level_) {
    return;
  }
  irq_level_ = level;
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  sc_core::sc_time at = now + delay;
  if (!irq_schedule_.empty() && irq_schedule_.back().first > at) {
    at = irq_schedule_.back().first; // keep the levels in the order they were decided
  }
  irq_schedule_.emplace_back(at, level);
  // An earlier pending notification wins; drive_interrupt re-arms for the rest.
  irq_changed_.notify(at - now);
}

void ControlRegs::drive_interrupt() {
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  while (!irq_schedule_.empty() && irq_schedule_.front().first <= now) {
    irq_line_ = irq_schedule_.front().second;
    irq_schedule_.pop_front();
  }
  interrupt.write(irq_line_);
  if (!irq_schedule_.empty()) {
    irq_changed_.notify(irq_schedule_.front().first - now);
  }
}

} // namespace clothsoc::model
