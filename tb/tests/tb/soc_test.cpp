// The SoC end to end: the host drives the accelerator frame by frame; the
// positions it reads back are those of the native kernel, bit for bit; the
// kernel latency is the sum of its phases; every timing style gives the same
// times; bad input ends with an error the host can read, never a hang.
#include "hls/registry.hpp"
#include "kernel/grid.hpp"
#include "kernel/variants.hpp"
#include "model/accel/control_regs.hpp"
#include "tb/native_run.hpp"
#include "tb/soc.hpp"
#include "tb/soc_run.hpp"
#include "tb/sweep.hpp"

#include "tb/testing/helpers.hpp"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>
#include <systemc>
#include <tlm_utils/simple_initiator_socket.h>

#include <cctype>
#include <cstring>
#include <deque>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <unistd.h>

namespace {

using namespace clothsoc;

const std::string kScenesDir = CLOTHSOC_SCENES_DIR;

const auto& slurp = clothsoc::testing::read_file;

std::string temp_path(const std::string& name) {
  return clothsoc::testing::temp_path("soc_test", name);
}

TEST(Soc, SixtyPaperFramesMatchTheNativeKernelBitForBit) {
  const kernel::Scene scene = kernel::load_scene("paper", kScenesDir);
  const std::set<int> frames{0, 1, 10, 50, 60};
  tb::NativeRunOptions native;
  native.scene = scene;
  native.frames = 60;
  native.dump_path = temp_path("native");
  native.dump_frames = frames;
  tb::run_native(native);

  tb::SocRunOptions soc;
  soc.scene = scene;
  soc.frames = 60;
  soc.dump_path = temp_path("soc");
  soc.dump_frames = frames;
  const tb::SocRunResult r = tb::run_soc(soc);
  ASSERT_EQ(r.frames.size(), 60u);
  const std::string a = slurp(*native.dump_path);
  const std::string b = slurp(*soc.dump_path);
  EXPECT_GT(a.size(), 5u * 1024u * 20u);
  EXPECT_TRUE(a == b) << "the SoC's read-back positions differ from the native kernel's";
  // The kernel latency is the same every frame (it does not depend on the data),
  // and is the sum of its phases (load, update, validate, store).
  std::uint64_t sum = 0;
  for (const auto& p : r.phases) {
    if (p.name == "copy_in" || p.name == "update" || p.name == "validate" || p.name == "copy_out") {
      sum += p.cycles;
    }
  }
  for (const auto& f : r.frames) {
    EXPECT_EQ(f.kernel_cycles, r.frames.front().kernel_cycles);
    EXPECT_EQ(f.error, 0u);
  }
  EXPECT_EQ(r.frames.back().kernel_cycles, sum);
  // The host sees the kernel a little later than it ran (register and interrupt
  // latency), and the frame with its transfers later still.
  const auto& last = r.frames.back();
  EXPECT_GE(last.kernel_seen, sc_core::sc_time(10.0 * double(last.kernel_cycles), sc_core::SC_NS));
  EXPECT_GT(last.frame_time, last.kernel_seen);
  std::remove(native.dump_path->c_str());
  std::remove(soc.dump_path->c_str());
}

// A small job for the side-by-side tests: 3 frames of a 16x16 paper mesh, 4 iterations.
host::HostJob small_job(std::set<int> read_back = {3}) {
  kernel::Scene scene = kernel::load_scene("paper", kScenesDir);
  scene.n = 16;
  scene.iterations = 4;
  const kernel::State s = kernel::make_grid(scene);
  const auto packed = kernel::pack(s);
  host::HostJob job;
  job.resolution = 16;
  job.initial_image.resize(packed.size() * sizeof(kernel::PackedVertex));
  std::memcpy(job.initial_image.data(), packed.data(), job.initial_image.size());
  job.time_step = scene.dt;
  job.iterations = 4;
  job.bias = scene.relaxation;
  job.constraint_two = kernel::rest_lengths(s).edge;
  job.constraint_dia = kernel::rest_lengths(s).diagonal;
  job.frames = 3;
  job.read_back = std::move(read_back);
  return job;
}

void expect_same_times(const host::HostCpu& a, const host::HostCpu& b) {
  ASSERT_TRUE(a.finished()) << a.failure();
  ASSERT_TRUE(b.finished()) << b.failure();
  ASSERT_EQ(a.frames().size(), b.frames().size());
  for (std::size_t i = 0; i < a.frames().size(); ++i) {
    EXPECT_EQ(a.frames()[i].kernel_cycles, b.frames()[i].kernel_cycles) << "frame " << i + 1;
    EXPECT_EQ(a.frames()[i].kernel_seen, b.frames()[i].kernel_seen) << "frame " << i + 1;
    EXPECT_EQ(a.frames()[i].frame_time, b.frames()[i].frame_time) << "frame " << i + 1;
  }
}

// Two SoCs side by side in one simulation (SystemC elaborates once per process):
// the same traffic loosely timed with temporal decoupling and approximately
// timed ends at exactly the same times.
TEST(Soc, ApproximatelyTimedGivesTheLooselyTimedTimes) {
  tb::SocConfig lt;
  tb::SocConfig at = lt;
  at.accelerator.style = model::TimingStyle::ApproximatelyTimed;
  at.host.style = model::TimingStyle::ApproximatelyTimed;
  tb::Soc a("lt", lt, hls::make_variant("paper-fixed"), small_job());
  tb::Soc b("at", at, hls::make_variant("paper-fixed"), small_job());
  sc_core::sc_start();
  expect_same_times(a.host, b.host);
  EXPECT_EQ(a.ddr.bytes_read(), b.ddr.bytes_read());
  EXPECT_EQ(a.ddr.bytes_written(), b.ddr.bytes_written());
}

// DMI moves the host's data by pointer; its timing-only bursts keep the times
// of real bursts, and any quantum gives the same times.
TEST(Soc, DmiAndQuantumDoNotChangeTheTimes) {
  tb::SocConfig dmi;
  tb::SocConfig bursts = dmi;
  bursts.host.use_dmi = false;
  tb::SocConfig tiny_quantum = dmi;
  tiny_quantum.host.quantum = sc_core::sc_time(10, sc_core::SC_NS);
  tb::Soc a("dmi", dmi, hls::make_variant("paper-fixed"), small_job());
  tb::Soc b("bursts", bursts, hls::make_variant("paper-fixed"), small_job());
  tb::Soc c("tiny_quantum", tiny_quantum, hls::make_variant("paper-fixed"), small_job());
  sc_core::sc_start();
  expect_same_times(a.host, b.host);
  expect_same_times(a.host, c.host);
}

// Polling instead of the interrupt: the same kernel and the same positions.
TEST(Soc, PollingGivesTheSameKernelCycles) {
  tb::SocConfig irq;
  tb::SocConfig poll = irq;
  poll.host.use_interrupt = false;
  std::vector<std::uint8_t> img_a, img_b;
  auto ja = small_job();
  ja.on_frame = [&](int, const std::vector<std::uint8_t>& img) { img_a = img; };
  auto jb = small_job();
  jb.on_frame = [&](int, const std::vector<std::uint8_t>& img) { img_b = img; };
  tb::Soc a("irq", irq, hls::make_variant("paper-fixed"), std::move(ja));
  tb::Soc b("poll", poll, hls::make_variant("paper-fixed"), std::move(jb));
  sc_core::sc_start();
  ASSERT_TRUE(a.host.finished()) << a.host.failure();
  ASSERT_TRUE(b.host.finished()) << b.host.failure();
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(a.host.frames()[i].kernel_cycles, b.host.frames()[i].kernel_cycles);
  }
  EXPECT_FALSE(img_a.empty());
  EXPECT_EQ(img_a, img_b);
}

