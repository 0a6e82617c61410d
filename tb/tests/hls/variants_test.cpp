// The cycle model: the published design's latencies derived from its
// structure, checked against the paper's numbers; the fixed collision; the
// operator table as a parameter.
#include "hls/registry.hpp"
#include "hls/timing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace {

using namespace clothsoc::hls;

struct Phases {
  std::uint64_t copy_in = 0, update = 0, validate = 0, copy_out = 0;
  std::uint64_t total() const { return copy_in + update + validate + copy_out; }
};

Phases phases(const TimedVariant& v, std::uint32_t n, std::uint32_t iterations) {
  Phases p;
  p.copy_in = v.copy_in_cycles(n);
  p.copy_out = v.copy_out_cycles(n);
  for (const PhaseStep& s : v.compute_steps(n, iterations)) {
    (s.name == "update" ? p.update : p.validate) += s.cycles;
  }
  return p;
}

TEST(HlsVariants, PipelinedLoopRuleMatchesTheSpecsExample) {
  EXPECT_EQ(pipelined_cycles(1024, 1, 7), 1029u); // a 1031-cycle instance with the +2
  EXPECT_EQ(pipelined_cycles(0, 1, 7), 0u);
  EXPECT_EQ(pipelined_cycles(10, 2, 1), 19u); // max(IL-1, 1)
}

// Table 2 of the paper at 32x32, one iteration: 1026, 1038, 45741, 2050.
// copy_in and copy_out come out exactly; update is 4 cycles longer and validate
// 26 cycles shorter than published (docs/variants.md explains both).
TEST(HlsVariants, PaperTableTwoFromStructure) {
  const auto v = make_variant("paper");
  const Phases p = phases(*v, 32, 1);
  EXPECT_EQ(p.copy_in, 1026u);
  EXPECT_EQ(p.update, 1042u);
  EXPECT_EQ(p.validate, 45715u);
  EXPECT_EQ(p.copy_out, 2050u);
  EXPECT_LE(std::llabs(static_cast<long long>(p.update) - 1038), 4);
  EXPECT_LE(std::llabs(static_cast<long long>(p.validate) - 45741), 26);
  // The structure behind it: the collision's II comes from the indexing bug's
  // recurrence, the relax loops' II from the dual-port array.
  std::map<std::string, LoopTiming> loops;
  for (const LoopTiming& t : v->loop_timings(32)) {
    loops[t.name] = t;
  }
  EXPECT_EQ(loops["validate.collision"].ii, 31u);
  EXPECT_NE(loops["validate.collision"].ii_bound.find("recurrence"), std::string::npos);
  EXPECT_EQ(loops["validate.relax1"].ii, 2u);
  EXPECT_NE(loops["validate.relax1"].ii_bound.find("ports"), std::string::npos);
  EXPECT_EQ(loops["validate.relax1"].il, 44u);
  EXPECT_EQ(loops["update"].ii, 1u);
  EXPECT_EQ(loops["copy_out"].ii, 2u);
}

// The sweep within 0.5 % of the published milliseconds at 100 MHz.
TEST(HlsVariants, PaperSweepWithinHalfAPercentOfThePublishedLatencies) {
  const auto v = make_variant("paper");
  const std::map<std::uint32_t, double> published{
      {64, 1.998}, {128, 8.006}, {256, 32.065}, {512, 128.0}, {1024, 514.0}};
  for (const auto& [n, ms] : published) {
    const double got = static_cast<double>(phases(*v, n, 1).total()) * 1e-5;
    EXPECT_LT(std::fabs(got - ms) / ms, 0.005) << n << "x" << n << ": " << got << " ms against " << ms;
  }
  // "36x36, 96 iterations = 42.004 ms" is 32x32 at 96 iterations.
  const double got96 = static_cast<double>(phases(*v, 32, 96).total()) * 1e-5;
  EXPECT_LT(std::fabs(got96 - 42.004) / 42.004, 0.005) << got96;
}

