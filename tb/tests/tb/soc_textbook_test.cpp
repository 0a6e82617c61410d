// Every scene through the SoC: a variant carries the scene's datapath (the
// paper's, or the textbook's with its order, colliders, pins, damping, XPBD
// and substeps) and reads back what the native kernel of that order computes,
// bit for bit; or it refuses the scene before anything is simulated, naming what
// it lacks and the variants that can. The textbook arguments are registers the
// host writes and the accelerator checks (kErrBadArgument, kErrBadPointer).
#include "hls/registry.hpp"
#include "kernel/grid.hpp"
#include "kernel/scene.hpp"
#include "kernel/variants.hpp"
#include "model/accel/accelerator.hpp"
#include "model/accel/register_map.hpp"
#include "tb/soc.hpp"
#include "tb/soc_run.hpp"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>
#include <systemc>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

namespace {

using namespace clothsoc;

const std::string kScenesDir = CLOTHSOC_SCENES_DIR;

kernel::Scene scene_named(const std::string& name) {
  return kernel::load_scene(name, kScenesDir);
}

// The scenes of scenes/, and the textbook ones also in the orders they do not
// name (so that every design meets a scene of each order it carries).
std::vector<kernel::Scene> scenes_in_every_order() {
  std::error_code ec;
  std::vector<kernel::Scene> out;
  for (const std::string& name : kernel::scene_names(kScenesDir, ec)) {
    const kernel::Scene s = scene_named(name);
    out.push_back(s);
    if (s.model != kernel::Model::Textbook) {
      continue;
    }
    for (const kernel::Solver order :
         {kernel::Solver::Jacobi, kernel::Solver::GaussSeidel, kernel::Solver::ColoredGaussSeidel}) {
      if (order != s.solver) {
        kernel::Scene o = s;
        o.solver = order;
        o.name = s.name + "-" + kernel::to_string(order);
        out.push_back(o);
      }
    }
  }
  return out;
}

struct Case {
  kernel::Scene scene;
  std::string variant;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.scene.name << " on " << c.variant;
}

std::string identifier(std::string s) {
  for (char& c : s) {
    c = std::isalnum(static_cast<unsigned char>(c)) != 0 ? c : '_';
  }
  return s;
}

// Every (scene, order) x every variant that carries it x 16 and 32 vertices a side.
std::vector<Case> carried_cases() {
  std::vector<Case> cases;
  for (const kernel::Scene& base : scenes_in_every_order()) {
    for (const int n : {16, 32}) {
      kernel::Scene s = base;
      s.n = n;
      s.name = base.name + "-" + std::to_string(n);
      for (const hls::VariantInfo& v : hls::variant_list()) {
        if (tb::design_refusal(v.name, s).empty()) {
          cases.push_back({s, v.name});
        }
      }
    }
  }
  return cases;
}

bool same_bits(const kernel::Array& a, const kernel::Array& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * static_cast<std::size_t>(a.size())) == 0;
}

class SocEqualsNative : public ::testing::TestWithParam<Case> {};

