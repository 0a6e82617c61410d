// On-chip memory as the estimator counts it: block geometry and counts, the
// device, the allocator's fit and shortfall messages.
#include "hls/buffer_allocator.hpp"
#include "hls/device.hpp"

#include "tb/testing/helpers.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using namespace clothsoc::hls;

using clothsoc::testing::buffer_spec;

std::uint64_t bram(std::uint64_t depth, unsigned width, unsigned partitions = 1, bool sdp = false) {
  return count_blocks(buffer_spec(depth, width, partitions, MemoryKind::Bram, sdp)).blocks;
}

// ---- geometry

TEST(HlsMemory, BlockShapesHoldTheirBits) {
  for (const MemoryAspect& a : kBram18kAspects) {
    const std::uint64_t bits = a.depth * a.width_bits;
    EXPECT_TRUE(bits == 16384 || bits == kBram18kBits) << a.depth << "x" << a.width_bits;
    EXPECT_EQ(a.simple_dual_port, a.width_bits == 36) << "36 bits only as simple dual port in an 18 Kb block";
  }
  EXPECT_EQ(kBram18kBits, 18u * 1024u);
  EXPECT_EQ(kUramBits, 288u * 1024u);
  EXPECT_EQ(kUramAspect.depth * kUramAspect.width_bits, kUramBits);
}

TEST(HlsMemory, BramCountsOfKnownShapes) {
  // 1024 x 32: two 1K x18 side by side (or two 512 x36 deep; TDP wins the tie).
  const BlockCount c = count_blocks(buffer_spec(1024, 32));
  EXPECT_EQ(c.kind, MemoryKind::Bram);
  EXPECT_EQ(c.blocks, 2u);
  EXPECT_EQ(c.bank.aspect.depth, 1024u);
  EXPECT_EQ(c.bank.aspect.width_bits, 18u);
  EXPECT_EQ(c.bank.blocks_deep, 1u);
  EXPECT_EQ(c.bank.blocks_wide, 2u);
  EXPECT_EQ(bram(1024, 32, 1, true), 2u);
  EXPECT_FALSE(count_blocks(buffer_spec(1024, 32, 1, MemoryKind::Bram, true)).bank.aspect.simple_dual_port);

  // 1024 x 192 (a 24-byte vertex): ceil(192/18) = 11 in 1K x18. SDP 512 x36 would
  // take 2 x 6 = 12, so it stays 11 when SDP is allowed.
  EXPECT_EQ(bram(1024, 192), 11u);
  EXPECT_EQ(bram(1024, 192, 1, true), 11u);

  // 512 x 32: two 1K x18 in TDP, one 512 x36 in SDP.
  EXPECT_EQ(bram(512, 32), 2u);
  EXPECT_EQ(bram(512, 32, 1, true), 1u);
  EXPECT_TRUE(count_blocks(buffer_spec(512, 32, 1, MemoryKind::Bram, true)).bank.aspect.simple_dual_port);

  // Depth-limited shapes.
  EXPECT_EQ(bram(16384, 1), 1u);
  EXPECT_EQ(bram(16385, 1), 2u);
  EXPECT_EQ(bram(2048, 9), 1u);
  EXPECT_EQ(bram(4096, 72), 16u);
  EXPECT_EQ(bram(1, 1), 1u);

  // 262,144 x 192 (a 512 x 512 mesh): 2K x9 and 1K x18 both give 2,816; the shallower
  // grid (2K x9: 128 deep) is kept.
  const BlockCount big = count_blocks(buffer_spec(262144, 192));
  EXPECT_EQ(big.blocks, 2816u);
  EXPECT_EQ(big.bank.aspect.depth, 2048u);
  EXPECT_EQ(big.bank.blocks_deep, 128u);
}