// Burst trains and replayed DDR epochs (SocConfig::trains) against every burst a
// payload of its own: for every variant, with and without the host's DMI and
// cycle-stepped, the same kernel cycles, phases, host times, DDR traffic and
// images, frame after frame (the later frames are replayed).
TEST(Soc, TrainsGiveTheBurstByBurstTimes) {
  struct Side {
    std::unique_ptr<tb::Soc> soc;
    std::vector<std::vector<std::uint8_t>> images;
  };
  std::deque<std::pair<Side, Side>> pairs; // stable: the callbacks keep pointers into it
  std::vector<std::string> labels;
  for (const auto& v : hls::variant_list()) {
    for (int mode = 0; mode < 3; ++mode) {
      const std::string label = v.name + (mode == 0 ? "_dmi" : mode == 1 ? "_bursts" : "_stepped");
      tb::SocConfig on;
      on.accelerator.kernel = hls::make_variant(v.name)->functional_kernel();
      on.host.use_dmi = mode != 1;
      on.accelerator.cycle_accurate = mode == 2;
      tb::SocConfig off = on;
      off.trains = false;
      pairs.emplace_back();
      for (auto [side, cfg, tag] :
           {std::tuple{&pairs.back().first, &on, "on_"}, std::tuple{&pairs.back().second, &off, "off_"}}) {
        host::HostJob job = small_job({1, 2, 3});
        job.iterations = 12; // streaming:4: three passes a frame
        auto* images = &side->images;
        job.on_frame = [images](int, const std::vector<std::uint8_t>& img) { images->push_back(img); };
        side->soc = std::make_unique<tb::Soc>((tag + label).c_str(), *cfg, hls::make_variant(v.name), std::move(job));
      }
      labels.push_back(label);
    }
  }
  sc_core::sc_start();
  std::uint64_t replayed = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    tb::Soc& a = *pairs[i].first.soc;
    tb::Soc& b = *pairs[i].second.soc;
    SCOPED_TRACE(labels[i]);
    expect_same_times(a.host, b.host);
    EXPECT_EQ(a.ddr.bytes_read(), b.ddr.bytes_read());
    EXPECT_EQ(a.ddr.bytes_written(), b.ddr.bytes_written());
    EXPECT_EQ(a.ddr.transactions(), b.ddr.transactions());
    EXPECT_EQ(pairs[i].first.images, pairs[i].second.images);
    EXPECT_EQ(pairs[i].first.images.size(), 3u);
    const auto& pa = a.accelerator.last_phases();
    const auto& pb = b.accelerator.last_phases();
    ASSERT_EQ(pa.size(), pb.size());
    for (std::size_t k = 0; k < pa.size(); ++k) {
      EXPECT_EQ(pa[k].name, pb[k].name);
      EXPECT_EQ(pa[k].cycles, pb[k].cycles) << pa[k].name;
    }
    EXPECT_GT(a.ddr.trains_served(), 0u);
    EXPECT_EQ(b.ddr.trains_served(), 0u);
    replayed += a.ddr.trains_replayed();
  }
  EXPECT_GT(replayed, 0u);
}