// Three frames through the SoC (the host writes the scene's registers and the
// pin bitmap, the accelerator runs the design built for the scene's datapath)
// against three native frames of the kernel of the scene's order.
TEST_P(SocEqualsNative, BitForBit) {
  const Case& c = GetParam();
  constexpr int kFrames = 3;
  tb::SocRunOptions opt;
  opt.scene = c.scene;
  opt.variant = c.variant;
  opt.frames = kFrames;
  opt.soc.accelerator.kernel = c.scene.model == kernel::Model::Textbook
                                   ? kernel::default_kernel(c.scene)
                                   : hls::make_variant(c.variant)->functional_kernel();
  opt.soc.accelerator.max_resolution = static_cast<std::uint32_t>(c.scene.n);
  const tb::SocRunResult soc = tb::run_soc(opt);
  ASSERT_EQ(soc.frames.size(), static_cast<std::size_t>(kFrames));

  kernel::State s = kernel::make_grid(c.scene);
  auto k = kernel::make_kernel(opt.soc.accelerator.kernel, c.scene, s);
  for (int f = 0; f < kFrames; ++f) {
    k->frame(s);
  }
  const kernel::State& h = soc.last_state;
  EXPECT_TRUE(same_bits(h.x, s.x) && same_bits(h.y, s.y) && same_bits(h.z, s.z)) << "positions differ";
  EXPECT_TRUE(same_bits(h.vx, s.vx) && same_bits(h.vy, s.vy) && same_bits(h.vz, s.vz)) << "velocities differ";
  // The frame is the design's: a textbook one names its predict and velocity loops.
  for (const host::FrameRecord& r : soc.frames) {
    EXPECT_GT(r.kernel_cycles, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(ScenesByVariant, SocEqualsNative, ::testing::ValuesIn(carried_cases()),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return identifier(i.param.scene.name + "_" + i.param.variant);
                         });

// The skips of a textbook scene through the SoC (culling, early exit) and a
// plane for the sphere: drape at 32x32 over 45 frames, in every order, on
// every design that carries it, bit for bit against the native kernel, the
// cycles following the data. Sleeping: SleepingTextbookThroughTheSoc.
std::vector<Case> skip_cases() {
  const kernel::Scene drape = scene_named("drape");
  std::vector<Case> cases;
  for (const char* skip : {"cull", "tolerance", "plane"}) {
    for (const kernel::Solver order :
         {kernel::Solver::Jacobi, kernel::Solver::GaussSeidel, kernel::Solver::ColoredGaussSeidel}) {
      kernel::Scene s = drape;
      s.n = 32;
      s.frames = 45;
      s.solver = order;
      s.name = std::string("drape-") + skip + "-" + kernel::to_string(order);
      if (std::string(skip) == "cull") {
        s.cull_collision = true;
      } else if (std::string(skip) == "tolerance") {
        s.tolerance = 1e-5f;
      } else {
        s.sphere.reset();
        s.plane = kernel::PlaneCollider{{0.0f, 0.0f, 1.0f}, 1.5f}; // met at about frame 30
        s.cull_collision = true;
      }
      kernel::validate_scene(s, s.name);
      for (const hls::VariantInfo& v : hls::variant_list()) {
        if (tb::design_refusal(v.name, s).empty() &&
            hls::build_refusal(*tb::make_design(v.name, s), s.sleeps(), false).empty()) {
          cases.push_back({s, v.name});
        }
      }
    }
  }
  return cases;
}

class SkipsThroughTheSoc : public ::testing::TestWithParam<Case> {};

TEST_P(SkipsThroughTheSoc, BitForBit) {
  const Case& c = GetParam();
  tb::SocRunOptions opt;
  opt.scene = c.scene;
  opt.variant = c.variant;
  opt.frames = c.scene.frames;
  opt.per_frame = true;
  opt.soc.accelerator.kernel = kernel::default_kernel(c.scene);
  opt.soc.accelerator.max_resolution = static_cast<std::uint32_t>(c.scene.n);
  const tb::SocRunResult soc = tb::run_soc(opt);
  ASSERT_EQ(soc.frames.size(), static_cast<std::size_t>(c.scene.frames));
  kernel::State s = kernel::make_grid(c.scene);
  auto k = kernel::make_kernel(opt.soc.accelerator.kernel, c.scene, s);
  for (int f = 0; f < c.scene.frames; ++f) {
    k->frame(s);
  }
  const kernel::State& h = soc.last_state;
  EXPECT_TRUE(same_bits(h.x, s.x) && same_bits(h.y, s.y) && same_bits(h.z, s.z)) << "positions differ";
  EXPECT_TRUE(same_bits(h.vx, s.vx) && same_bits(h.vy, s.vy) && same_bits(h.vz, s.vz)) << "velocities differ";
  // The skips are data-dependent: the frames do not all take the same cycles,
  // but on a streaming design, whose passes run their stages whatever the data.
  if (hls::make_variant(c.variant)->streams()) {
    for (const tb::FrameReport& r : soc.per_frame) {
      EXPECT_EQ(r.kernel_cycles, soc.per_frame.front().kernel_cycles) << "frame " << r.frame;
    }
    return;
  }
  ASSERT_EQ(soc.per_frame.size(), soc.frames.size());
  std::uint64_t lo = soc.per_frame.front().kernel_cycles, hi = lo;
  for (const tb::FrameReport& r : soc.per_frame) {
    lo = std::min(lo, r.kernel_cycles);
    hi = std::max(hi, r.kernel_cycles);
  }
  EXPECT_LT(lo, hi) << "every frame took " << lo << " cycles";
}

INSTANTIATE_TEST_SUITE_P(Skips, SkipsThroughTheSoc, ::testing::ValuesIn(skip_cases()),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return identifier(i.param.scene.name + "_" + i.param.variant);
                         });

// A sleeping textbook scene: ground at 32x32 over 150 frames, K = 4 steps,
// a sleep speed below the scene's limit (nothing sleeps in mid-air), in the
// order `order`: the cloth lands on the plane at about frame 47 and comes to
// rest on it.
kernel::Scene resting_ground(kernel::Solver order) {
  kernel::Scene s = scene_named("ground");
  s.n = 32;
  s.frames = 150;
  s.solver = order;
  s.sleep_steps = 4;
  s.sleep_speed = 0.02f;
  s.name = "ground-sleeping-" + kernel::to_string(order);
  kernel::validate_scene(s, s.name);
  return s;
}

// Every design that keeps the mesh on chip and carries the scene's order.
std::vector<Case> sleeping_cases() {
  std::vector<Case> cases;
  for (const kernel::Solver order :
       {kernel::Solver::Jacobi, kernel::Solver::GaussSeidel, kernel::Solver::ColoredGaussSeidel}) {
    const kernel::Scene s = resting_ground(order);
    for (const hls::VariantInfo& v : hls::variant_list()) {
      if (tb::design_refusal(v.name, s).empty() && !tb::make_design(v.name, s)->streams()) {
        cases.push_back({s, v.name});
      }
    }
  }
  return cases;
}

// The work a native frame's stats say the hardware does (as the accelerator
// reads them: the iterations of each step, each step's awake vertices).
hls::FrameWork work_of(const kernel::FrameStats& st, std::uint32_t iterations) {
  hls::FrameWork w;
  w.iterations = 0;
  for (int i : st.iterations) {
    w.iterations += static_cast<std::uint32_t>(i);
  }
  w.step_iterations.assign(st.iterations.begin(), st.iterations.end());
  w.collided = st.collided;
  w.started = iterations;
  w.sleep = true;
  w.integrated_rows = st.integrated_rows;
  w.step_rows = st.step_rows;
  return w;
}

std::uint64_t compute_cycles(const hls::TimedVariant& v, std::uint32_t n, const hls::FrameWork& w) {
  std::uint64_t c = 0;
  for (const hls::PhaseStep& s : v.compute_steps(n, w)) {
    c += s.cycles;
  }
  return c;
}

class SleepingTextbookThroughTheSoc : public ::testing::TestWithParam<Case> {};

// The design built with its sleeping hardware reads back the native kernel's
// result bit for bit; every frame's kernel cycles are its copies plus the
// compute the native frame's awake lists give the design (each step's predict
// over that step's list); the "sleep" saving is the plain frame's compute
// less the sleeping one's, less the copy-in's extra; and the resting frames
// cost less than the falling ones.
TEST_P(SleepingTextbookThroughTheSoc, BitForBitAndTheRestingFramesCostLess) {
  const Case& c = GetParam();
  const kernel::Scene& s = c.scene;
  ASSERT_LT(s.sleep_speed, kernel::sleep_speed_limit(s));
  const auto n = static_cast<std::uint32_t>(s.n);
  // Natively: the frames' stats, and many integrations asleep.
  kernel::State native = kernel::make_grid(s);
  auto k = kernel::make_kernel(kernel::default_kernel(s), s, native);
  std::vector<kernel::FrameStats> stats;
  std::uint64_t slept = 0, integrated = 0;
  for (int f = 0; f < s.frames; ++f) {
    k->frame(native);
    stats.push_back(k->last_stats());
    slept += stats.back().slept;
    for (std::uint32_t r : stats.back().integrated_rows) {
      integrated += r;
    }
    ASSERT_EQ(stats.back().step_rows.size(), std::size_t{n} * static_cast<std::size_t>(s.substeps));
  }
  EXPECT_EQ(slept + integrated, std::uint64_t{n} * n * static_cast<std::uint64_t>(s.substeps * s.frames));
  EXPECT_GT(slept, integrated / 4) << slept << " of " << slept + integrated << " integrations slept";
  EXPECT_EQ(stats.front().slept, 0u); // nothing sleeps in mid-air

  tb::SocRunOptions opt;
  opt.scene = s;
  opt.variant = c.variant;
  opt.frames = s.frames;
  opt.per_frame = true;
  opt.soc.accelerator.kernel = kernel::default_kernel(s);
  opt.soc.accelerator.max_resolution = n;
  const tb::SocRunResult soc = tb::run_soc(opt);
  ASSERT_EQ(soc.per_frame.size(), static_cast<std::size_t>(s.frames));
  const kernel::State& h = soc.last_state;
  EXPECT_TRUE(same_bits(h.x, native.x) && same_bits(h.y, native.y) && same_bits(h.z, native.z)) << "positions differ";
  EXPECT_TRUE(same_bits(h.vx, native.vx) && same_bits(h.vy, native.vy) && same_bits(h.vz, native.vz))
      << "velocities differ";

  const auto design = tb::make_design(c.variant, s);
  const auto it = static_cast<std::uint32_t>(s.iterations);
  const std::int64_t classify_copy_in =
      static_cast<std::int64_t>(design->copy_in_cycles(n, true) - design->copy_in_cycles(n, false));
  std::int64_t copies = -1;
  for (std::size_t f = 0; f < stats.size(); ++f) {
    const hls::FrameWork w = work_of(stats[f], it);
    hls::FrameWork plain = w;
    plain.sleep = false;
    plain.integrated_rows.clear();
    plain.step_rows.clear();
    const std::uint64_t sleeping = compute_cycles(*design, n, w);
    // The frame's cycles beyond its compute: the copies, the same every frame.
    const std::int64_t rest = static_cast<std::int64_t>(soc.per_frame[f].kernel_cycles - sleeping);
    if (copies < 0) {
      copies = rest;
    }
    EXPECT_EQ(rest, copies) << "frame " << f + 1;
    std::int64_t saved = 0;
    bool found = false;
    for (const auto& [what, cycles] : soc.per_frame[f].savings) {
      if (what == "sleep") {
        saved = cycles;
        found = true;
      }
    }
    ASSERT_TRUE(found) << "frame " << f + 1 << ": no sleep saving recorded";
    EXPECT_EQ(saved, static_cast<std::int64_t>(compute_cycles(*design, n, plain)) -
                         static_cast<std::int64_t>(sleeping) - classify_copy_in)
        << "frame " << f + 1;
  }
  // The resting frames (the last ten) take fewer cycles than the falling ones (the first ten).
  std::uint64_t early = UINT64_MAX, late = 0;
  for (int f = 0; f < 10; ++f) {
    early = std::min(early, soc.per_frame[static_cast<std::size_t>(f)].kernel_cycles);
    late = std::max(late, soc.per_frame[static_cast<std::size_t>(s.frames - 1 - f)].kernel_cycles);
  }
  EXPECT_LT(late, early);
}

INSTANTIATE_TEST_SUITE_P(Designs, SleepingTextbookThroughTheSoc, ::testing::ValuesIn(sleeping_cases()),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return identifier(i.param.scene.name + "_" + i.param.variant);
                         });