TEST(HlsMemory, PartitionedBuffersCountPerBank) {
  // 1024 x 32 cyclic by 4: banks of 256 x 32. TDP: two 1K x18 each; SDP: one 512 x36.
  const BlockCount tdp = count_blocks(buffer_spec(1024, 32, 4));
  EXPECT_EQ(tdp.banks, 4u);
  EXPECT_EQ(tdp.bank_depth, 256u);
  EXPECT_EQ(tdp.blocks, 8u);
  EXPECT_EQ(bram(1024, 32, 4, true), 4u);
  // Uneven: 2049 x 18 by 2 -> banks of 1025 (2 blocks) and 1024 (1 block).
  const BlockCount uneven = count_blocks(buffer_spec(2049, 18, 2));
  EXPECT_EQ(uneven.blocks, 3u);
  EXPECT_EQ(uneven.bank_depth, 1025u);
  // Complete partitioning into registers-sized banks still costs one block each.
  EXPECT_EQ(bram(64, 32, 64, true), 64u);
}

TEST(HlsMemory, UramCounts) {
  EXPECT_EQ(count_blocks(buffer_spec(4096, 72, 1, MemoryKind::Uram)).blocks, 1u);
  EXPECT_EQ(count_blocks(buffer_spec(4097, 72, 1, MemoryKind::Uram)).blocks, 2u);
  EXPECT_EQ(count_blocks(buffer_spec(4096, 73, 1, MemoryKind::Uram)).blocks, 2u);
  EXPECT_EQ(count_blocks(buffer_spec(1024, 32, 1, MemoryKind::Uram)).blocks, 1u);
  EXPECT_EQ(count_blocks(buffer_spec(262144, 192, 1, MemoryKind::Uram)).blocks, 64u * 3u);
  EXPECT_EQ(count_blocks(buffer_spec(4096, 72, 4, MemoryKind::Uram)).blocks, 4u); // 4 banks of 1024 words
  // The same spec counted as the other kind.
  EXPECT_EQ(count_blocks(buffer_spec(4096, 72, 1, MemoryKind::Uram), MemoryKind::Bram).blocks, 16u);
}

TEST(HlsMemory, BlocksAlwaysHoldTheData) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 2000; ++i) {
    const std::uint64_t depth = 1 + rng() % 70000;
    const auto width = static_cast<unsigned>(1 + rng() % 300);
    const auto parts = static_cast<unsigned>(1 + rng() % std::min<std::uint64_t>(depth, 16));
    const bool sdp = rng() % 2 == 0;
    for (MemoryKind k : {MemoryKind::Bram, MemoryKind::Uram}) {
      const BlockCount c = count_blocks(buffer_spec(depth, width, parts, k, sdp));
      EXPECT_GE(c.bits(), depth * width) << depth << "x" << width << "/" << parts;
      // Never more than the naive one-aspect tiling.
      if (k == MemoryKind::Bram) {
        std::uint64_t naive = 0;
        for (unsigned b = 0; b < parts; ++b) {
          const std::uint64_t d = depth / parts + (b < depth % parts ? 1 : 0);
          naive += ((d + 1023) / 1024) * ((width + 17) / 18);
        }
        EXPECT_LE(c.blocks, naive);
      }
    }
  }
}