// --- bad input: an error status, an error bit the host reads, a clear message, no hang

void simulate_expecting_error() {
  try {
    sc_core::sc_start();
  } catch (const sc_core::sc_report&) {
  }
}

TEST(Soc, BadPointerIsReportedNotHung) {
  auto job = small_job();
  job.vertices_in_override = 0x4000'0000'0000ull; // nothing decodes it
  tb::Soc soc("soc", tb::SocConfig{}, hls::make_variant("paper-fixed"), std::move(job));
  EXPECT_NONFATAL_FAILURE(simulate_expecting_error(), "bad pointer");
  EXPECT_FALSE(soc.host.finished());
  ASSERT_EQ(soc.host.frames().size(), 1u);
  EXPECT_NE(soc.host.frames()[0].error & model::kErrBadPointer, 0u);
  EXPECT_NE(soc.host.failure().find("frame 1: the accelerator reports an error: bad pointer"), std::string::npos)
      << soc.host.failure();
}

// SLEEP_SPEED asks for hardware the design must be built with: on a design
// without it, or with a count the 8-bit counters cannot hold, the start is a
// bad argument.
TEST(Soc, SleepingWithoutItsHardwareIsRefused) {
  auto job = small_job();
  job.sleep_speed = 0.01f;
  job.sleep_steps = 10;
  tb::Soc soc("soc", tb::SocConfig{}, hls::make_variant("paper-fixed"), std::move(job));
  EXPECT_NONFATAL_FAILURE(simulate_expecting_error(), "bad argument");
  ASSERT_EQ(soc.host.frames().size(), 1u);
  EXPECT_NE(soc.host.frames()[0].error & model::kErrBadArgument, 0u);
}