// Every design that keeps the mesh on chip carries the sleeping scene in its
// order; the streaming designs refuse it (their predict and velocity are
// stages of the streamed pass), before anything is built and at elaboration.
TEST(SocTextbook, StreamingRefusesASleepingTextbookScene) {
  EXPECT_EQ(sleeping_cases().size(), 5u); // paper, paper-fixed, paper-banked, pipelined, multi-pe
  const kernel::Scene s = resting_ground(kernel::Solver::Jacobi);
  const std::vector<std::string> carrying = hls::variants_carrying(hls::Datapath::of(s));
  ASSERT_FALSE(carrying.empty());
  for (const std::string& v : carrying) {
    const auto design = tb::make_design(v, s);
    ASSERT_TRUE(design->streams()) << v;
    const std::string why = hls::build_refusal(*design, true, false);
    EXPECT_NE(why.find("variant " + v +
                       " has no sleeping hardware for the textbook frame: its predict and velocity are stages of "
                       "the streamed pass"),
              std::string::npos)
        << why;
  }
  tb::SocConfig cfg;
  cfg.accelerator.kernel = kernel::default_kernel(s);
  cfg.accelerator.max_resolution = static_cast<std::uint32_t>(s.n);
  cfg.accelerator.sleep = true;
  EXPECT_NONFATAL_FAILURE(
      {
        try {
          tb::Soc soc("soc", cfg, tb::make_design(carrying.front(), s), host::HostJob{});
        } catch (const sc_core::sc_report&) {
        }
      },
      "has no sleeping hardware for the textbook frame");
  // The paper's frame keeps its sleeping hardware, and so do the on-chip designs.
  EXPECT_EQ(hls::build_refusal(*hls::make_variant("paper"), true, false), "");
  EXPECT_EQ(hls::build_refusal(*tb::make_design("pipelined", resting_ground(kernel::Solver::ColoredGaussSeidel)), true,
                               false),
            "");
}