TEST(HlsMemory, AutoPicksTheSmallerShareOfTheDevice) {
  // 1024 x 32: 2 of 4,320 BRAM_18K (0.05%) vs 1 of 960 URAM (0.10%) -> BRAM.
  EXPECT_EQ(resolve_kind(buffer_spec(1024, 32, 1, MemoryKind::Auto)), MemoryKind::Bram);
  // 4096 x 72: 16 BRAM_18K (0.37%) vs 1 URAM (0.10%) -> URAM.
  EXPECT_EQ(resolve_kind(buffer_spec(4096, 72, 1, MemoryKind::Auto)), MemoryKind::Uram);
  EXPECT_EQ(count_blocks(buffer_spec(4096, 72, 1, MemoryKind::Auto)).kind, MemoryKind::Uram);
  // 1024 x 72: 4 BRAM_18K vs 1 URAM = 4.5 BRAM_18K's share -> BRAM.
  EXPECT_EQ(resolve_kind(buffer_spec(1024, 72, 1, MemoryKind::Auto)), MemoryKind::Bram);
  // A device without URAM.
  Device no_uram = vu9p();
  no_uram.uram = 0;
  EXPECT_EQ(resolve_kind(buffer_spec(4096, 72, 1, MemoryKind::Auto), no_uram), MemoryKind::Bram);
  // Fixed kinds are kept.
  EXPECT_EQ(resolve_kind(buffer_spec(4096, 72, 1, MemoryKind::Bram)), MemoryKind::Bram);
  // In bits BRAM never loses.
  for (std::uint64_t d : {1u, 100u, 1024u, 4096u, 5000u, 65536u}) {
    for (unsigned w : {1u, 8u, 32u, 72u, 96u, 192u}) {
      EXPECT_LE(count_blocks(buffer_spec(d, w)).bits(), count_blocks(buffer_spec(d, w, 1, MemoryKind::Uram)).bits());
    }
  }
}

TEST(HlsMemory, ReadLatencyDefaultsAndOverride) {
  EXPECT_EQ(read_latency(buffer_spec(1024, 32)), kBramReadLatency);
  EXPECT_EQ(read_latency(buffer_spec(4096, 72, 1, MemoryKind::Uram)), kUramReadLatency);
  EXPECT_EQ(read_latency(buffer_spec(4096, 72, 1, MemoryKind::Auto)), kUramReadLatency);
  BufferSpec s = buffer_spec(1024, 32);
  s.read_latency_cycles = 2;
  EXPECT_EQ(read_latency(s), 2u);
}

TEST(HlsMemory, InvalidSpecsAreRefused) {
  EXPECT_NE(validate(buffer_spec(0, 32)), "");
  EXPECT_NE(validate(buffer_spec(16, 0)), "");
  EXPECT_NE(validate(buffer_spec(16, 32, 0)), "");
  EXPECT_NE(validate(buffer_spec(16, 32, 17)), "");
  EXPECT_EQ(validate(buffer_spec(16, 32, 16)), "");
  EXPECT_THROW(count_blocks(buffer_spec(0, 32)), std::invalid_argument);
  EXPECT_THROW(allocate({buffer_spec(16, 0)}, vu9p()), std::invalid_argument);
  EXPECT_THROW(layout_bank(16, 32, MemoryKind::Auto, false), std::invalid_argument);
}

// ---- the device

TEST(HlsMemory, Vu9pTotals) {
  const Device d = vu9p();
  EXPECT_EQ(d.name, "VU9P");
  EXPECT_EQ(d.bram18k, 4320);
  EXPECT_EQ(d.uram, 960);
  EXPECT_EQ(d.dsp, 6840);
  EXPECT_EQ(d.lut, 1182240);
  EXPECT_EQ(d.ff, 2364480);
  EXPECT_EQ(d.slrs, 3);
  // 9.95 MB of BRAM, 35.4 MB of URAM (hls-timing.md).
  EXPECT_EQ(bram_bits(d), 79626240u);
  EXPECT_EQ(uram_bits(d), 283115520u);
  EXPECT_NEAR(static_cast<double>(bram_bits(d)) / 8e6, 9.95, 0.01);
  EXPECT_NEAR(static_cast<double>(uram_bits(d)) / 8e6, 35.4, 0.05);

  const Device slr = one_slr(d);
  EXPECT_EQ(slr.bram18k, 1440);
  EXPECT_EQ(slr.uram, 320);
  EXPECT_EQ(slr.dsp, 2280);
  EXPECT_EQ(slr.lut, 394080);
  EXPECT_EQ(slr.slrs, 1);
  EXPECT_EQ(slr.name, "VU9P/SLR");

  const Device part = scaled(d, 0.5);
  EXPECT_EQ(part.bram18k, 2160);
  EXPECT_EQ(part.uram, 480);
  EXPECT_EQ(part.ff, 1182240);
  EXPECT_EQ(part.name, "VU9P x0.5");
  EXPECT_EQ(scaled(d, 0.8, "kernel share").name, "kernel share");
}