TEST(HlsVariants, PaperResourcesAndFit) {
  const auto v = make_variant("paper");
  const Resources r32 = v->resources(32);
  EXPECT_EQ(r32.dsp, 203u); // update 30 + six relax loops 28 each + collision 5
  EXPECT_LT(std::fabs(double(r32.dsp) - 198.0) / 198.0, 0.10);
  EXPECT_EQ(r32.memory.bram18k, 36u);
  EXPECT_LT(std::fabs(double(r32.memory.bram18k) - 37.0) / 37.0, 0.10);
  EXPECT_TRUE(r32.fits(vu9p()));
  EXPECT_TRUE(v->resources(256).fits(vu9p()));
  for (std::uint32_t n : {512u, 1024u}) {
    const Resources r = v->resources(n);
    EXPECT_FALSE(r.fits(vu9p())) << n;
    EXPECT_NE(r.shortfall(vu9p()).find("short by"), std::string::npos) << r.shortfall(vu9p());
  }
}

TEST(HlsVariants, FixedCollisionRunsAtIiOne) {
  const auto fixed = make_variant("paper-fixed");
  const auto paper = make_variant("paper");
  std::map<std::string, LoopTiming> loops;
  for (const LoopTiming& t : fixed->loop_timings(32)) {
    loops[t.name] = t;
  }
  EXPECT_EQ(loops["validate.collision"].ii, 1u);
  // About 13 cycles per vertex and iteration at large N (the spec's estimate), against about 43.
  const double n2 = 1024.0 * 1024.0;
  const auto per_iteration = [&](const TimedVariant& v) {
    return double(phases(v, 1024, 2).validate - phases(v, 1024, 1).validate) / n2;
  };
  EXPECT_NEAR(per_iteration(*fixed), 13.0, 0.5);
  EXPECT_NEAR(per_iteration(*paper), 43.0, 0.5);
  EXPECT_NEAR(double(fixed->resources(32).dsp), 220.0, 22.0);
}

// The operator table is a parameter: a slower fdiv lengthens the relax chain and
// the collision recurrence by exactly the difference.
TEST(HlsVariants, OperatorOverrideChangesTheCycles) {
  OperatorTable slow = OperatorTable::vitis_ultrascale_plus();
  slow.apply_override("fdiv=12");
  const auto base = make_variant("paper");
  const auto v = make_variant("paper", slow);
  std::map<std::string, LoopTiming> a, b;
  for (const LoopTiming& t : base->loop_timings(32)) {
    a[t.name] = t;
  }
  for (const LoopTiming& t : v->loop_timings(32)) {
    b[t.name] = t;
  }
  EXPECT_EQ(b["validate.relax1"].il, a["validate.relax1"].il + 4);
  EXPECT_EQ(b["validate.collision"].ii, a["validate.collision"].ii + 4);
  EXPECT_THROW(slow.apply_override("fdiv"), std::invalid_argument);
  EXPECT_THROW(slow.apply_override("fdiv=x"), std::invalid_argument);
  EXPECT_THROW(slow.apply_override("warp=3"), std::invalid_argument);
  EXPECT_THROW(slow.apply_override("fdiv=0"), std::invalid_argument);
}

TEST(HlsVariants, UnknownVariantIsNamed) {
  try {
    (void)make_variant("warp");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown variant 'warp' (known: paper"), std::string::npos);
  }
}

} // namespace