// Every textbook scene is carried by some design, and a design that cannot run
// a scene says what it lacks and offers those that can.
TEST(SocTextbook, EveryTextbookSceneHasADesignAndRefusalsOfferThem) {
  for (const kernel::Scene& s : scenes_in_every_order()) {
    std::vector<std::string> can, cannot;
    for (const hls::VariantInfo& v : hls::variant_list()) {
      (tb::design_refusal(v.name, s).empty() ? can : cannot).push_back(v.name);
    }
    EXPECT_FALSE(can.empty()) << s.name << ": no design carries it";
    EXPECT_EQ(can, hls::variants_carrying(hls::Datapath::of(s))) << s.name;
    if (can.empty()) {
      continue;
    }
    for (const std::string& v : cannot) {
      const std::string why = tb::design_refusal(v, s);
      EXPECT_NE(why.find("cannot run it: "), std::string::npos) << why;
      EXPECT_NE(why.find("variants that can: " + can.front()), std::string::npos) << why;
      EXPECT_THROW((void)tb::make_design(v, s), std::invalid_argument);
    }
  }
}

// ---- the registers, checked by the accelerator

// A 16x16 textbook frame of `scene` for the host, as run_soc writes it.
host::HostJob textbook_job(const kernel::Scene& scene, int frames = 2) {
  return tb::host_job(scene, kernel::make_grid(scene), frames);
}

