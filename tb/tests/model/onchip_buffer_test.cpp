// The on-chip buffers' port model: contention cycles, simple-dual-port and URAM
// ports, the reservation window, and its errors.
#include "hls/memory.hpp"
#include "model/mem/onchip_buffer.hpp"

#include "tb/testing/helpers.hpp"
#include <gtest/gtest-spi.h>

#include <gtest/gtest.h>
#include <systemc>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using namespace clothsoc::model;
using namespace clothsoc::hls;

using clothsoc::testing::buffer_spec;

// The buffer takes its geometry from the estimator (hls/memory.hpp): the
// spec's latency and its refusals.
TEST(ModelOnChipBuffer, TakesTheSpecsLatencyAndRefusesBadSpecs) {
  BufferSpec s = buffer_spec(1024, 32);
  s.read_latency_cycles = 2;
  EXPECT_EQ(OnChipBuffer(s).read_latency(), 2u);
  EXPECT_THROW(OnChipBuffer(buffer_spec(16, 32, 17)), std::invalid_argument);
}

// ---- the port model

TEST(ModelOnChipBuffer, ThreeAccessesToOneBankCostOneCycle) {
  OnChipBuffer b(buffer_spec(1024, 32));
  EXPECT_EQ(b.banks(), 1u);
  EXPECT_EQ(b.read(0, 10), 10u);
  EXPECT_EQ(b.read(1, 10), 10u);
  EXPECT_EQ(b.write(2, 10), 11u);
  EXPECT_EQ(b.stall_cycles(), 1u);
  EXPECT_EQ(b.max_stall(), 1u);
  EXPECT_EQ(b.reads(), 2u);
  EXPECT_EQ(b.writes(), 1u);
  EXPECT_EQ(b.busy_ports(10), 2u);
  EXPECT_EQ(b.busy_ports(11), 1u);
  EXPECT_EQ(b.busy_ports(12), 0u);
  // The next cycle's access takes the second port of cycle 11.
  EXPECT_EQ(b.read(3, 11), 11u);
  EXPECT_EQ(b.read(3, 11), 12u);
  EXPECT_EQ(b.stall_cycles(), 2u);
}

TEST(ModelOnChipBuffer, DifferentBanksOfAPartitionedBufferDoNotStall) {
  OnChipBuffer b(buffer_spec(1024, 32, 4));
  EXPECT_EQ(b.banks(), 4u);
  EXPECT_EQ(b.bank_of(5), 1u);
  for (std::uint64_t w = 0; w < 8; ++w) { // two accesses per bank
    EXPECT_EQ(b.access(w, 100, w % 2 == 0), 100u) << w;
  }
  EXPECT_EQ(b.stall_cycles(), 0u);
  EXPECT_EQ(b.busy_ports(100), 8u);
  EXPECT_EQ(b.busy_ports(100, 3), 2u);
  // A third access to bank 0 waits.
  EXPECT_EQ(b.read(8, 100), 101u);
  EXPECT_EQ(b.busiest_bank(), 0u);
  EXPECT_EQ(b.bank_accesses(0), 3u);
  EXPECT_EQ(b.bank_accesses(1), 2u);
}

TEST(ModelOnChipBuffer, ManyAccessesInOneCycleAreServedOverHalfAsManyCycles) {
  // 2N accesses at cycle 7 to one bank: served two a cycle over N cycles, far past
  // the reservation window (the fully booked stretch is remembered exactly).
  constexpr std::uint64_t n = 5000;
  OnChipBuffer b(buffer_spec(4096, 32), 64);
  std::uint64_t last = 0;
  for (std::uint64_t i = 0; i < 2 * n; ++i) {
    last = b.access(i % 4096, 7, i % 3 == 0);
    EXPECT_EQ(last, 7 + i / 2) << i;
  }
  EXPECT_EQ(last, 7 + n - 1);
  EXPECT_EQ(b.stall_cycles(), n * (n - 1)); // 2 x (0 + 1 + ... + N-1)
  EXPECT_EQ(b.max_stall(), n - 1);
  EXPECT_EQ(b.busy_ports(7), 2u);
  EXPECT_EQ(b.busy_ports(7 + n - 1), 2u);
  EXPECT_EQ(b.busy_ports(7 + n), 0u);
  // And the next access at the same cycle still finds the first free one.
  EXPECT_EQ(b.read(0, 7), 7 + n);
}