namespace {

// One processing element at II=1 in coloured order: twelve colour loops (one
// pipeline fill each), about 6 cycles per vertex and iteration at large N, one
// set of operators however many loops.
TEST(HlsVariants, PipelinedRunsEachColourAtIiOne) {
  const auto v = make_variant("pipelined");
  EXPECT_EQ(v->functional_kernel(), "colored-gs");
  int colours = 0;
  for (const LoopTiming& t : v->loop_timings(64)) {
    if (t.name.rfind("validate.relax", 0) == 0) {
      ++colours;
      EXPECT_EQ(t.ii, 1u) << t.name;
      EXPECT_EQ(t.unit, "pe");
    }
  }
  EXPECT_EQ(colours, 12);
  const auto per_iteration = [&](std::uint32_t n) {
    return double(phases(*v, n, 2).validate - phases(*v, n, 1).validate) / (double(n) * n);
  };
  EXPECT_NEAR(per_iteration(1024), 6.0, 0.1);
  EXPECT_GT(per_iteration(32), per_iteration(1024)); // the fills weigh more on small meshes
  const Resources r = v->resources(512);
  EXPECT_TRUE(r.fits(vu9p())); // the paper's structure does not fit at 512x512
  EXPECT_LT(r.dsp, 200u);
  EXPECT_FALSE(v->resources(1024).fits(vu9p()));
}

} // namespace

namespace {

// P processing elements over row strips: the relax work per vertex and iteration
// drops to about 6/P plus the seams, the operators grow by P.
TEST(HlsVariants, MultiPeScalesWithItsElements) {
  const auto one = make_variant("pipelined");
  const auto four = make_variant("multi-pe");
  const auto eight = make_variant("multi-pe:8");
  EXPECT_EQ(four->name(), "multi-pe:4");
  const auto per_iteration = [&](const TimedVariant& v, std::uint32_t n) {
    return double(phases(v, n, 2).validate - phases(v, n, 1).validate) / (double(n) * n);
  };
  EXPECT_NEAR(per_iteration(*four, 1024), 6.0 / 4, 0.1);
  EXPECT_NEAR(per_iteration(*eight, 1024), 6.0 / 8, 0.1);
  EXPECT_LT(per_iteration(*eight, 1024), per_iteration(*four, 1024));
  EXPECT_GT(four->resources(32).dsp, 3 * one->resources(32).dsp);
  EXPECT_THROW((void)make_variant("multi-pe:0"), std::invalid_argument);
  EXPECT_THROW((void)make_variant("multi-pe:x"), std::invalid_argument);
}

} // namespace

namespace {

// Rows streamed through line buffers with D iterations fused: the only
// structure that holds 1024x1024 on the device; about 1/D cycles per vertex and
// iteration; the reference's result, bit for bit (it is the reference's Jacobi
// step per stage).
TEST(HlsVariants, StreamingFitsTheLargeMeshAndFusesIterations) {
  const auto v = make_variant("streaming");
  EXPECT_EQ(v->name(), "streaming:4");
  EXPECT_EQ(v->functional_kernel(), "reference");
  EXPECT_TRUE(v->streams());
  const Resources r = v->resources(1024);
  EXPECT_TRUE(r.fits(vu9p())) << r.shortfall(vu9p());
  EXPECT_GT(r.dsp, 1000u);
  EXPECT_LT(r.dsp, static_cast<unsigned>(vu9p().dsp));
  EXPECT_EQ(v->plan(64, 96).size(), 24u); // ceil(96 / 4) passes
  EXPECT_EQ(v->plan(64, 0).size(), 1u);   // the update alone still streams once
  const auto total = [&](std::uint32_t n, std::uint32_t k) {
    std::uint64_t c = 0;
    for (const PhaseStep& s : v->compute_steps(n, k)) {
      c += s.cycles;
    }
    return double(c);
  };
  const double n2 = 1024.0 * 1024.0;
  EXPECT_NEAR(total(1024, 96) / (96 * n2), 0.25, 0.01);
  const auto deep = make_variant("streaming:16");
  EXPECT_GT(deep->resources(32).dsp, v->resources(32).dsp);
  EXPECT_THROW((void)make_variant("streaming:0"), std::invalid_argument);
}

} // namespace