TEST(Soc, SleepStepsBeyondTheCountersAreRefused) {
  auto job = small_job();
  job.sleep_speed = 0.01f;
  job.sleep_steps = 256;
  tb::SocConfig cfg;
  cfg.accelerator.sleep = true;
  tb::Soc soc("soc", cfg, hls::make_variant("paper-fixed"), std::move(job));
  EXPECT_NONFATAL_FAILURE(simulate_expecting_error(), "bad argument");
  EXPECT_NE(soc.host.frames().at(0).error & model::kErrBadArgument, 0u);
}

TEST(Soc, MeshTooLargeForTheBuffersIsRefused) {
  tb::SocConfig cfg;
  cfg.accelerator.max_resolution = 8;
  tb::Soc soc("soc", cfg, hls::make_variant("paper-fixed"), small_job());
  EXPECT_NONFATAL_FAILURE(simulate_expecting_error(), "mesh too large for the on-chip buffers");
  ASSERT_EQ(soc.host.frames().size(), 1u);
  EXPECT_NE(soc.host.frames()[0].error & model::kErrTooLarge, 0u);
}

TEST(Soc, BadRangeArgumentIsRefused) {
  auto job = small_job();
  job.range_override = 17;
  tb::Soc soc("soc", tb::SocConfig{}, hls::make_variant("paper-fixed"), std::move(job));
  EXPECT_NONFATAL_FAILURE(simulate_expecting_error(), "bad argument");
  ASSERT_EQ(soc.host.frames().size(), 1u);
  EXPECT_NE(soc.host.frames()[0].error & model::kErrBadArgument, 0u);
}

TEST(Soc, WatchdogEndsAWaitThatIsTooLong) {
  tb::SocConfig cfg;
  cfg.host.watchdog = sc_core::sc_time(1, sc_core::SC_US); // shorter than one frame
  tb::Soc soc("soc", cfg, hls::make_variant("paper-fixed"), small_job());
  EXPECT_NONFATAL_FAILURE(simulate_expecting_error(), "watchdog: no interrupt from the accelerator within 1 us");
  EXPECT_FALSE(soc.host.finished());
}

// A second ap_start while the kernel runs, and a register write past the map,
// from an initiator of the test's own on the interconnect.
SC_MODULE(RogueInitiator) {
  tlm_utils::simple_initiator_socket<RogueInitiator> socket{"socket"};
  tlm::tlm_response_status second_start = tlm::TLM_INCOMPLETE_RESPONSE;
  tlm::tlm_response_status out_of_range = tlm::TLM_INCOMPLETE_RESPONSE;
  std::uint32_t error_after = 0;

  SC_CTOR(RogueInitiator) {
    SC_THREAD(run);
  }

  tlm::tlm_response_status access(tlm::tlm_command cmd, std::uint64_t addr, std::uint32_t & v) {
    tlm::tlm_generic_payload p;
    p.set_command(cmd);
    p.set_address(addr);
    p.set_data_ptr(reinterpret_cast<unsigned char*>(&v));
    p.set_data_length(4);
    p.set_streaming_width(4);
    p.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    sc_core::sc_time d = sc_core::SC_ZERO_TIME;
    socket->b_transport(p, d);
    wait(d);
    return p.get_response_status();
  }

  void run() {
    using namespace model::reg;
    const std::uint64_t base = tb::kRegsBase;
    // Wait until the kernel is busy (ap_idle low), polling CTRL.
    for (std::uint32_t ctrl = kApIdle; ctrl & kApIdle;) {
      wait(sc_core::sc_time(100, sc_core::SC_NS));
      access(tlm::TLM_READ_COMMAND, base + kCtrl, ctrl);
    }
    std::uint32_t start = kApStart;
    second_start = access(tlm::TLM_WRITE_COMMAND, base + kCtrl, start);
    std::uint32_t junk = 0xdead;
    out_of_range = access(tlm::TLM_WRITE_COMMAND, base + 0x100, junk);
    access(tlm::TLM_READ_COMMAND, base + kError, error_after);
  }
};