kernel::Scene small(const std::string& name) {
  kernel::Scene s = scene_named(name);
  s.n = 16;
  return s;
}

// The first variant that carries `s` (the test is about the registers, not the design).
std::unique_ptr<hls::TimedVariant> design_for(const kernel::Scene& s) {
  const std::vector<std::string> can = hls::variants_carrying(hls::Datapath::of(s));
  if (can.empty()) {
    ADD_FAILURE() << s.name << ": no design carries it";
    return hls::make_variant("paper");
  }
  return tb::make_design(can.front(), s);
}

tb::SocConfig config_for(const kernel::Scene& s) {
  tb::SocConfig cfg;
  cfg.accelerator.kernel = kernel::default_kernel(s);
  cfg.accelerator.max_resolution = static_cast<std::uint32_t>(s.n);
  return cfg;
}

void simulate_expecting_error() {
  try {
    sc_core::sc_start();
  } catch (const sc_core::sc_report&) {
  }
}

// The first frame's ERROR bits of a job run on the design built for `built`.
std::uint32_t first_error(const kernel::Scene& built, host::HostJob job) {
  tb::Soc soc("soc", config_for(built), design_for(built), std::move(job));
  EXPECT_NONFATAL_FAILURE(simulate_expecting_error(), "the accelerator reports an error");
  EXPECT_FALSE(soc.host.finished());
  return soc.host.frames().empty() ? 0u : soc.host.frames().front().error;
}

TEST(SocTextbook, ATextbookFrameOnThePaperDesignIsABadArgument) {
  auto job = textbook_job(small("drape"));
  tb::SocConfig cfg;
  cfg.accelerator.max_resolution = 16;
  tb::Soc soc("soc", cfg, hls::make_variant("paper"), std::move(job));
  EXPECT_NONFATAL_FAILURE(simulate_expecting_error(), "bad argument");
  ASSERT_EQ(soc.host.frames().size(), 1u);
  EXPECT_NE(soc.host.frames()[0].error & model::kErrBadArgument, 0u);
}