TEST(ModelOnChipBuffer, SimpleDualPortBankHasOneReadAndOneWritePort) {
  OnChipBuffer b(buffer_spec(512, 32, 1, MemoryKind::Bram, true));
  ASSERT_TRUE(b.simple_dual_port(0));
  EXPECT_EQ(b.blocks().blocks, 1u);
  EXPECT_EQ(b.read(0, 0), 0u);
  EXPECT_EQ(b.write(1, 0), 0u); // the write port
  EXPECT_EQ(b.read(2, 0), 1u);  // the read port is taken
  EXPECT_EQ(b.write(3, 0), 1u);
  EXPECT_EQ(b.busy_ports(0), 2u);
  EXPECT_EQ(b.busy_ports(1), 2u);
  EXPECT_EQ(b.stall_cycles(), 2u);
  // TDP when SDP is not allowed: any two accesses a cycle.
  OnChipBuffer t(buffer_spec(512, 32));
  EXPECT_FALSE(t.simple_dual_port(0));
  EXPECT_EQ(t.read(0, 0), 0u);
  EXPECT_EQ(t.read(2, 0), 0u);
  EXPECT_EQ(t.stall_cycles(), 0u);
}

TEST(ModelOnChipBuffer, UramHasTwoPortsAndLongerLatency) {
  OnChipBuffer u(buffer_spec(4096, 72, 1, MemoryKind::Uram));
  EXPECT_EQ(u.kind(), MemoryKind::Uram);
  EXPECT_EQ(u.read_latency(), kUramReadLatency);
  EXPECT_EQ(u.read(0, 3), 3u);
  EXPECT_EQ(u.read(1, 3), 3u);
  EXPECT_EQ(u.read(2, 3), 4u);
  EXPECT_FALSE(u.simple_dual_port(0));
}

TEST(ModelOnChipBuffer, PipelinedStreamHasNoStalls) {
  // A copy loop at II=1: one read and one write a cycle on one dual-port bank, two
  // million accesses.
  OnChipBuffer b(buffer_spec(1 << 20, 32));
  for (std::uint64_t c = 0; c < (1u << 20); ++c) {
    ASSERT_EQ(b.read(c, c), c);
    ASSERT_EQ(b.write(c, c + 2), c + 2);
  }
  EXPECT_EQ(b.accesses(), 2u << 20);
  EXPECT_EQ(b.stall_cycles(), 0u);
  b.reset_counters();
  EXPECT_EQ(b.accesses(), 0u);
  EXPECT_EQ(b.bank_accesses(0), 0u);
}

TEST(ModelOnChipBuffer, SlightlyOutOfOrderAccessesWithinTheWindow) {
  OnChipBuffer b(buffer_spec(1024, 32), 16);
  EXPECT_EQ(b.window_cycles(), 16u);
  EXPECT_EQ(b.read(0, 100), 100u);
  EXPECT_EQ(b.read(0, 90), 90u);
  EXPECT_EQ(b.read(0, 90), 90u);
  EXPECT_EQ(b.read(0, 90), 91u);
  EXPECT_EQ(b.stall_cycles(), 1u);
  EXPECT_EQ(OnChipBuffer(buffer_spec(8, 8), 10).window_cycles(), 16u); // rounded up to a power of two
}

// An access older than the window: reported (the harness turns the report into a
// failure and an exception).
void access_older_than_the_window() {
  OnChipBuffer b(buffer_spec(1024, 32), 4);
  (void)b.read(0, 100);
  (void)b.read(0, 97); // still known
  try {
    (void)b.read(0, 10);
  } catch (const sc_core::sc_report&) {
  }
}

TEST(ModelOnChipBuffer, AccessOlderThanTheWindowIsAnError) {
  EXPECT_NONFATAL_FAILURE(access_older_than_the_window(), "is older than the port-reservation window");
}

void access_outside_the_buffer() {
  OnChipBuffer b(buffer_spec(16, 32));
  try {
    (void)b.read(16, 0);
  } catch (const sc_core::sc_report&) {
  }
}

TEST(ModelOnChipBuffer, AccessOutsideTheBufferIsAnError) {
  EXPECT_NONFATAL_FAILURE(access_outside_the_buffer(), "word 16 is outside its 16 words");
}

} // namespace