TEST(Soc, StartWhileBusyAndOutOfRangeWriteAnswerErrors) {
  auto job = small_job();
  job.frames = 1;
  tb::Soc soc("soc", tb::SocConfig{}, hls::make_variant("paper-fixed"), std::move(job));
  RogueInitiator rogue("rogue");
  rogue.socket.bind(soc.bus.target);
  // The host then finds the error bits at the end of its frame and stops.
  EXPECT_NONFATAL_FAILURE(simulate_expecting_error(), "start while busy");
  EXPECT_EQ(rogue.second_start, tlm::TLM_COMMAND_ERROR_RESPONSE);
  EXPECT_EQ(rogue.out_of_range, tlm::TLM_ADDRESS_ERROR_RESPONSE);
  EXPECT_NE(rogue.error_after & model::kErrStartWhileBusy, 0u);
  EXPECT_NE(rogue.error_after & model::kErrRegisterAccess, 0u);
}

} // namespace

namespace {

// Through the SoC, the paper variant's kernel latency is its structure's: the
// DMA hides under the copy loops, and the phases are those of the cycle model.
TEST(Soc, PaperVariantKernelCyclesAreTheCycleModels) {
  tb::SocRunOptions opt;
  opt.scene = kernel::load_scene("paper", kScenesDir);
  opt.scene.iterations = 1;
  opt.frames = 2;
  opt.variant = "paper";
  const tb::SocRunResult r = tb::run_soc(opt);
  ASSERT_EQ(r.frames.size(), 2u);
  EXPECT_EQ(r.frames.back().kernel_cycles, 1026u + 1042u + 45715u + 2050u);
  std::map<std::string, std::uint64_t> got;
  for (const auto& p : r.phases) {
    got[p.name] = p.cycles;
  }
  EXPECT_EQ(got["copy_in"], 1026u);
  EXPECT_EQ(got["update"], 1042u);
  EXPECT_EQ(got["validate"], 45715u);
  EXPECT_EQ(got["copy_out"], 2050u);
  EXPECT_EQ(got["validate.collision"], 31744u);
}

} // namespace

namespace {

// The cycle-stepped mode steps every pipeline cycle by cycle with the ports
// arbitrated per cycle; its totals equal the closed-form model's exactly, for
// every variant, at 8x8 and 32x32 with one iteration and 16x16 with four.
TEST(Soc, CycleSteppedTotalsEqualTheFastModel) {
  struct Case {
    std::uint32_t n, iterations;
  };
  const Case cases[] = {{8, 1}, {32, 1}, {16, 4}};
  std::vector<std::unique_ptr<tb::Soc>> fast, stepped;
  std::vector<std::string> labels;
  for (const auto& v : hls::variant_list()) {
    for (const Case& c : cases) {
      kernel::Scene scene = kernel::load_scene("paper", kScenesDir);
      scene.n = static_cast<int>(c.n);
      scene.iterations = static_cast<int>(c.iterations);
      const kernel::State s = kernel::make_grid(scene);
      const auto packed = kernel::pack(s);
      host::HostJob job;
      job.resolution = c.n;
      job.initial_image.resize(packed.size() * sizeof(kernel::PackedVertex));
      std::memcpy(job.initial_image.data(), packed.data(), job.initial_image.size());
      job.time_step = scene.dt;
      job.iterations = c.iterations;
      job.bias = scene.relaxation;
      job.constraint_two = kernel::rest_lengths(s).edge;
      job.constraint_dia = kernel::rest_lengths(s).diagonal;
      job.frames = 1;
      const std::string label = v.name + "_" + std::to_string(c.n) + "_" + std::to_string(c.iterations);
      tb::SocConfig cfg;
      cfg.accelerator.kernel = hls::make_variant(v.name)->functional_kernel();
      fast.push_back(std::make_unique<tb::Soc>(("fast_" + label).c_str(), cfg, hls::make_variant(v.name), job));
      cfg.accelerator.cycle_accurate = true;
      stepped.push_back(
          std::make_unique<tb::Soc>(("stepped_" + label).c_str(), cfg, hls::make_variant(v.name), std::move(job)));
      labels.push_back(label);
    }
  }
  sc_core::sc_start();
  for (std::size_t i = 0; i < labels.size(); ++i) {
    ASSERT_TRUE(fast[i]->host.finished()) << labels[i] << ": " << fast[i]->host.failure();
    ASSERT_TRUE(stepped[i]->host.finished()) << labels[i] << ": " << stepped[i]->host.failure();
    EXPECT_EQ(stepped[i]->host.frames().at(0).kernel_cycles, fast[i]->host.frames().at(0).kernel_cycles) << labels[i];
    const auto& a = fast[i]->accelerator.last_phases();
    const auto& b = stepped[i]->accelerator.last_phases();
    ASSERT_EQ(a.size(), b.size()) << labels[i];
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].name, b[k].name) << labels[i];
      EXPECT_EQ(a[k].cycles, b[k].cycles) << labels[i] << " " << a[k].name;
    }
    EXPECT_GT(stepped[i]->accelerator.stepped_cycles(), 0u) << labels[i];
  }
}

} // namespace