// The busy ports a trace shows: every buffer a loop names is one the variant
// declares, no buffer is shown busier than its ports allow, and the paper's
// relax loops keep two of each position array's two ports busy.
TEST(HlsVariants, BusyPortsNameDeclaredBuffersWithinTheirPorts) {
  for (const auto& info : variant_list()) {
    const auto v = make_variant(info.name);
    std::map<std::string, double> ports;
    for (const BufferSpec& b : v->buffers(64)) {
      ports[b.name] = 2.0 * b.partitions;
    }
    std::vector<LoopSpec> loops = {v->copy_in_loop(64), v->copy_out_loop(64)};
    for (const PlannedStep& s : v->plan(64, 2)) {
      if (s.is_loop) {
        loops.push_back(s.loop);
      }
    }
    bool any = false;
    for (const LoopSpec& l : loops) {
      const LoopTiming t = time_loop(l, v->operator_table());
      for (const auto& [buffer, busy] : buffer_ports_busy(l, t.ii)) {
        ASSERT_EQ(ports.count(buffer), 1u) << info.name << ": loop " << l.name << " names buffer " << buffer;
        EXPECT_GT(busy, 0.0) << info.name << " " << l.name << " " << buffer;
        EXPECT_LE(busy, ports[buffer] * l.copies) << info.name << " " << l.name << " " << buffer;
        any = true;
      }
    }
    EXPECT_TRUE(any) << info.name << " shows no busy ports at all";
  }
  const auto paper = make_variant("paper");
  for (const PhaseStep& s : paper->compute_steps(32, 1)) {
    if (s.name == "validate.relax1") {
      ASSERT_EQ(s.ports_busy.size(), 3u);
      EXPECT_EQ(s.ports_busy[0].first, "vertices.px");
      EXPECT_DOUBLE_EQ(s.ports_busy[0].second, 2.0); // 4 accesses at II=2
    }
  }
}

// What the kernel skipped, the hardware skips: the modelled latency drops by
// exactly the skipped loops' cycles (and the culling test costs its own loop).
TEST(HlsVariants, SkippedStagesCostNothingAndTheTestCostsItsLoop) {
  const auto paper = make_variant("paper");
  const auto total = [&](const FrameWork& w) {
    std::uint64_t c = 0;
    for (const PhaseStep& s : paper->compute_steps(32, w)) {
      c += s.cycles;
    }
    return c;
  };
  const std::uint64_t full = total(FrameWork{4, {}, false, false});
  std::uint64_t collision = 0;
  for (const LoopTiming& t : paper->loop_timings(32)) {
    if (t.name == "validate.collision") {
      collision = t.cycles;
    }
  }
  ASSERT_GT(collision, 0u);
  std::uint64_t bounds = 0;
  for (const PlannedStep& s : paper->plan(32, FrameWork{1, {1}, true, false})) {
    if (s.loop.role == LoopRole::Bounds) {
      bounds = time_loop(s.loop, paper->operators()).cycles;
    }
  }
  // II=1 (the OR carried from trip to trip is one select), IL = load 2 + fmul 2 +
  // fadd 3 + fadd 3 + fcmp 1 + select 1 = 12: 1023 + 11, + 2 for the instance.
  EXPECT_EQ(bounds, 1023u + 11u + 2u);
  EXPECT_EQ(total(FrameWork{4, {}, false, true}), full - 4 * collision);                        // no collider
  EXPECT_EQ(total(FrameWork{4, {0, 0, 0, 0}, true, false}), full - 4 * collision + 4 * bounds); // all culled
  EXPECT_EQ(total(FrameWork{4, {1, 1, 1, 1}, true, false}), full + 4 * bounds);                 // none culled
  EXPECT_EQ(total(FrameWork{4, {0, 1, 0, 1}, true, false}), full - 2 * collision + 4 * bounds);
  EXPECT_EQ(total(FrameWork{2, {}, false, false}), phases(*paper, 32, 2).update + phases(*paper, 32, 2).validate);
  // The fused designs project the collision inside the relax pipeline: nothing to skip.
  for (const char* name : {"pipelined", "multi-pe:4", "streaming:4"}) {
    const auto v = make_variant(name);
    std::uint64_t a = 0, b = 0;
    for (const PhaseStep& s : v->compute_steps(32, FrameWork{3, {}, false, false})) {
      a += s.cycles;
    }
    for (const PhaseStep& s : v->compute_steps(32, FrameWork{3, {0, 0, 0}, true, true})) {
      b += s.cycles;
    }
    EXPECT_EQ(a, b) << name;
  }
}