// ---- the allocator

TEST(HlsMemory, ThousandsSeparators) {
  EXPECT_EQ(with_thousands(0), "0");
  EXPECT_EQ(with_thousands(999), "999");
  EXPECT_EQ(with_thousands(1000), "1,000");
  EXPECT_EQ(with_thousands(13824), "13,824");
  EXPECT_EQ(with_thousands(1234567), "1,234,567");
}

TEST(HlsMemory, SmallDesignFits) {
  // Three 32 x 32 vertex buffers of 24 bytes, plus a partitioned scratch.
  std::vector<BufferSpec> bufs = {buffer_spec(1024, 192), buffer_spec(1024, 192), buffer_spec(1024, 192),
                                  buffer_spec(1024, 32, 4, MemoryKind::Bram, true)};
  bufs[0].name = "vertices_in";
  bufs[1].name = "vertices_work";
  bufs[2].name = "vertices_out";
  bufs[3].name = "scratch";
  const Allocation a = allocate(bufs, vu9p(), "published 32x32");
  ASSERT_EQ(a.buffers.size(), 4u);
  EXPECT_EQ(a.buffers[0].bram18k(), 11u);
  EXPECT_EQ(a.buffers[3].bram18k(), 4u);
  EXPECT_EQ(a.bram18k, 37u);
  EXPECT_EQ(a.uram, 0u);
  EXPECT_TRUE(a.fits());
  EXPECT_EQ(a.shortfall(), "");
  EXPECT_NO_THROW(require_fit(a));
  EXPECT_NO_THROW(allocate_or_refuse(bufs, vu9p()));
  const std::string r = a.report();
  EXPECT_NE(r.find("vertices_work"), std::string::npos) << r;
  EXPECT_NE(r.find("total: 37 BRAM_18K of 4,320"), std::string::npos) << r;
  EXPECT_NE(r.find("fits"), std::string::npos) << r;
}

std::vector<BufferSpec> three_vertex_buffers(std::uint64_t vertices, MemoryKind kind) {
  return {buffer_spec(vertices, 192, 1, kind), buffer_spec(vertices, 192, 1, kind),
          buffer_spec(vertices, 192, 1, kind)};
}

TEST(HlsMemory, DesignThatDoesNotFitSaysByHowMuch) {
  // The published three-buffer structure at 512 x 512, all in BRAM: 3 x 2,816.
  const Allocation a = allocate(three_vertex_buffers(262144, MemoryKind::Bram), vu9p(), "published 512x512");
  EXPECT_EQ(a.bram18k, 8448u);
  EXPECT_FALSE(a.fits());
  EXPECT_FALSE(a.bram_fits());
  EXPECT_TRUE(a.uram_fits());
  EXPECT_EQ(a.shortfall(), "needs 8,448 BRAM_18K, the VU9P has 4,320: short by 4,128 (x2.0)");
  EXPECT_NE(a.report().find("does not fit: needs 8,448 BRAM_18K"), std::string::npos) << a.report();

  // 13,824 BRAM_18K (three 262,144 x 324-bit buffers: 4,608 each).
  const Allocation b = allocate({buffer_spec(262144, 324), buffer_spec(262144, 324), buffer_spec(262144, 324)}, vu9p());
  EXPECT_EQ(b.shortfall(), "needs 13,824 BRAM_18K, the VU9P has 4,320: short by 9,504 (x3.2)");

  // Refusing: the message names the design and the shortfall.
  try {
    require_fit(a);
    FAIL() << "require_fit accepted a design that does not fit";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "published 512x512 does not fit the VU9P: needs 8,448 BRAM_18K, the VU9P has 4,320: "
                           "short by 4,128 (x2.0)");
  }
  EXPECT_THROW(allocate_or_refuse(three_vertex_buffers(262144, MemoryKind::Bram), vu9p()), std::runtime_error);
}