namespace {

// The streaming variant through the SoC: no copy phases, its passes stream the
// mesh over the AXI port, and the positions read back are the reference's.
// `frames` frames of `scene` natively and through streaming:4 (reports per
// frame); the two final states must be the same bytes.
tb::SocRunResult streaming_matches_native(const kernel::Scene& scene, int frames, const std::string& label) {
  tb::NativeRunOptions native;
  native.scene = scene;
  native.frames = frames;
  native.dump_path = temp_path("native_" + label);
  native.dump_frames = {frames};
  tb::run_native(native);
  tb::SocRunOptions soc;
  soc.scene = scene;
  soc.frames = frames;
  soc.variant = "streaming";
  soc.soc.accelerator.kernel = "reference";
  soc.dump_path = temp_path("soc_" + label);
  soc.dump_frames = {frames};
  soc.per_frame = true;
  tb::SocRunResult r = tb::run_soc(soc);
  EXPECT_TRUE(slurp(*native.dump_path) == slurp(*soc.dump_path));
  std::remove(native.dump_path->c_str());
  std::remove(soc.dump_path->c_str());
  return r;
}

TEST(Soc, StreamingVariantReadsBackTheReference) {
  const tb::SocRunResult r = streaming_matches_native(kernel::load_scene("paper", kScenesDir), 12, "stream");
  std::map<std::string, std::uint64_t> got;
  for (const auto& p : r.phases) {
    got[p.name] = p.cycles;
  }
  EXPECT_EQ(got["copy_in"], 0u);
  EXPECT_EQ(got["copy_out"], 0u);
  EXPECT_EQ(got["validate"], r.frames.back().kernel_cycles);
  EXPECT_EQ(got["stream.pass"], r.frames.back().kernel_cycles);
}

// A frame whose early exit the kernel reports re-plans the streaming design's
// passes after the first one (a copy of each step is run: the re-plan once
// freed the step being run). Same positions as native; the exit saves the
// passes after the one it falls in (which runs its stages to the end), and
// culling saves nothing.
TEST(Soc, StreamingEarlyExitReplansItsPasses) {
  kernel::Scene scene = kernel::load_scene("paper", kScenesDir);
  scene.iterations = 12;
  scene.tolerance = 1e-3f;
  scene.cull_collision = true;
  const tb::SocRunResult r = streaming_matches_native(scene, 6, "stream_exit");
  // The early exit saves whole passes (streaming:4 fuses 4 iterations a pass).
  ASSERT_EQ(r.per_frame.size(), 6u);
  bool shorter = false;
  for (const tb::FrameReport& f : r.per_frame) {
    for (const auto& [what, cycles] : f.savings) {
      EXPECT_GE(cycles, 0) << what << " in frame " << f.frame << " of " << f.kernel_cycles;
      if (what == "collision") {
        EXPECT_EQ(cycles, 0) << "culling saves nothing on a design whose collision is a pipeline stage";
      }
      shorter = shorter || (what == "early_exit" && cycles > 0);
    }
  }
  EXPECT_TRUE(shorter) << "no frame exited early";
}

TEST(Soc, StreamingRefusesApproximateTiming) {
  tb::SocConfig cfg;
  cfg.accelerator.style = model::TimingStyle::ApproximatelyTimed;
  EXPECT_NONFATAL_FAILURE(
      {
        try {
          tb::Soc soc("soc", cfg, hls::make_variant("streaming"), host::HostJob{});
        } catch (const sc_core::sc_report&) {
        }
      },
      "modelled loosely timed only");
}

// A sweep point whose state becomes non-finite (a finite but absurd time step)
// is flagged with its first frame and vertex, in the point and in the report;
// the points that stay finite are not.
TEST(Sweep, NonFinitePointIsFlaggedInThePointAndTheReport) {
  tb::SweepOptions opt;
  opt.variants = {"paper"};
  opt.meshes = {8};
  kernel::Scene scene;
  scene.name = "absurd";
  scene.sphere = kernel::SphereCollider{};
  scene.dt = 1e23f;
  opt.scene = scene;
  const auto bad = tb::run_sweep(opt);
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_EQ(bad[0].non_finite_frame, 1);
  EXPECT_GE(bad[0].non_finite_vertex, 0);
  opt.scene.reset();
  const auto good = tb::run_sweep(opt);
  ASSERT_EQ(good.size(), 1u);
  EXPECT_EQ(good[0].non_finite_frame, -1);

  const std::string report = temp_path("sweep.csv");
  tb::write_sweep_report(report, {bad[0], good[0]}, {}, "test");
  std::istringstream csv(slurp(report));
  std::string header, row_bad, row_good;
  std::getline(csv, header);
  std::getline(csv, row_bad);
  std::getline(csv, row_good);
  EXPECT_TRUE(header.ends_with(",non_finite_frame,non_finite_vertex")) << header;
  EXPECT_TRUE(row_bad.ends_with(",1," + std::to_string(bad[0].non_finite_vertex))) << row_bad;
  EXPECT_TRUE(row_good.ends_with(",,")) << row_good;
  const std::string json = slurp(report.substr(0, report.size() - 4) + ".json");
  EXPECT_NE(json.find("\"non_finite_frame\": 1"), std::string::npos);
  EXPECT_NE(json.find("\"non_finite_frame\": null"), std::string::npos);
}

// Every connection of the SoC under a protocol checker (model/bus/protocol_checker.hpp):
// loosely and approximately timed, with and without DMI, by interrupt and by
// polling, for each variant (streaming is loosely timed only): no rule broken,
// and every checker saw traffic (the DDR and register connections, the host's
// and the accelerator's). One process per variant.
class SocProtocol : public ::testing::TestWithParam<std::string> {};

TEST_P(SocProtocol, EveryConnectionFollowsTheProtocol) {
  const std::string variant = GetParam();
  std::vector<std::unique_ptr<tb::Soc>> socs;
  std::vector<std::string> labels;
  for (const bool at : {false, true}) {
    if (at && hls::make_variant(variant)->streams()) {
      continue;
    }
    for (const bool dmi : {false, true}) {
      for (const bool irq : {false, true}) {
        tb::SocConfig cfg;
        cfg.protocol_checkers = true;
        const auto style = at ? model::TimingStyle::ApproximatelyTimed : model::TimingStyle::LooselyTimed;
        cfg.accelerator.style = style;
        cfg.accelerator.kernel = hls::make_variant(variant)->functional_kernel();
        cfg.accelerator.max_resolution = 16;
        cfg.host.style = style;
        cfg.host.use_dmi = dmi;
        cfg.host.use_interrupt = irq;
        const std::string label = std::string(at ? "at" : "lt") + (dmi ? "_dmi" : "") + (irq ? "_irq" : "_poll");
        socs.push_back(std::make_unique<tb::Soc>(label.c_str(), cfg, hls::make_variant(variant), small_job()));
        labels.push_back(label);
      }
    }
  }
  sc_core::sc_start();
  for (std::size_t i = 0; i < socs.size(); ++i) {
    ASSERT_TRUE(socs[i]->host.finished()) << labels[i] << ": " << socs[i]->host.failure();
    ASSERT_EQ(socs[i]->checkers.size(), 4u);
    for (const auto& c : socs[i]->checkers) {
      for (const auto& v : c->violations()) {
        ADD_FAILURE() << variant << " " << labels[i] << " " << c->name() << ": " << v.rule << ": " << v.detail;
      }
      EXPECT_GT(c->transactions(), 0u) << variant << " " << labels[i] << " " << c->name();
    }
  }
}

std::vector<std::string> every_variant() {
  std::vector<std::string> names;
  for (const auto& v : hls::variant_list()) {
    names.push_back(v.name);
  }
  return names;
}

INSTANTIATE_TEST_SUITE_P(Variants, SocProtocol, ::testing::ValuesIn(every_variant()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n = i.param;
                           for (char& c : n) {
                             c = std::isalnum(static_cast<unsigned char>(c)) != 0 ? c : '_';
                           }
                           return n;
                         });

} // namespace
