// The AXI4-Lite control registers under real SystemC: a host thread issues
// b_transport reads and writes, a fake kernel thread waits for ap_start, takes
// it, runs a number of cycles and finishes; a method records the interrupt line.
#include "model/accel/clock.hpp"
#include "model/accel/control_regs.hpp"

#include <gtest/gtest.h>
#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <functional>
#include <utility>
#include <vector>

namespace {

using namespace clothsoc::model;
using sc_core::SC_NS;
using sc_core::sc_time;

const sc_time kLatency(20, SC_NS); // two 10 ns cycles

struct Result {
  tlm::tlm_response_status status = tlm::TLM_INCOMPLETE_RESPONSE;
  std::uint32_t value = 0;
  sc_time delay; // as annotated by the target
};

SC_MODULE(Bench) {
  tlm_utils::simple_initiator_socket<Bench> socket{"socket"};
  ControlRegs regs{"regs", kLatency};
  sc_core::sc_signal<bool> irq{"irq"};
  Clock clock;

  // The host's script, run in a thread.
  std::function<void(Bench&)> script;
  // The fake kernel: cycles per run and the error bits it finishes with.
  std::uint64_t run_cycles = 100;
  std::uint32_t finish_errors = 0;
  std::vector<KernelArgs> runs;
  std::vector<sc_time> started, finished;
  std::vector<std::pair<sc_time, bool>> irq_edges;

  SC_CTOR(Bench) {
    socket.bind(regs.socket);
    regs.interrupt.bind(irq);
    SC_THREAD(host);
    SC_THREAD(kernel);
    SC_METHOD(watch_irq);
    sensitive << irq;
    dont_initialize();
  }

  void host() {
    if (script) {
      script(*this);
    }
  }

  void kernel() {
    for (;;) {
      if (!regs.start_pending()) {
        wait(regs.start_event());
      }
      runs.push_back(regs.take_start());
      started.push_back(sc_core::sc_time_stamp());
      wait(clock.to_time(run_cycles));
      finished.push_back(sc_core::sc_time_stamp());
      regs.finish(finish_errors, run_cycles);
    }
  }

  void watch_irq() {
    irq_edges.emplace_back(sc_core::sc_time_stamp(), irq.read());
  }

  // ---- host helpers (call from the script only)
  Result transport(tlm::tlm_command cmd, std::uint64_t address, std::uint32_t value, unsigned length = 4,
                   unsigned streaming_width = 4, unsigned char* byte_enables = nullptr, unsigned be_length = 0) {
    unsigned char data[8] = {};
    std::memcpy(data, &value, sizeof value);
    tlm::tlm_generic_payload p;
    p.set_command(cmd);
    p.set_address(address);
    p.set_data_ptr(data);
    p.set_data_length(length);
    p.set_streaming_width(streaming_width);
    p.set_byte_enable_ptr(byte_enables);
    p.set_byte_enable_length(be_length);
    p.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    sc_time delay = sc_core::SC_ZERO_TIME;
    socket->b_transport(p, delay);
    Result r;
    r.status = p.get_response_status();
    r.delay = delay;
    std::memcpy(&r.value, data, sizeof r.value);
    wait(delay);
    return r;
  }
  std::uint32_t read(std::uint32_t offset) {
    const Result r = transport(tlm::TLM_READ_COMMAND, offset, 0);
    EXPECT_EQ(r.status, tlm::TLM_OK_RESPONSE) << "read 0x" << std::hex << offset;
    return r.value;
  }
  tlm::tlm_response_status write(std::uint32_t offset, std::uint32_t value) {
    return transport(tlm::TLM_WRITE_COMMAND, offset, value).status;
  }
  void write_ok(std::uint32_t offset, std::uint32_t value) {
    EXPECT_EQ(write(offset, value), tlm::TLM_OK_RESPONSE) << "write 0x" << std::hex << offset;
  }
  void cycles(std::uint64_t n) {
    wait(clock.to_time(n));
  }
  sc_time now() const {
    return sc_core::sc_time_stamp();
  }
};

void run(Bench& b, std::function<void(Bench&)> script) {
  b.script = std::move(script);
  sc_core::sc_start();
}

std::uint32_t bits(float f) {
  return std::bit_cast<std::uint32_t>(f);
}

TEST(ModelRegs, ResetState) {
  Bench b("b");
  run(b, [](Bench& h) {
    EXPECT_EQ(h.read(reg::kCtrl), reg::kApIdle);
    EXPECT_EQ(h.read(reg::kGie), 0u);
    EXPECT_EQ(h.read(reg::kIer), 0u);
    EXPECT_EQ(h.read(reg::kIsr), 0u);
    EXPECT_EQ(h.read(reg::kError), 0u);
    EXPECT_EQ(h.read(reg::kCyclesLo), 0u);
    EXPECT_EQ(h.read(reg::kVerticesInLo), 0u);
  });
  EXPECT_TRUE(b.runs.empty());
  EXPECT_FALSE(b.irq.read());
}

TEST(ModelRegs, StartRunsTheKernelAndDoneAndReadyClearOnRead) {
  Bench b("b");
  std::uint32_t pending = 0, running1 = 0, running2 = 0, done1 = 0, done2 = 0;
  run(b, [&](Bench& h) {
    h.write_ok(reg::kCtrl, reg::kApStart); // effective at 20 ns (the access's completion)
    h.cycles(3);                           // 50 ns: the kernel has taken it
    running1 = h.read(reg::kCtrl);
    running2 = h.read(reg::kCtrl);
    h.cycles(200);
    done1 = h.read(reg::kCtrl);
    done2 = h.read(reg::kCtrl);
    pending = h.regs.peek(reg::kCtrl);
  });
  ASSERT_EQ(b.runs.size(), 1u);
  EXPECT_EQ(b.started[0], sc_time(20, SC_NS));
  EXPECT_EQ(b.finished[0], sc_time(1020, SC_NS));
  EXPECT_EQ(running1, reg::kApReady);            // start taken, not idle, ready (clears on this read)
  EXPECT_EQ(running2, 0u);                       // ready cleared
  EXPECT_EQ(done1, reg::kApDone | reg::kApIdle); // done and idle
  EXPECT_EQ(done2, reg::kApIdle);                // done cleared on read, idle stays
  EXPECT_EQ(pending, reg::kApIdle);
}

TEST(ModelRegs, ApStartReadsOneUntilTaken) {
  Bench b("b");
  std::uint32_t before = 0, after = 0;
  run(b, [&](Bench& h) {
    // The write's b_transport returns at 0 ns with 20 ns annotated; the start takes
    // effect (the kernel wakes) at 20 ns. Until then ap_start reads 1 and ap_idle 1.
    tlm::tlm_generic_payload p;
    std::uint32_t v = reg::kApStart;
    p.set_command(tlm::TLM_WRITE_COMMAND);
    p.set_address(reg::kCtrl);
    p.set_data_ptr(reinterpret_cast<unsigned char*>(&v));
    p.set_data_length(4);
    p.set_streaming_width(4);
    sc_time delay = sc_core::SC_ZERO_TIME;
    h.socket->b_transport(p, delay);
    EXPECT_EQ(p.get_response_status(), tlm::TLM_OK_RESPONSE);
    before = h.regs.peek(reg::kCtrl);
    EXPECT_FALSE(h.regs.start_pending()); // not for the kernel before the write completes
    wait(delay);
    EXPECT_TRUE(h.regs.start_pending() || !h.runs.empty());
    h.cycles(1);
    after = h.regs.peek(reg::kCtrl);
  });
  EXPECT_EQ(before, reg::kApStart | reg::kApIdle);
  EXPECT_EQ(after, reg::kApReady);
  ASSERT_EQ(b.runs.size(), 1u);
  EXPECT_EQ(b.started[0], sc_time(20, SC_NS));
  EXPECT_FALSE(b.regs.start_pending());
}

TEST(ModelRegs, IsrTogglesOnWrite) {
  Bench b("b");
  std::vector<std::uint32_t> isr;
  run(b, [&](Bench& h) {
    h.write_ok(reg::kIer, reg::kIrqDone | reg::kIrqReady);
    h.write_ok(reg::kCtrl, reg::kApStart);
    h.cycles(200);
    isr.push_back(h.read(reg::kIsr)); // done | ready
    h.write_ok(reg::kIsr, reg::kIrqDone);
    isr.push_back(h.read(reg::kIsr)); // ready
    h.write_ok(reg::kIsr, reg::kIrqReady);
    isr.push_back(h.read(reg::kIsr)); // 0
    h.write_ok(reg::kIsr, reg::kIrqDone);
    isr.push_back(h.read(reg::kIsr)); // toggled back on: done
    h.write_ok(reg::kIsr, 0xFFFFFFFFu);
    isr.push_back(h.read(reg::kIsr)); // only bits 0-1 exist: ready
  });
  EXPECT_EQ(isr, (std::vector<std::uint32_t>{3u, 2u, 0u, 1u, 2u}));
}

TEST(ModelRegs, InterruptRisesOnDoneWithGieAndIerAndFallsOnIsrToggle) {
  Bench b("b");
  sc_time toggled_at;
  run(b, [&](Bench& h) {
    h.write_ok(reg::kGie, 1);
    h.write_ok(reg::kIer, reg::kIrqDone);
    h.write_ok(reg::kCtrl, reg::kApStart); // written 40..60 ns: kernel starts at 60 ns
    h.cycles(200);                         // done at 60 + 1000 ns
    EXPECT_TRUE(h.irq.read());
    EXPECT_EQ(h.read(reg::kIsr), reg::kIrqDone); // ready was not enabled
    toggled_at = h.now();
    h.write_ok(reg::kIsr, reg::kIrqDone); // completes (and the line falls) 20 ns later
  });
  ASSERT_EQ(b.irq_edges.size(), 2u);
  EXPECT_EQ(b.irq_edges[0], std::make_pair(sc_time(1060, SC_NS), true));
  EXPECT_EQ(b.irq_edges[1], std::make_pair(toggled_at + kLatency, false));
}

TEST(ModelRegs, NoInterruptWithoutGie) {
  Bench b("b");
  std::uint32_t isr = 0;
  run(b, [&](Bench& h) {
    h.write_ok(reg::kIer, reg::kIrqDone);
    h.write_ok(reg::kCtrl, reg::kApStart);
    h.cycles(200);
    isr = h.read(reg::kIsr);
    EXPECT_TRUE(h.irq_edges.empty());
    // Enabling GIE with a pending status raises the line (Vitis: GIE && ISR).
    h.write_ok(reg::kGie, 1);
    h.cycles(1);
    EXPECT_TRUE(h.irq.read());
  });
  EXPECT_EQ(isr, reg::kIrqDone);
  ASSERT_EQ(b.irq_edges.size(), 1u);
  EXPECT_TRUE(b.irq_edges[0].second);
}

TEST(ModelRegs, NoInterruptWithoutIerDone) {
  Bench b("b");
  std::uint32_t isr = 1;
  run(b, [&](Bench& h) {
    h.write_ok(reg::kGie, 1);
    h.write_ok(reg::kCtrl, reg::kApStart);
    h.cycles(200);
    isr = h.read(reg::kIsr);
  });
  EXPECT_EQ(isr, 0u);
  EXPECT_TRUE(b.irq_edges.empty());
  EXPECT_EQ(b.runs.size(), 1u);
}

TEST(ModelRegs, ReadyInterruptAtTakeStart) {
  Bench b("b");
  run(b, [](Bench& h) {
    h.write_ok(reg::kGie, 1);
    h.write_ok(reg::kIer, reg::kIrqReady);
    h.write_ok(reg::kCtrl, reg::kApStart); // taken at 60 ns
    h.cycles(5);
    EXPECT_EQ(h.read(reg::kIsr), reg::kIrqReady);
    h.write_ok(reg::kIsr, reg::kIrqReady);
  });
  ASSERT_GE(b.irq_edges.size(), 2u);
  EXPECT_EQ(b.irq_edges[0], std::make_pair(sc_time(60, SC_NS), true));
  EXPECT_FALSE(b.irq_edges[1].second);
}

TEST(ModelRegs, ReadOnlyCtrlBitsAreIgnored) {
  Bench b("b");
  std::uint32_t idle_after = 0, done_kept = 0;
  run(b, [&](Bench& h) {
    // Writing ap_done, ap_idle and ap_ready: OK, and nothing changes or starts.
    h.write_ok(reg::kCtrl, reg::kApDone | reg::kApIdle | reg::kApReady);
    h.cycles(10);
    idle_after = h.read(reg::kCtrl);
    h.write_ok(reg::kCtrl, reg::kApStart);
    h.cycles(200);
    // ap_done (and ap_ready, never read since the start) are pending; writing zeros
    // to them does not clear them (only a read does).
    h.write_ok(reg::kCtrl, 0);
    done_kept = h.read(reg::kCtrl);
    EXPECT_EQ(h.read(reg::kError), 0u);
  });
  EXPECT_EQ(idle_after, reg::kApIdle);
  EXPECT_EQ(done_kept, reg::kApDone | reg::kApIdle | reg::kApReady);
  EXPECT_EQ(b.runs.size(), 1u);
}

TEST(ModelRegs, WritesToReadOnlyAndReservedWordsAreCommandErrors) {
  Bench b("b");
  run(b, [](Bench& h) {
    EXPECT_EQ(h.write(reg::kError, 0), tlm::TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_EQ(h.read(reg::kError), kErrRegisterAccess);
    EXPECT_EQ(h.write(reg::kCyclesLo, 5), tlm::TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_EQ(h.write(reg::kCyclesHi, 5), tlm::TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_EQ(h.read(reg::kCyclesLo), 0u);
    for (std::uint32_t reserved : {0x18u, 0x24u, 0x2Cu, 0x34u, 0x3Cu, 0x44u, 0x4Cu, 0x54u, 0x5Cu}) {
      EXPECT_EQ(h.write(reserved, 7), tlm::TLM_COMMAND_ERROR_RESPONSE) << std::hex << reserved;
      EXPECT_EQ(h.read(reserved), 0u) << std::hex << reserved; // reading one is fine
    }
    EXPECT_EQ(h.read(reg::kError), kErrRegisterAccess);
    // Sticky until the next accepted start.
    h.write_ok(reg::kCtrl, reg::kApStart);
    h.cycles(5);
    EXPECT_EQ(h.read(reg::kError), 0u);
  });
}

TEST(ModelRegs, ArgumentsAreLatchedAtStart) {
  Bench b("b");
  std::vector<std::uint32_t> readback;
  run(b, [&](Bench& h) {
    h.write_ok(reg::kVerticesInLo, 0x9ABCDEF0u);
    h.write_ok(reg::kVerticesInHi, 0x12345678u);
    h.write_ok(reg::kVerticesOutLo, 0x00001000u);
    h.write_ok(reg::kVerticesOutHi, 0x00000002u);
    h.write_ok(reg::kResolution, 32);
    h.write_ok(reg::kTimeStep, bits(1.0f / 60.0f));
    h.write_ok(reg::kIterations, 96);
    h.write_ok(reg::kBias, bits(0.25f));
    h.write_ok(reg::kConstraintTwo, bits(0.03125f));
    h.write_ok(reg::kConstraintDia, bits(0.0441941738f));
    h.write_ok(reg::kRange, 1024);
    for (std::uint32_t off :
         {reg::kVerticesInLo, reg::kVerticesInHi, reg::kVerticesOutLo, reg::kVerticesOutHi, reg::kResolution,
          reg::kTimeStep, reg::kIterations, reg::kBias, reg::kConstraintTwo, reg::kConstraintDia, reg::kRange}) {
      readback.push_back(h.read(off));
    }
    h.write_ok(reg::kCtrl, reg::kApStart);
    h.cycles(10);
    // Changed while running: the running kernel keeps what it latched.
    h.write_ok(reg::kResolution, 64);
    h.write_ok(reg::kRange, 4096);
    h.write_ok(reg::kVerticesInHi, 0);
    h.cycles(200);
    h.write_ok(reg::kCtrl, reg::kApStart);
    h.cycles(200);
  });
  EXPECT_EQ(readback, (std::vector<std::uint32_t>{0x9ABCDEF0u, 0x12345678u, 0x1000u, 2u, 32u, bits(1.0f / 60.0f), 96u,
                                                  bits(0.25f), bits(0.03125f), bits(0.0441941738f), 1024u}));
  ASSERT_EQ(b.runs.size(), 2u);
  const KernelArgs& a = b.runs[0];
  EXPECT_EQ(a.vertices_in, 0x123456789ABCDEF0ull);
  EXPECT_EQ(a.vertices_out, 0x200001000ull);
  EXPECT_EQ(a.resolution, 32u);
  EXPECT_EQ(a.time_step, 1.0f / 60.0f);
  EXPECT_EQ(a.iterations, 96u);
  EXPECT_EQ(a.bias, 0.25f);
  EXPECT_EQ(a.constraint_two, 0.03125f);
  EXPECT_EQ(a.constraint_dia, 0.0441941738f);
  EXPECT_EQ(a.range, 1024u);
  const KernelArgs& second = b.runs[1];
  EXPECT_EQ(second.resolution, 64u);
  EXPECT_EQ(second.range, 4096u);
  EXPECT_EQ(second.vertices_in, 0x9ABCDEF0ull);
  EXPECT_EQ(second.iterations, 96u);
}

TEST(ModelRegs, TextbookArgumentsAreLatchedAtStart) {
  Bench b("b");
  std::vector<std::uint32_t> readback;
  const std::uint32_t model = reg::kModelTextbook | (reg::kOrderColoredGs << reg::kModelOrderShift) |
                              (reg::kRsqrtExact << reg::kModelRsqrtShift) | reg::kModelSphere | reg::kModelPlane |
                              reg::kModelPins | reg::kModelDampingPerFrame;
  run(b, [&](Bench& h) {
    h.write_ok(reg::kModel, model);
    h.write_ok(reg::kSubsteps, 64);
    // Each float word its own value, so a swapped pair shows.
    for (std::uint32_t off = reg::kGravityX; off <= reg::kPlaneOffset; off += 4) {
      h.write_ok(off, bits(static_cast<float>(off)));
    }
    h.write_ok(reg::kPinsLo, 0x4000u);
    h.write_ok(reg::kPinsHi, 0x1u);
    for (std::uint32_t off = reg::kModel; off < reg::kSize; off += 4) {
      readback.push_back(h.read(off));
    }
    h.write_ok(reg::kCtrl, reg::kApStart);
    h.cycles(10);
    h.write_ok(reg::kSubsteps, 1); // the running kernel keeps what it latched
    h.cycles(200);
  });
  ASSERT_EQ(readback.size(), (reg::kSize - reg::kModel) / 4);
  EXPECT_EQ(readback.front(), model);
  EXPECT_EQ(readback.back(), 0x1u);
  ASSERT_EQ(b.runs.size(), 1u);
  const KernelArgs& a = b.runs[0];
  EXPECT_TRUE(a.textbook());
  EXPECT_EQ(a.model, model);
  EXPECT_EQ(a.substeps, 64u);
  for (std::uint32_t k = 0; k < 3; ++k) {
    EXPECT_EQ(a.gravity[k], static_cast<float>(reg::kGravityX + 4 * k));
    EXPECT_EQ(a.compliance[k], static_cast<float>(reg::kComplianceStretch + 4 * k));
  }
  EXPECT_EQ(a.damping, static_cast<float>(reg::kDamping));
  for (std::uint32_t k = 0; k < 4; ++k) {
    EXPECT_EQ(a.sphere[k], static_cast<float>(reg::kSphereX + 4 * k));
    EXPECT_EQ(a.plane[k], static_cast<float>(reg::kPlaneX + 4 * k));
  }
  EXPECT_EQ(a.pins, 0x100004000ull);
}

TEST(ModelRegs, StartWhileBusyIsRefusedAndFlagged) {
  Bench b("b");
  b.finish_errors = kErrBadArgument;
  run(b, [](Bench& h) {
    h.write_ok(reg::kCtrl, reg::kApStart);
    h.cycles(10);
    EXPECT_EQ(h.write(reg::kCtrl, reg::kApStart | reg::kAutoRestart), tlm::TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_EQ(h.read(reg::kError), kErrStartWhileBusy);
    EXPECT_EQ(h.read(reg::kCtrl) & reg::kAutoRestart, 0u); // the refused write changed nothing
    h.cycles(200);
    // Sticky across the finish, which adds its own bits.
    EXPECT_EQ(h.read(reg::kError), kErrStartWhileBusy | kErrBadArgument);
    EXPECT_EQ(h.regs.error_bits(), kErrStartWhileBusy | kErrBadArgument);
    // The next accepted start clears it; the run's own bits come back at its end.
    h.write_ok(reg::kCtrl, reg::kApStart);
    h.cycles(5);
    EXPECT_EQ(h.read(reg::kError), 0u);
    h.cycles(200);
    EXPECT_EQ(h.read(reg::kError), kErrBadArgument);
  });
  EXPECT_EQ(b.runs.size(), 2u);
}

TEST(ModelRegs, CyclesRegisterHoldsTheLastRun) {
  Bench b("b");
  b.run_cycles = 0x100000005ull; // more than 32 bits of cycles
  std::uint32_t lo = 0, hi = 0;
  run(b, [&](Bench& h) {
    h.write_ok(reg::kCtrl, reg::kApStart);
    wait(h.clock.to_time(b.run_cycles + 10));
    lo = h.read(reg::kCyclesLo);
    hi = h.read(reg::kCyclesHi);
  });
  EXPECT_EQ(lo, 5u);
  EXPECT_EQ(hi, 1u);
}

TEST(ModelRegs, OutOfRangeWriteIsAnAddressError) {
  Bench b("b");
  run(b, [](Bench& h) {
    EXPECT_EQ(h.write(reg::kSize, 1), tlm::TLM_ADDRESS_ERROR_RESPONSE); // 0xC8, one past PINS_HI
    EXPECT_EQ(h.read(reg::kError), kErrRegisterAccess);
  });
}

TEST(ModelRegs, AddressErrorsOfAllKinds) {
  Bench b("b");
  run(b, [](Bench& h) {
    EXPECT_EQ(h.transport(tlm::TLM_READ_COMMAND, reg::kSize, 0).status, tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_EQ(h.transport(tlm::TLM_READ_COMMAND, 0x1000, 0).status, tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_EQ(h.write(0x02, reg::kApStart), tlm::TLM_ADDRESS_ERROR_RESPONSE); // unaligned CTRL: no start
    EXPECT_EQ(h.transport(tlm::TLM_READ_COMMAND, 0x11, 0).status, tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_EQ(h.read(reg::kError), kErrRegisterAccess);
    EXPECT_EQ(h.read(reg::kCtrl), reg::kApIdle);
  });
  EXPECT_TRUE(b.runs.empty());
}

TEST(ModelRegs, BurstAndByteEnableErrors) {
  Bench b("b");
  run(b, [](Bench& h) {
    // Length 8 (two registers at once): a burst error.
    EXPECT_EQ(h.transport(tlm::TLM_WRITE_COMMAND, reg::kCtrl, reg::kApStart, 8, 8).status,
              tlm::TLM_BURST_ERROR_RESPONSE);
    EXPECT_EQ(h.read(reg::kError), kErrRegisterAccess);
    EXPECT_EQ(h.transport(tlm::TLM_READ_COMMAND, reg::kCtrl, 0, 2, 2).status, tlm::TLM_BURST_ERROR_RESPONSE);
    EXPECT_EQ(h.transport(tlm::TLM_READ_COMMAND, reg::kCtrl, 0, 4, 2).status, tlm::TLM_BURST_ERROR_RESPONSE);
    unsigned char be[4] = {0xFF, 0xFF, 0xFF, 0xFF};
    EXPECT_EQ(h.transport(tlm::TLM_WRITE_COMMAND, reg::kCtrl, reg::kApStart, 4, 4, be, 4).status,
              tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    EXPECT_EQ(h.read(reg::kCtrl), reg::kApIdle); // nothing started
  });
  EXPECT_TRUE(b.runs.empty());
}

TEST(ModelRegs, AutoRestartRestartsUntilCleared) {
  Bench b("b");
  b.run_cycles = 50;
  run(b, [](Bench& h) {
    h.write_ok(reg::kCtrl, reg::kApStart | reg::kAutoRestart);
    h.cycles(120); // runs at 20..520 ns, 520..1020 ns, 1020..1520 ns
    EXPECT_TRUE(h.regs.auto_restart());
    EXPECT_EQ(h.read(reg::kCtrl) & (reg::kAutoRestart | reg::kApIdle), reg::kAutoRestart);
    h.write_ok(reg::kCtrl, 0); // clear auto_restart while running: allowed
    h.cycles(200);
  });
  // Three runs back to back (each restarted at its predecessor's finish), then stop.
  ASSERT_EQ(b.runs.size(), 3u);
  EXPECT_EQ(b.started[0], sc_time(20, SC_NS));
  EXPECT_EQ(b.started[1], b.finished[0]);
  EXPECT_EQ(b.started[2], b.finished[1]);
  EXPECT_FALSE(b.regs.auto_restart());
  EXPECT_EQ(b.regs.peek(reg::kCtrl) & reg::kApIdle, reg::kApIdle);
}

TEST(ModelRegs, EveryAccessIsAnnotatedWithTheLatency) {
  Bench b("b");
  run(b, [](Bench& h) {
    EXPECT_EQ(h.transport(tlm::TLM_READ_COMMAND, reg::kCtrl, 0).delay, kLatency);
    EXPECT_EQ(h.transport(tlm::TLM_WRITE_COMMAND, reg::kResolution, 4).delay, kLatency);
    EXPECT_EQ(h.transport(tlm::TLM_WRITE_COMMAND, reg::kError, 4).delay, kLatency);
    EXPECT_EQ(h.transport(tlm::TLM_READ_COMMAND, 0x70, 0).delay, kLatency);
    EXPECT_EQ(h.transport(tlm::TLM_READ_COMMAND, reg::kCtrl, 0, 8, 8).delay, kLatency);
    EXPECT_EQ(h.transport(tlm::TLM_IGNORE_COMMAND, reg::kCtrl, 0).delay, kLatency);
    // An incoming delay is added to.
    tlm::tlm_generic_payload p;
    std::uint32_t v = 0;
    p.set_command(tlm::TLM_READ_COMMAND);
    p.set_address(reg::kGie);
    p.set_data_ptr(reinterpret_cast<unsigned char*>(&v));
    p.set_data_length(4);
    p.set_streaming_width(4);
    sc_time delay(5, SC_NS);
    h.socket->b_transport(p, delay);
    EXPECT_EQ(delay, sc_time(25, SC_NS));
    EXPECT_EQ(p.get_response_status(), tlm::TLM_OK_RESPONSE);
    const sc_time t0 = h.now();
    h.read(reg::kCtrl);
    EXPECT_EQ(h.now() - t0, kLatency); // the host waited out the annotation
  });
}

TEST(ModelRegs, DebugTransportHasNoSideEffects) {
  Bench b("b");
  run(b, [](Bench& h) {
    h.write_ok(reg::kIer, reg::kIrqDone);
    h.write_ok(reg::kCtrl, reg::kApStart);
    h.cycles(200);
    // Debug-read CTRL and ISR twice: ap_done and ap_ready stay, ISR is unchanged.
    std::uint32_t words[4] = {};
    tlm::tlm_generic_payload p;
    p.set_command(tlm::TLM_READ_COMMAND);
    p.set_address(reg::kCtrl);
    p.set_data_ptr(reinterpret_cast<unsigned char*>(words));
    p.set_data_length(16);
    p.set_streaming_width(16);
    EXPECT_EQ(h.socket->transport_dbg(p), 16u);
    EXPECT_EQ(h.socket->transport_dbg(p), 16u);
    EXPECT_EQ(words[0], reg::kApDone | reg::kApIdle | reg::kApReady);
    EXPECT_EQ(words[2], reg::kIrqDone);
    EXPECT_EQ(words[3], reg::kIrqDone);
    EXPECT_EQ(h.regs.peek(reg::kCtrl), reg::kApDone | reg::kApIdle | reg::kApReady);
    // Debug writes: argument words only, no start.
    std::uint32_t arg = 77;
    p.set_command(tlm::TLM_WRITE_COMMAND);
    p.set_address(reg::kIterations);
    p.set_data_ptr(reinterpret_cast<unsigned char*>(&arg));
    p.set_data_length(4);
    p.set_streaming_width(4);
    EXPECT_EQ(h.socket->transport_dbg(p), 4u);
    std::uint32_t start = reg::kApStart;
    p.set_address(reg::kCtrl);
    p.set_data_ptr(reinterpret_cast<unsigned char*>(&start));
    EXPECT_EQ(h.socket->transport_dbg(p), 0u);
    // Past the end: only the words inside the map (PINS_HI is the last).
    p.set_command(tlm::TLM_READ_COMMAND);
    p.set_address(reg::kPinsHi);
    p.set_data_ptr(reinterpret_cast<unsigned char*>(words));
    p.set_data_length(16);
    EXPECT_EQ(h.socket->transport_dbg(p), 4u);
    // The real read still sees ap_done and ap_ready once, and the debug-written argument.
    EXPECT_EQ(h.read(reg::kCtrl), reg::kApDone | reg::kApIdle | reg::kApReady);
    EXPECT_EQ(h.read(reg::kCtrl), reg::kApIdle);
    EXPECT_EQ(h.read(reg::kIterations), 77u);
    EXPECT_EQ(h.read(reg::kError), 0u);
  });
  EXPECT_EQ(b.runs.size(), 1u);
}

} // namespace