TEST(HlsMemory, BothResourcesShort) {
  // 1024 x 1024 in the published structure, fixed kinds: far over both.
  std::vector<BufferSpec> bufs = three_vertex_buffers(1048576, MemoryKind::Bram);
  bufs.push_back(buffer_spec(1048576 * 4, 192, 1, MemoryKind::Uram)); // 1,024 x 3 URAM
  const Allocation a = allocate(bufs, vu9p());
  EXPECT_EQ(a.uram, 3072u);
  EXPECT_EQ(a.shortfall(), "needs 33,792 BRAM_18K, the VU9P has 4,320: short by 29,472 (x7.8); needs 3,072 URAM, "
                           "the VU9P has 960: short by 2,112 (x3.2)");
  Device tiny = vu9p();
  tiny.name = "tiny";
  tiny.uram = 0;
  EXPECT_EQ(allocate({buffer_spec(4096, 72, 1, MemoryKind::Uram)}, tiny).shortfall(),
            "needs 1 URAM, the tiny has none");
}

TEST(HlsMemory, AutoBuffersGoToUramAndFit) {
  // The same 512 x 512 structure with Auto: each buffer is 2,816 BRAM_18K or 192 URAM,
  // so URAM is the first choice and it fits (576 URAM).
  const Allocation a = allocate(three_vertex_buffers(262144, MemoryKind::Auto), vu9p());
  EXPECT_TRUE(a.fits()) << a.report();
  EXPECT_EQ(a.bram18k, 0u);
  EXPECT_EQ(a.uram, 576u);
  for (const BufferAllocation& b : a.buffers) {
    EXPECT_EQ(b.kind(), MemoryKind::Uram);
    EXPECT_FALSE(b.fallback);
    EXPECT_EQ(b.placed().kind, MemoryKind::Uram);
  }
  // 1024 x 1024 needs 3 x 768 = 2,304 URAM: does not fit even so.
  const Allocation big = allocate(three_vertex_buffers(1048576, MemoryKind::Auto), vu9p());
  EXPECT_FALSE(big.fits());
}

TEST(HlsMemory, UramFallbackWhenBramRunsOut) {
  // 1,200 buffers of 1024 x 72, Auto: each 4 BRAM_18K (first choice) or 1 URAM.
  // 4,800 BRAM_18K is 480 too many: 120 move to URAM.
  const std::vector<BufferSpec> bufs(1200, buffer_spec(1024, 72, 1, MemoryKind::Auto));
  const Allocation a = allocate(bufs, vu9p());
  EXPECT_TRUE(a.fits()) << a.shortfall();
  EXPECT_EQ(a.bram18k, 4320u);
  EXPECT_EQ(a.uram, 120u);
  int moved = 0;
  for (const BufferAllocation& b : a.buffers) {
    moved += b.fallback ? 1 : 0;
    EXPECT_EQ(b.fallback, b.kind() == MemoryKind::Uram);
  }
  EXPECT_EQ(moved, 120);
  // The same buffers fixed in BRAM do not move.
  const Allocation fixed = allocate(std::vector<BufferSpec>(1200, buffer_spec(1024, 72)), vu9p());
  EXPECT_EQ(fixed.shortfall(), "needs 4,800 BRAM_18K, the VU9P has 4,320: short by 480 (x1.1)");
}

TEST(HlsMemory, BramFallbackWhenUramRunsOut) {
  // 1,000 buffers of 4096 x 72, Auto: each 1 URAM (first choice) or 16 BRAM_18K.
  // 40 too many URAM: 40 move to BRAM (640 BRAM_18K).
  const Allocation a = allocate(std::vector<BufferSpec>(1000, buffer_spec(4096, 72, 1, MemoryKind::Auto)), vu9p());
  EXPECT_TRUE(a.fits()) << a.shortfall();
  EXPECT_EQ(a.uram, 960u);
  EXPECT_EQ(a.bram18k, 640u);
}

} // namespace
