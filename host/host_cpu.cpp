#include "host/host_cpu.hpp"

#include "model/accel/register_map.hpp"

#include <cstring>
#include <sstream>
#include <stdexcept>

namespace clothsoc::host {

namespace {
constexpr const char* kMsgType = "/clothsoc/host";

std::string hex(std::uint64_t v) {
  std::ostringstream os;
  os << "0x" << std::hex << v;
  return os.str();
}

const char* response_name(tlm::tlm_response_status s) {
  switch (s) {
  case tlm::TLM_OK_RESPONSE:
    return "TLM_OK_RESPONSE";
  case tlm::TLM_INCOMPLETE_RESPONSE:
    return "TLM_INCOMPLETE_RESPONSE";
  case tlm::TLM_GENERIC_ERROR_RESPONSE:
    return "TLM_GENERIC_ERROR_RESPONSE";
  case tlm::TLM_ADDRESS_ERROR_RESPONSE:
    return "TLM_ADDRESS_ERROR_RESPONSE";
  case tlm::TLM_COMMAND_ERROR_RESPONSE:
    return "TLM_COMMAND_ERROR_RESPONSE";
  case tlm::TLM_BURST_ERROR_RESPONSE:
    return "TLM_BURST_ERROR_RESPONSE";
  case tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE:
    return "TLM_BYTE_ENABLE_ERROR_RESPONSE";
  }
  return "unknown response";
}

std::string error_names(std::uint32_t e) {
  std::string s;
  const auto add = [&](std::uint32_t bit, const char* name) {
    if (e & bit) {
      s += (s.empty() ? "" : ", ") + std::string(name);
    }
  };
  add(model::kErrBadPointer, "bad pointer");
  add(model::kErrTooLarge, "mesh too large for the on-chip buffers");
  add(model::kErrStartWhileBusy, "start while busy");
  add(model::kErrRegisterAccess, "illegal register access");
  add(model::kErrBadArgument, "bad argument");
  add(model::kErrDma, "DMA error");
  return s.empty() ? "none" : s;
}
} // namespace

HostCpu::HostCpu(sc_core::sc_module_name name, const HostConfig& cfg, HostJob job)
    : sc_core::sc_module(name), bus("bus", cfg.port, cfg.clock, cfg.style), irq("irq"), cfg_(cfg),
      job_(std::move(job)) {
  tlm_utils::tlm_quantumkeeper::set_global_quantum(cfg_.quantum);
  qk_.reset();
  SC_THREAD(run);
}

void HostCpu::fail(const std::string& what) {
  if (failure_.empty()) {
    failure_ = what;
  }
  SC_REPORT_ERROR(kMsgType, what.c_str());
}

bool HostCpu::reg_access(tlm::tlm_command cmd, std::uint32_t offset, std::uint32_t& value) {
  sc_core::sc_time local = qk_.get_local_time();
  auto* data = reinterpret_cast<std::uint8_t*>(&value);
  const model::AxiTransferResult r = cmd == tlm::TLM_READ_COMMAND ? bus.read(cfg_.regs_base + offset, data, 4, local)
                                                                  : bus.write(cfg_.regs_base + offset, data, 4, local);
  qk_.set(local);
  if (qk_.need_sync()) {
    qk_.sync();
  }
  if (!r.ok()) {
    fail("register " + std::string(cmd == tlm::TLM_READ_COMMAND ? "read" : "write") + " at offset " + hex(offset) +
         " failed: " + response_name(r.status));
  }
  return r.ok();
}

std::uint32_t HostCpu::read_reg(std::uint32_t offset) {
  std::uint32_t v = 0;
  reg_access(tlm::TLM_READ_COMMAND, offset, v);
  return v;
}

void HostCpu::write_reg(std::uint32_t offset, std::uint32_t value) {
  reg_access(tlm::TLM_WRITE_COMMAND, offset, value);
}

bool HostCpu::bulk(bool write, std::uint64_t address, std::uint8_t* data, std::uint64_t bytes) {
  if (cfg_.use_dmi && !dmi_valid_) {
    tlm::tlm_generic_payload p;
    p.set_address(address);
    p.set_command(write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
    dmi_valid_ = bus.socket->get_direct_mem_ptr(p, dmi_);
  }
  const bool in_dmi = cfg_.use_dmi && dmi_valid_ && address >= dmi_.get_start_address() &&
                      address + bytes - 1 <= dmi_.get_end_address() &&
                      (write ? dmi_.is_write_allowed() : dmi_.is_read_allowed());
  sc_core::sc_time local = qk_.get_local_time();
  model::AxiTransferResult r;
  if (in_dmi) {
    // Data by pointer; the same bursts without data keep the timing exact.
    std::uint8_t* mem = dmi_.get_dmi_ptr() + (address - dmi_.get_start_address());
    if (write) {
      std::memcpy(mem, data, bytes);
    } else {
      std::memcpy(data, mem, bytes);
    }
    r = write ? bus.write(address, nullptr, bytes, local) : bus.read(address, nullptr, bytes, local);
  } else {
    r = write ? bus.write(address, data, bytes, local) : bus.read(address, data, bytes, local);
  }
  qk_.set(local);
  if (qk_.need_sync()) {
    qk_.sync();
  }
  if (!r.ok()) {
    fail(std::string("bulk ") + (write ? "write" : "read") + " of " + std::to_string(bytes) + " bytes at " +
         hex(address) + " failed at " + hex(r.failed_address) + ": " + response_name(r.status));
  }
  return r.ok();
}

bool HostCpu::wait_for_done() {
  qk_.sync();
  const sc_core::sc_time deadline = sc_core::sc_time_stamp() + cfg_.watchdog;
  if (cfg_.use_interrupt) {
    while (!irq.read()) {
      const sc_core::sc_time left = deadline - sc_core::sc_time_stamp();
      if (sc_core::sc_time_stamp() >= deadline) {
        fail("watchdog: no interrupt from the accelerator within " + cfg_.watchdog.to_string());
        return false;
      }
      wait(left, irq.value_changed_event());
    }
    return true;
  }
  while ((read_reg(model::reg::kCtrl) & model::reg::kApDone) == 0) {
    if (!failure_.empty()) {
      return false;
    }
    if (sc_core::sc_time_stamp() + qk_.get_local_time() >= deadline) {
      fail("watchdog: ap_done not seen within " + cfg_.watchdog.to_string());
      return false;
    }
    qk_.inc(cfg_.poll_interval);
    qk_.sync();
  }
  return true;
}

std::vector<std::uint8_t> pin_bitmap(std::uint32_t n, const std::vector<int>& pinned) {
  std::vector<std::uint8_t> bits(model::reg::pin_bitmap_bytes(n), 0);
  for (int v : pinned) {
    if (v < 0 || static_cast<std::uint64_t>(v) >= std::uint64_t{n} * n) {
      throw std::invalid_argument("pin_bitmap: vertex " + std::to_string(v) + " is outside the " + std::to_string(n) +
                                  "x" + std::to_string(n) + " mesh");
    }
    bits[static_cast<std::size_t>(v) / 8] |= static_cast<std::uint8_t>(1u << (v % 8));
  }
  return bits;
}

void HostCpu::run() {
  using namespace model::reg;
  const std::uint64_t bytes = std::uint64_t{job_.resolution} * job_.resolution * 24;
  if (job_.initial_image.size() != bytes) {
    fail("the initial image holds " + std::to_string(job_.initial_image.size()) + " bytes, a " +
         std::to_string(job_.resolution) + "x" + std::to_string(job_.resolution) + " mesh needs " +
         std::to_string(bytes));
    return;
  }
  // Two 4 KB-aligned buffers in DDR, swapped every frame.
  const std::uint64_t stride = (bytes + 4095) / 4096 * 4096;
  const std::uint64_t buf[2] = {cfg_.ddr_base, cfg_.ddr_base + stride};
  std::vector<std::uint8_t> image = job_.initial_image;
  if (!bulk(true, buf[0], image.data(), bytes)) {
    return;
  }
  const auto f2u = [](float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
  };
  write_reg(kResolution, job_.resolution);
  write_reg(kTimeStep, f2u(job_.time_step));
  write_reg(kIterations, job_.iterations);
  write_reg(kBias, f2u(job_.bias));
  write_reg(kConstraintTwo, f2u(job_.constraint_two));
  write_reg(kConstraintDia, f2u(job_.constraint_dia));
  write_reg(kRange, job_.range_override != 0 ? job_.range_override : job_.resolution * job_.resolution);
  if (job_.flags != 0 || job_.tolerance != 0.0f) { // the paper's kernel has neither register
    write_reg(kFlags, job_.flags);
    write_reg(kTolerance, f2u(job_.tolerance));
  }
  if (job_.sleep_speed != 0.0f) {
    write_reg(kSleepSpeed, f2u(job_.sleep_speed));
    write_reg(kSleepSteps, job_.sleep_steps);
  }
  if (job_.model != 0) {
    write_reg(kModel, job_.model);
    write_reg(kSubsteps, job_.substeps);
    for (std::uint32_t k = 0; k < 3; ++k) {
      write_reg(kGravityX + 4 * k, f2u(job_.gravity[k]));
      write_reg(kComplianceStretch + 4 * k, f2u(job_.compliance[k]));
    }
    write_reg(kDamping, f2u(job_.damping));
    for (std::uint32_t k = 0; k < 4; ++k) {
      write_reg(kSphereX + 4 * k, f2u(job_.sphere[k]));
      write_reg(kPlaneX + 4 * k, f2u(job_.plane[k]));
    }
    if ((job_.model & kModelPins) != 0) {
      // After the two frame buffers, 4 KB-aligned like them.
      std::uint64_t at = buf[1] + stride;
      if (!job_.pins.empty() && !bulk(true, at, job_.pins.data(), job_.pins.size())) {
        return;
      }
      at = job_.pins_override != ~0ull ? job_.pins_override : at;
      write_reg(kPinsLo, static_cast<std::uint32_t>(at));
      write_reg(kPinsHi, static_cast<std::uint32_t>(at >> 32));
    }
  }
  if (cfg_.use_interrupt) {
    write_reg(kGie, 1);
    write_reg(kIer, kIrqDone);
  }
  for (int f = 1; f <= job_.frames && failure_.empty(); ++f) {
    const sc_core::sc_time frame_start = sc_core::sc_time_stamp() + qk_.get_local_time();
    std::uint64_t in = buf[(f - 1) % 2];
    std::uint64_t out = buf[f % 2];
    if (job_.vertices_in_override != ~0ull) {
      in = job_.vertices_in_override;
    }
    if (job_.vertices_out_override != ~0ull) {
      out = job_.vertices_out_override;
    }
    write_reg(kVerticesInLo, static_cast<std::uint32_t>(in));
    write_reg(kVerticesInHi, static_cast<std::uint32_t>(in >> 32));
    write_reg(kVerticesOutLo, static_cast<std::uint32_t>(out));
    write_reg(kVerticesOutHi, static_cast<std::uint32_t>(out >> 32));
    write_reg(kCtrl, kApStart);
    const sc_core::sc_time started = sc_core::sc_time_stamp() + qk_.get_local_time();
    if (!failure_.empty() || !wait_for_done()) {
      break;
    }
    FrameRecord rec;
    rec.frame = f;
    rec.kernel_seen = sc_core::sc_time_stamp() + qk_.get_local_time() - started;
    if (cfg_.use_interrupt) {
      write_reg(kIsr, read_reg(kIsr) & kIrqDone); // toggle the done bit off: the line falls
    }
    (void)read_reg(kCtrl); // clears ap_done
    rec.error = read_reg(kError);
    rec.kernel_cycles = read_reg(kCyclesLo) | (std::uint64_t{read_reg(kCyclesHi)} << 32);
    if (rec.error != 0) {
      records_.push_back(rec);
      fail("frame " + std::to_string(f) + ": the accelerator reports an error: " + error_names(rec.error) +
           " (ERROR=" + hex(rec.error) + ")");
      break;
    }
    if (job_.read_back.count(f) != 0) {
      if (!bulk(false, out, image.data(), bytes)) {
        break;
      }
      if (job_.on_frame) {
        job_.on_frame(f, image);
      }
    }
    qk_.sync();
    rec.frame_time = sc_core::sc_time_stamp() - frame_start;
    records_.push_back(rec);
  }
  qk_.sync();
  finished_ = failure_.empty();
  // No sc_stop: once the host is done nothing is left to happen (the accelerator
  // waits for a start), so the simulation ends by itself, and several SoCs can
  // run side by side in one simulation.
}

} // namespace clothsoc::host