TEST(SocTextbook, UnknownModelBitsAreABadArgument) {
  const kernel::Scene s = small("drape");
  auto job = textbook_job(s);
  job.model |= 1u << 20;
  EXPECT_NE(first_error(s, std::move(job)) & model::kErrBadArgument, 0u);
}

TEST(SocTextbook, AnOrderTheDesignWasNotBuiltForIsABadArgument) {
  const kernel::Scene s = small("drape");
  kernel::Scene other = s;
  other.solver = s.solver == kernel::Solver::Jacobi ? kernel::Solver::ColoredGaussSeidel : kernel::Solver::Jacobi;
  EXPECT_NE(first_error(s, textbook_job(other)) & model::kErrBadArgument, 0u);
}

TEST(SocTextbook, NonFiniteGravityIsABadArgument) {
  const kernel::Scene s = small("drape");
  auto job = textbook_job(s);
  job.gravity[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(first_error(s, std::move(job)) & model::kErrBadArgument, 0u);
}

TEST(SocTextbook, NegativeComplianceIsABadArgument) {
  const kernel::Scene s = small("drape-xpbd");
  auto job = textbook_job(s);
  job.compliance[2] = -1e-4f;
  EXPECT_NE(first_error(s, std::move(job)) & model::kErrBadArgument, 0u);
}

TEST(SocTextbook, ANonUnitPlaneNormalIsABadArgument) {
  const kernel::Scene s = small("ground");
  auto job = textbook_job(s);
  job.plane[2] = 2.0f;
  EXPECT_NE(first_error(s, std::move(job)) & model::kErrBadArgument, 0u);
}

TEST(SocTextbook, DampingOfOneOrMoreIsABadArgument) {
  const kernel::Scene s = small("drape");
  auto job = textbook_job(s);
  job.damping = 1.0f;
  EXPECT_NE(first_error(s, std::move(job)) & model::kErrBadArgument, 0u);
}

TEST(SocTextbook, ZeroSubstepsIsABadArgument) {
  const kernel::Scene s = small("drape");
  auto job = textbook_job(s);
  job.substeps = 0;
  EXPECT_NE(first_error(s, std::move(job)) & model::kErrBadArgument, 0u);
}

// XPBD with more than one iteration keeps a multiplier per constraint: a design
// built for one iteration a step has no buffer for them.
TEST(SocTextbook, MultipliersWithoutTheirBufferAreABadArgument) {
  kernel::Scene s = small("drape-xpbd");
  s.iterations = 1;
  auto job = textbook_job(s);
  job.iterations = 4;
  EXPECT_NE(first_error(s, std::move(job)) & model::kErrBadArgument, 0u);
}

// A pin bit past the last vertex names a pin outside the grid.
TEST(SocTextbook, APinOutsideTheGridIsABadArgumentAndNothingIsWritten) {
  kernel::Scene s = small("hanging");
  s.n = 15; // 225 vertices: bits 225..255 of the bitmap's last word lie outside
  auto job = textbook_job(s);
  job.pins.back() |= 0x80; // bit 255
  tb::Soc soc("soc", config_for(s), design_for(s), std::move(job));
  EXPECT_NONFATAL_FAILURE(simulate_expecting_error(), "bad argument");
  ASSERT_EQ(soc.host.frames().size(), 1u);
  EXPECT_NE(soc.host.frames()[0].error & model::kErrBadArgument, 0u);
  // The output buffer (the second, 4 KB-aligned after the first) is untouched.
  const std::uint64_t bytes = 15u * 15u * sizeof(kernel::PackedVertex);
  const std::uint64_t out = (bytes + 4095) / 4096 * 4096;
  EXPECT_TRUE(std::all_of(soc.ddr.data() + out, soc.ddr.data() + out + bytes, [](std::uint8_t b) { return b == 0; }));
}

TEST(SocTextbook, APinBitmapOutsideMemoryIsABadPointer) {
  const kernel::Scene s = small("hanging");
  auto job = textbook_job(s);
  job.pins_override = 0x4000'0000'0000ull; // nothing decodes it
  EXPECT_NE(first_error(s, std::move(job)) & model::kErrBadPointer, 0u);
}

TEST(SocTextbook, AMisalignedPinBitmapIsABadPointer) {
  const kernel::Scene s = small("hanging");
  auto job = textbook_job(s);
  job.pins_override = 0x2002;
  EXPECT_NE(first_error(s, std::move(job)) & model::kErrBadPointer, 0u);
}

std::uint64_t phase(const model::Accelerator& a, const std::string& name) {
  for (const model::PhaseRecord& p : a.last_phases()) {
    if (p.name == name) {
      return p.cycles;
    }
  }
  ADD_FAILURE() << "no phase " << name;
  return 0;
}

// SUBSTEPS is a register: the design built for 8 runs 16 (about twice the
// compute, the same copies), and reads back the native 16-substep result.
TEST(SocTextbook, SubstepsAreARegister) {
  const kernel::Scene s = small("drape");
  kernel::Scene twice = s;
  twice.substeps = 2 * s.substeps;
  host::HostJob once_job = textbook_job(s, 1), twice_job = textbook_job(twice, 1);
  once_job.read_back = twice_job.read_back = {1};
  kernel::State got;
  twice_job.on_frame = [&](int, const std::vector<std::uint8_t>& image) {
    got = kernel::unpack(16, reinterpret_cast<const kernel::PackedVertex*>(image.data()),
                         image.size() / sizeof(kernel::PackedVertex));
  };
  tb::Soc once("once", config_for(s), design_for(s), std::move(once_job));
  tb::Soc more("twice", config_for(s), design_for(s), std::move(twice_job));
  sc_core::sc_start();
  ASSERT_TRUE(once.host.finished()) << once.host.failure();
  ASSERT_TRUE(more.host.finished()) << more.host.failure();
  EXPECT_EQ(more.accelerator.schedule().datapath().substeps, static_cast<std::uint32_t>(twice.substeps));
  EXPECT_EQ(phase(once.accelerator, "copy_in"), phase(more.accelerator, "copy_in"));
  EXPECT_EQ(phase(once.accelerator, "copy_out"), phase(more.accelerator, "copy_out"));
  const auto compute = [](const model::Accelerator& a) {
    return static_cast<double>(phase(a, "update") + phase(a, "validate"));
  };
  EXPECT_GT(compute(more.accelerator), 1.9 * compute(once.accelerator));
  EXPECT_LE(compute(more.accelerator), 2.0 * compute(once.accelerator));
  kernel::State s2 = kernel::make_grid(twice);
  kernel::make_kernel(kernel::default_kernel(twice), twice, s2)->frame(s2);
  EXPECT_TRUE(same_bits(got.x, s2.x) && same_bits(got.z, s2.z) && same_bits(got.vz, s2.vz));
}

class TextbookTiming : public ::testing::TestWithParam<std::string> {};

// Loosely timed, approximately timed (where the design is modelled so) and
// cycle-stepped give a textbook frame the same cycles, as they do the paper's.
TEST_P(TextbookTiming, EveryStyleGivesTheSameCycles) {
  kernel::Scene s = small("drape");
  s.substeps = 2;
  s.solver =
      hls::make_variant(GetParam())->datapath_refusal(hls::Datapath::of(s)).empty() ? s.solver : kernel::Solver::Jacobi;
  tb::SocConfig lt = config_for(s), at = config_for(s), stepped = config_for(s);
  at.accelerator.style = at.host.style = model::TimingStyle::ApproximatelyTimed;
  stepped.accelerator.cycle_accurate = true;
  const bool with_at = hls::build_refusal(*hls::make_variant(GetParam()), false, true).empty();
  tb::Soc a("lt", lt, tb::make_design(GetParam(), s), textbook_job(s, 2));
  tb::Soc c("stepped", stepped, tb::make_design(GetParam(), s), textbook_job(s, 2));
  std::unique_ptr<tb::Soc> b;
  if (with_at) {
    b = std::make_unique<tb::Soc>("at", at, tb::make_design(GetParam(), s), textbook_job(s, 2));
  }
  sc_core::sc_start();
  ASSERT_TRUE(a.host.finished() && c.host.finished()) << a.host.failure() << c.host.failure();
  for (std::size_t f = 0; f < 2; ++f) {
    EXPECT_EQ(a.host.frames().at(f).kernel_cycles, c.host.frames().at(f).kernel_cycles) << "frame " << f + 1;
    if (b) {
      EXPECT_EQ(a.host.frames().at(f).kernel_cycles, b->host.frames().at(f).kernel_cycles) << "frame " << f + 1;
    }
  }
}

// A sleeping textbook frame: the cloth starts lying on the plane (2 steps a
// frame, K = 2), so frame 1's steps run every vertex and frame 2's none: the
// three styles agree on both, and the resting frame is the shorter.
class SleepingTextbookTiming : public ::testing::TestWithParam<std::string> {};

TEST_P(SleepingTextbookTiming, ASleepingFrameGivesTheSameCyclesInEveryStyle) {
  kernel::Scene s = small("ground");
  s.substeps = 2;
  s.plane->offset = s.height; // the plane under the cloth as it starts
  s.sleep_steps = 2;
  s.sleep_speed = 0.01f;
  for (const kernel::Solver order :
       {kernel::Solver::Jacobi, kernel::Solver::GaussSeidel, kernel::Solver::ColoredGaussSeidel}) {
    kernel::Scene o = s;
    o.solver = order;
    if (tb::design_refusal(GetParam(), o).empty()) {
      s = o; // the order the design carries
    }
  }
  kernel::validate_scene(s, "ground, resting");
  if (!hls::build_refusal(*tb::make_design(GetParam(), s), true, false).empty()) {
    EXPECT_TRUE(hls::make_variant(GetParam())->streams()) << GetParam() << " refuses to sleep";
    return;
  }
  host::HostJob job = textbook_job(s, 2);
  job.sleep_speed = s.sleep_speed;
  job.sleep_steps = static_cast<std::uint32_t>(s.sleep_steps);
  tb::SocConfig lt = config_for(s), at = config_for(s), stepped = config_for(s);
  lt.accelerator.sleep = at.accelerator.sleep = stepped.accelerator.sleep = true;
  at.accelerator.style = at.host.style = model::TimingStyle::ApproximatelyTimed;
  stepped.accelerator.cycle_accurate = true;
  tb::Soc a("lt", lt, tb::make_design(GetParam(), s), job);
  tb::Soc b("at", at, tb::make_design(GetParam(), s), job);
  tb::Soc c("stepped", stepped, tb::make_design(GetParam(), s), job);
  sc_core::sc_start();
  ASSERT_TRUE(a.host.finished() && b.host.finished() && c.host.finished())
      << a.host.failure() << b.host.failure() << c.host.failure();
  for (std::size_t f = 0; f < 2; ++f) {
    EXPECT_EQ(a.host.frames().at(f).kernel_cycles, c.host.frames().at(f).kernel_cycles) << "frame " << f + 1;
    EXPECT_EQ(a.host.frames().at(f).kernel_cycles, b.host.frames().at(f).kernel_cycles) << "frame " << f + 1;
  }
  EXPECT_LT(a.host.frames().at(1).kernel_cycles, a.host.frames().at(0).kernel_cycles);
}

std::vector<std::string> textbook_designs() {
  std::vector<std::string> names;
  kernel::Scene s = small("drape");
  for (const hls::VariantInfo& v : hls::variant_list()) {
    kernel::Scene j = s;
    j.solver = kernel::Solver::Jacobi;
    if (tb::design_refusal(v.name, s).empty() || tb::design_refusal(v.name, j).empty()) {
      names.push_back(v.name);
    }
  }
  return names;
}

INSTANTIATE_TEST_SUITE_P(Designs, TextbookTiming, ::testing::ValuesIn(textbook_designs()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return identifier(i.param); });

std::vector<std::string> every_design() {
  std::vector<std::string> names;
  for (const hls::VariantInfo& v : hls::variant_list()) {
    names.push_back(v.name);
  }
  return names;
}

INSTANTIATE_TEST_SUITE_P(Designs, SleepingTextbookTiming, ::testing::ValuesIn(every_design()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return identifier(i.param); });

} // namespace