namespace {

// Sleeping hardware: the copy-in loop classifies each vertex at the same II
// (a deeper pipeline: the compare chain, the counter's read-modify-write), and
// the update walks the awake list: one trip per integrated vertex, the list
// read in front. Its buffers are real ones, allocated with the design's.
TEST(HlsVariants, SleepingUpdatesTheAwakeVerticesOnly) {
  const std::uint32_t n = 32;
  for (const char* name : {"paper", "paper-fixed", "pipelined", "multi-pe:4"}) {
    const auto v = make_variant(name);
    ASSERT_TRUE(v->can_sleep()) << name;
    const LoopTiming plain = time_loop(v->copy_in_loop(n), v->operators());
    const LoopTiming classify = time_loop(v->copy_in_loop(n, true), v->operators());
    EXPECT_EQ(classify.ii, plain.ii) << name;
    // The previous position's load 2, fsub 3, fcmp 1, select 1, select 1, iadd 1,
    // fcmp 1, store 1 = 11, against load_if 1 + store 1 = 2.
    EXPECT_EQ(classify.il, plain.il + 9) << name;
    EXPECT_EQ(classify.cycles, plain.cycles + 9) << name;

    const auto update_of = [&](const FrameWork& w) {
      for (const PlannedStep& s : v->plan(n, w)) {
        if (s.name == "update") {
          return time_loop(s.loop, v->operators());
        }
      }
      ADD_FAILURE() << name << ": no update step";
      return LoopTiming{};
    };
    const LoopTiming all = update_of(FrameWork{1, {}, false, false});
    FrameWork w{1, {}, false, false};
    w.sleep = true;
    w.integrated_rows.assign(n, n); // everything awake: the list read costs its latency
    const LoopTiming awake = update_of(w);
    EXPECT_EQ(awake.trips, all.trips) << name;
    EXPECT_EQ(awake.cycles, all.cycles + 2) << name; // a BRAM load
    // Rows 0..7 asleep: the paper walks 24 x 32 vertices; multi-pe:4 waits
    // for its fullest strip (rows 8..31: three full strips of 8 rows).
    std::fill(w.integrated_rows.begin(), w.integrated_rows.begin() + 8, 0u);
    const LoopTiming some = update_of(w);
    const bool pes = std::string(name) == "multi-pe:4";
    EXPECT_EQ(some.trips, pes ? 8u * n : 24u * n) << name;
    EXPECT_EQ(some.cycles, awake.cycles - (pes ? 0u : 8u * n)) << name;
    std::fill(w.integrated_rows.begin(), w.integrated_rows.end(), 0u);
    EXPECT_EQ(update_of(w).cycles, 0u) << name; // nothing awake: the loop does not run

    // The buffers: the previous input (3 x 32 bits), the counters (8 bits) and
    // the awake list (10-bit indices at 32x32) per vertex, with the design's.
    const auto extra = v->sleep_buffers(n);
    ASSERT_EQ(extra.size(), 5u) << name;
    EXPECT_EQ(extra[3].width_bits, 8u);
    EXPECT_EQ(extra[4].width_bits, 10u);
    const Resources plain_r = v->resources(n);
    const Resources sleep_r = v->resources(n, vu9p(), true);
    EXPECT_GT(sleep_r.memory.bram18k + sleep_r.memory.uram, plain_r.memory.bram18k + plain_r.memory.uram) << name;
    EXPECT_TRUE(sleep_r.fits(vu9p())) << name;
  }
  // The streaming designs' update is a stage of the pass: nothing to skip.
  EXPECT_FALSE(make_variant("streaming:4")->can_sleep());
}

} // namespace
