// The textbook datapath in the designs (hls/datapath.hpp): its cycles follow
// from the loops each design builds for it (a change of the scene changes the
// structure, and the cycles follow the structure: never a fitted constant),
// every design carries an (order x feature) datapath or refuses it naming what
// it lacks, and the paper's datapath is left as it was. docs/textbook-hw.md's
// tables are rendered here (CLOTHSOC_UPDATE_DOCS=1 rewrites them).
#include "hls/library.hpp"
#include "hls/registry.hpp"
#include "tb/testing/docs.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace {

using namespace clothsoc::hls;
using clothsoc::kernel::Rsqrt;
using clothsoc::kernel::Solver;

const std::string kDoc = CLOTHSOC_SOURCE_DIR "/docs/textbook-hw.md";

// A textbook datapath in `order` with a sphere (the features default off).
Datapath textbook(Solver order, std::uint32_t substeps = 1) {
  Datapath d;
  d.textbook = true;
  d.order = order;
  d.sphere = true;
  d.substeps = substeps;
  return d;
}

// The order each design carries.
Solver order_of(const std::string& design) {
  if (design.rfind("streaming", 0) == 0) {
    return Solver::Jacobi;
  }
  if (design == "pipelined" || design.rfind("multi-pe", 0) == 0) {
    return Solver::ColoredGaussSeidel;
  }
  return Solver::GaussSeidel;
}

std::unique_ptr<TimedVariant> built(const std::string& design, const Datapath& d) {
  auto v = make_variant(design);
  v->set_datapath(d);
  return v;
}

FrameWork work(std::uint32_t iterations) {
  FrameWork w;
  w.iterations = iterations;
  return w;
}

std::uint64_t compute(const TimedVariant& v, std::uint32_t n, const FrameWork& w) {
  std::uint64_t c = 0;
  for (const PhaseStep& s : v.compute_steps(n, w)) {
    c += s.cycles;
  }
  return c;
}

std::map<std::string, LoopTiming> loops_of(const TimedVariant& v, std::uint32_t n) {
  std::map<std::string, LoopTiming> m;
  for (const LoopTiming& t : v.loop_timings(n)) {
    m[t.name] = t;
  }
  return m;
}

bool has_buffer(const TimedVariant& v, std::uint32_t n, const std::string& name) {
  for (const BufferSpec& b : v.built_buffers(n, false)) {
    if (b.name == name) {
      return true;
    }
  }
  return false;
}

// Every registered design with its default parameter.
std::vector<std::string> designs() {
  std::vector<std::string> out;
  for (const VariantInfo& i : variant_list()) {
    out.push_back(i.name);
  }
  return out;
}

// Doubling the steps doubles the compute (each step its predict, iterations and
// velocity), and the copies stay once a frame.
TEST(HlsTextbook, SubstepsMultiplyTheComputeNotTheCopies) {
  for (const std::string& name : designs()) {
    const auto two = built(name, textbook(order_of(name), 2));
    const auto four = built(name, textbook(order_of(name), 4));
    // 4 iterations: the streaming design's four stages take a step a pass.
    EXPECT_EQ(compute(*four, 32, work(4)), 2 * compute(*two, 32, work(4))) << name;
    EXPECT_EQ(four->copy_in_cycles(32), two->copy_in_cycles(32)) << name;
    EXPECT_EQ(four->copy_out_cycles(32), two->copy_out_cycles(32)) << name;
    if (!two->streams()) {
      EXPECT_GT(two->copy_in_cycles(32), 0u) << name;
    }
  }
}

// An on-chip frame: per step a predict loop, per iteration the solve's loops,
// the collision loop and the overhead, then a velocity loop.
TEST(HlsTextbook, AnOnChipStepIsPredictSolveVelocity) {
  const auto v = built("paper-fixed", textbook(Solver::GaussSeidel, 2));
  std::vector<std::string> names;
  for (const PlannedStep& s : v->plan(8, work(1))) {
    names.push_back(s.name);
  }
  const std::vector<std::string> step = {
      "predict",         "validate.relax1", "validate.relax2",    "validate.relax3",   "validate.relax4",
      "validate.relax5", "validate.relax6", "validate.collision", "validate.overhead", "velocity"};
  std::vector<std::string> want = step;
  want.insert(want.end(), step.begin(), step.end());
  EXPECT_EQ(names, want);
  EXPECT_STREQ(phase_name(Phase::Predict), "predict");
  EXPECT_STREQ(phase_name(Phase::Velocity), "velocity");
  EXPECT_EQ(static_cast<int>(Phase::Predict), 7); // appended: the trace's old codes keep their meaning
  EXPECT_EQ(static_cast<int>(Phase::Velocity), 8);
}

// The exact rsqrt is an fsqrt then an fdiv: deeper than the Quake unit (its
// integer estimate and one Newton step: fmul, fmul, fmul, fsub, fmul) by the
// operator table's difference, and without the Quake unit's DSP.
TEST(HlsTextbook, ExactRsqrtIsDeeperThanQuake) {
  const OperatorTable ops = OperatorTable::vitis_ultrascale_plus();
  const int exact = int(ops.at("fsqrt").latency + ops.at("fdiv").latency);
  const int quake = int(4 * ops.at("fmul").latency + ops.at("fsub").latency);
  for (const std::string name : {"paper-fixed", "pipelined"}) {
    Datapath d = textbook(order_of(name));
    const auto q = loops_of(*built(name, d), 32);
    d.rsqrt = Rsqrt::Exact;
    const auto e = loops_of(*built(name, d), 32);
    EXPECT_EQ(int(e.at("validate.relax1").il) - int(q.at("validate.relax1").il), exact - quake) << name;
    EXPECT_LT(e.at("validate.relax1").dsp, q.at("validate.relax1").dsp) << name;
  }
}

// XPBD puts an fdiv on the chain where PBD multiplies by 1/(w_a + w_b), and an
// fadd beside it (fewer DSP, more fabric); keeping multipliers (more than one iteration a step) adds
// their operators and a buffer of one word a constraint, and only then.
TEST(HlsTextbook, XpbdAddsDepthDspAndTheMultipliersBuffer) {
  const OperatorTable ops = OperatorTable::vitis_ultrascale_plus();
  for (const std::string& name : designs()) {
    Datapath d = textbook(order_of(name));
    const auto pbd = built(name, d);
    d.compliance = true;
    const auto xpbd = built(name, d);
    d.multipliers = true;
    const auto kept = built(name, d);
    // The divider is fabric (0 DSP in the operator table) where the multiply by
    // 1/(w_a + w_b) was 3 DSP: XPBD alone trades DSP for LUTs.
    // (The streaming design counts its stages' DSP only.)
    if (!pbd->streams()) {
      EXPECT_GT(xpbd->resources(32).lut, pbd->resources(32).lut) << name;
    }
    EXPECT_GT(kept->resources(32).dsp, xpbd->resources(32).dsp) << name;
    EXPECT_GT(kept->resources(32).dsp, pbd->resources(32).dsp) << name;
    EXPECT_FALSE(has_buffer(*pbd, 32, "xpbd.lambda")) << name;
    EXPECT_FALSE(has_buffer(*xpbd, 32, "xpbd.lambda")) << name;
    EXPECT_TRUE(has_buffer(*kept, 32, "xpbd.lambda")) << name;
    if (!pbd->streams()) {
      const int deeper = int(ops.at("fdiv").latency) - int(ops.at("fmul").latency);
      EXPECT_EQ(int(loops_of(*xpbd, 32).at("validate.relax1").il) - int(loops_of(*pbd, 32).at("validate.relax1").il),
                deeper)
          << name;
    } else {
      EXPECT_GT(compute(*xpbd, 32, work(1)), compute(*pbd, 32, work(1))) << name;
    }
  }
}

// Pins are a bitmap of one bit a vertex (written as the mesh is copied in,
// read where a vertex moves).
TEST(HlsTextbook, PinsAddABitmap) {
  for (const std::string& name : designs()) {
    Datapath d = textbook(order_of(name));
    EXPECT_FALSE(has_buffer(*built(name, d), 32, "pins")) << name;
    d.pins = true;
    const auto v = built(name, d);
    bool found = false;
    for (const BufferSpec& b : v->built_buffers(32, false)) {
      if (b.name == "pins") {
        found = true;
        EXPECT_EQ(b.width_bits, 1u);
        EXPECT_EQ(b.depth, 32u * 32u);
      }
    }
    EXPECT_TRUE(found) << name;
    EXPECT_TRUE(v->resources(32).fits(vu9p())) << name;
  }
}

// The feature combinations a test walks: each of the datapath's switches alone.
std::vector<std::pair<std::string, Datapath>> variations(Solver order) {
  std::vector<std::pair<std::string, Datapath>> out;
  const Datapath base = textbook(order);
  out.emplace_back("sphere", base);
  Datapath d = base;
  d.sphere = false;
  out.emplace_back("no collider", d);
  d = base;
  d.plane = true;
  out.emplace_back("sphere and plane", d);
  d = base;
  d.rsqrt = Rsqrt::Exact;
  out.emplace_back("exact rsqrt", d);
  d = base;
  d.pins = true;
  out.emplace_back("pins", d);
  d = base;
  d.damping = true;
  out.emplace_back("damping", d);
  d = base;
  d.compliance = true;
  out.emplace_back("XPBD", d);
  d.multipliers = true;
  out.emplace_back("XPBD with multipliers", d);
  d = base;
  d.substeps = 3;
  out.emplace_back("3 substeps", d);
  return out;
}

// Every design carries each datapath or refuses it with a clause naming what
// it lacks and the order it runs; what it carries it times (plan and
// compute_steps one for one, every buffer a loop names one it declares).
TEST(HlsTextbook, EveryDesignCarriesOrRefusesEachDatapath) {
  const std::map<Solver, std::string> offered = {{Solver::Jacobi, "it runs Jacobi"},
                                                 {Solver::GaussSeidel, "it runs Gauss-Seidel"},
                                                 {Solver::ColoredGaussSeidel, "it runs colored Gauss-Seidel"}};
  for (const std::string& name : designs()) {
    for (const Solver order : {Solver::Jacobi, Solver::GaussSeidel, Solver::ColoredGaussSeidel}) {
      for (const auto& [what, d] : variations(order)) {
        auto v = make_variant(name);
        const std::string why = v->datapath_refusal(d);
        if (order != order_of(name)) {
          EXPECT_NE(why.find(offered.at(order_of(name))), std::string::npos) << name << ", " << what << ": " << why;
          try {
            v->set_datapath(d);
            ADD_FAILURE() << name << " took " << d.describe();
          } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
          }
          continue;
        }
        ASSERT_EQ(why, "") << name << ", " << what;
        v->set_datapath(d);
        EXPECT_EQ(v->datapath(), d);
        const FrameWork w = work(2);
        const std::vector<PlannedStep> plan = v->plan(16, w);
        const std::vector<PhaseStep> steps = v->compute_steps(16, w);
        ASSERT_EQ(plan.size(), steps.size()) << name << ", " << what;
        std::map<std::string, double> ports;
        for (const BufferSpec& b : v->built_buffers(16, false)) {
          ports[b.name] = 2.0 * b.partitions;
        }
        std::vector<LoopSpec> loops = {v->copy_in_loop(16), v->copy_out_loop(16)};
        for (std::size_t k = 0; k < plan.size(); ++k) {
          EXPECT_EQ(plan[k].is_loop ? time_loop(plan[k].loop, v->operator_table()).cycles : plan[k].fixed_cycles,
                    steps[k].cycles)
              << name << ", " << what << ": " << plan[k].name;
          if (plan[k].is_loop) {
            loops.push_back(plan[k].loop);
          }
        }
        for (const LoopSpec& l : loops) {
          const LoopTiming t = time_loop(l, v->operator_table());
          for (const auto& [buffer, busy] : buffer_ports_busy(l, t.ii)) {
            ASSERT_EQ(ports.count(buffer), 1u) << name << ", " << what << ": " << l.name << " names " << buffer;
            EXPECT_LE(busy, ports[buffer] * l.copies) << name << " " << l.name << " " << buffer;
          }
        }
      }
    }
  }
}

// The paper's datapath is what a design is built with until told otherwise,
// and setting it again changes nothing (the published latencies are
// variants_test's); Datapath::of the paper's scene is it.
TEST(HlsTextbook, ThePaperDatapathIsUnchanged) {
  for (const std::string& name : designs()) {
    const auto plain = make_variant(name);
    const auto v = built(name, Datapath::paper());
    EXPECT_EQ(compute(*v, 32, work(3)), compute(*plain, 32, work(3))) << name;
    EXPECT_EQ(v->resources(32).dsp, plain->resources(32).dsp) << name;
    EXPECT_EQ(v->built_buffers(32, false).size(), plain->buffers(32).size()) << name;
    EXPECT_FALSE(has_buffer(*v, 32, "pins"));
  }
  EXPECT_EQ(compute(*make_variant("paper"), 32, work(1)), 1042u + 45715u);
}

// An early exit: each step runs what FrameWork::step_iterations says, and
// `collided` runs over the iterations of all steps in order.
TEST(HlsTextbook, EachStepRunsItsIterations) {
  const auto v = built("paper-fixed", textbook(Solver::GaussSeidel, 2));
  std::uint64_t iteration = 0, collision = 0, bounds = 0;
  for (const PlannedStep& s : v->plan(32, work(1))) {
    if (s.is_loop && s.loop.role == LoopRole::Relax) {
      iteration += time_loop(s.loop, v->operators()).cycles;
    }
    if (s.is_loop && s.loop.role == LoopRole::Collision) {
      collision = time_loop(s.loop, v->operators()).cycles;
    }
  }
  iteration = iteration / 2 + collision + 11; // a step's relax loops, its collision, the overhead
  FrameWork all = work(3);
  FrameWork early = work(3);
  early.step_iterations = {3, 1};
  EXPECT_EQ(compute(*v, 32, all) - compute(*v, 32, early), 2 * iteration);
  FrameWork culled = early;
  culled.cull = true;
  culled.collided = {0, 0, 1, 0}; // the third iteration of step 1 collided; step 2's one did not
  std::size_t collisions = 0;
  for (const PlannedStep& s : v->plan(32, culled)) {
    if (s.is_loop && s.loop.role == LoopRole::Collision) {
      EXPECT_EQ(s.iteration, 2);
      ++collisions;
    }
    if (s.is_loop && s.loop.role == LoopRole::Bounds) {
      bounds = time_loop(s.loop, v->operators()).cycles;
    }
  }
  EXPECT_EQ(collisions, 1u);
  EXPECT_EQ(compute(*v, 32, culled), compute(*v, 32, early) - 3 * collision + 4 * bounds);
}

// Gauss-Seidel on the published structure: no DEPENDENCE pragma (a constraint
// must see what the previous one wrote), so a pass whose consecutive
// constraints share a vertex d trips apart runs at ceil(chain / d); the others
// stay at the ports' II=2.
TEST(HlsTextbook, GaussSeidelOnThePaperStructureFollowsItsDependences) {
  const auto v = built("paper-fixed", textbook(Solver::GaussSeidel));
  const auto loops = loops_of(*v, 32);
  // (r,c)-(r,c+1): the next trip shares a vertex; (r,c)-(r,c+2): two trips on.
  EXPECT_GT(loops.at("validate.relax2").ii, 2 * loops.at("validate.relax4").ii - 2);
  EXPECT_NE(loops.at("validate.relax2").ii_bound.find("recurrence"), std::string::npos);
  EXPECT_EQ(loops.at("validate.relax2").ii, loops.at("validate.relax2").il + 1); // the chain and the turnaround
  EXPECT_EQ(loops.at("validate.relax1").ii, 2u);                                 // n trips apart: the ports bind
  EXPECT_NE(loops.at("validate.relax1").ii_bound.find("ports"), std::string::npos);
  const auto distances = library::relax_dependence_distances(32);
  EXPECT_EQ(distances, (std::vector<std::uint64_t>{32, 1, 64, 2, 32, 30}));
}

// The streaming design fuses D iterations a pass across steps: with one
// iteration a step a pass runs D whole steps (temporal blocking over substeps).
TEST(HlsTextbook, StreamingFusesStepsIntoPasses) {
  const auto v = built("streaming:4", textbook(Solver::Jacobi, 8));
  EXPECT_EQ(v->plan(32, work(1)).size(), 2u);                                                 // 8 steps x 1 / 4
  EXPECT_EQ(built("streaming:4", textbook(Solver::Jacobi, 1))->plan(32, work(8)).size(), 2u); // 1 x 8 / 4
  EXPECT_EQ(built("streaming:4", textbook(Solver::Jacobi, 2))->plan(32, work(2)).size(), 1u); // 2 x 2 / 4
  // A pass streams the mesh once whatever it fuses: one step of 4 iterations
  // and 4 steps of one take one pass, the steps' predict and velocity units deeper.
  const auto one = built("streaming:4", textbook(Solver::Jacobi, 1));
  EXPECT_EQ(one->plan(32, work(4)).size(), 1u);
  EXPECT_GT(compute(*v, 32, work(1)) / 2, compute(*one, 32, work(4)));
  // 1024x1024 still fits, with the multipliers in their buffer too.
  Datapath d = textbook(Solver::Jacobi);
  d.compliance = d.multipliers = true;
  const Resources r = built("streaming:4", d)->resources(1024);
  EXPECT_TRUE(r.fits(vu9p())) << r.shortfall(vu9p());
}

// What does not fit is refused by the fit machinery, naming the shortfall.
TEST(HlsTextbook, WhatDoesNotFitIsRefused) {
  Datapath d = textbook(Solver::ColoredGaussSeidel);
  d.pins = true;
  d.compliance = d.multipliers = true;
  const Resources r = built("pipelined", d)->resources(1024);
  EXPECT_FALSE(r.fits(vu9p()));
  EXPECT_NE(r.shortfall(vu9p()).find("short by"), std::string::npos) << r.shortfall(vu9p());
}

// Sleeping on the textbook frame: each step's velocity loop classifies every
// vertex (its move p* - p, already computed for the velocity, against
// SLEEP_SPEED x h; the 8-bit count; the awake list written), and the next
// step's predict loop walks the list: its trips are the awake vertices the
// kernel reports for that step (multi-pe: the fullest strip's), the list read
// in front of its loads. The cycles change by exactly that; the designs gain
// the counts and the list (p and p* are held already); streaming refuses.
TEST(HlsTextbook, SleepingPredictWalksEachStepsAwakeList) {
  const OperatorTable ops = OperatorTable::vitis_ultrascale_plus();
  const std::uint32_t n = 32, steps = 3;
  // Per step and row, the vertices the kernel integrated: all, a ramp, none.
  std::vector<std::uint32_t> rows;
  for (std::uint32_t step = 0; step < steps; ++step) {
    for (std::uint32_t r = 0; r < n; ++r) {
      rows.push_back(step == 0 ? n : step == 1 ? r : 0);
    }
  }
  for (const bool pins : {false, true}) {
    for (const std::string& name : designs()) {
      Datapath d = textbook(order_of(name), steps);
      d.pins = pins;
      const auto v = built(name, d);
      if (v->streams()) {
        EXPECT_FALSE(v->can_sleep()) << name;
        const std::string why = build_refusal(*v, true, false);
        EXPECT_NE(why.find("variant " + name +
                           " has no sleeping hardware for the textbook frame: its predict and "
                           "velocity are stages of the streamed pass"),
                  std::string::npos)
            << why;
        continue;
      }
      ASSERT_TRUE(v->can_sleep()) << name;
      EXPECT_EQ(build_refusal(*v, true, false), "") << name;
      FrameWork plain = work(2);
      FrameWork sleeping = plain;
      sleeping.sleep = true;
      sleeping.step_rows = rows;
      // The loops of a step as planned, plain and sleeping.
      std::vector<LoopSpec> predict, velocity;
      LoopSpec plain_predict, plain_velocity;
      for (const PlannedStep& p : v->plan(n, plain)) {
        if (p.phase == Phase::Predict) {
          plain_predict = p.loop;
        } else if (p.phase == Phase::Velocity) {
          plain_velocity = p.loop;
        }
      }
      for (const PlannedStep& p : v->plan(n, sleeping)) {
        if (p.phase == Phase::Predict) {
          predict.push_back(p.loop);
        } else if (p.phase == Phase::Velocity) {
          velocity.push_back(p.loop);
        }
      }
      ASSERT_EQ(predict.size(), steps) << name;
      ASSERT_EQ(velocity.size(), steps) << name;
      // The trips: each step's awake vertices; multi-pe:4 each PE its strip of
      // 8 rows, the loop as long as the fullest (the ramp's last: rows 24..31).
      const bool pes = name.rfind("multi-pe", 0) == 0;
      const std::uint64_t ramp = pes ? (24 + 31) * 8 / 2 : (n - 1) * n / 2;
      EXPECT_EQ(predict[0].trips, pes ? n * n / 4 : n * n) << name;
      EXPECT_EQ(predict[1].trips, ramp) << name;
      EXPECT_EQ(predict[2].trips, 0u) << name;
      EXPECT_EQ(time_loop(predict[2], ops).cycles, 0u) << name; // nothing awake: the loop does not run
      // The list read: a BRAM load in front, the II kept.
      const LoopTiming p0 = time_loop(plain_predict, ops), s0 = time_loop(predict[0], ops);
      EXPECT_EQ(s0.ii, p0.ii) << name;
      EXPECT_EQ(s0.il, p0.il + ops.at("load").latency) << name;
      EXPECT_EQ(s0.cycles, p0.cycles + ops.at("load").latency) << name;
      // The classification: after the velocity's fsub, fcmp, two selects, the
      // count's iadd, its compare (fcmp), (with pins the free bit's select) and
      // the list's store, where the velocity had its fmul and store; the II kept.
      const LoopTiming pv = time_loop(plain_velocity, ops), sv = time_loop(velocity[0], ops);
      const unsigned classify = 2 * ops.at("fcmp").latency + 2 * ops.at("select").latency + ops.at("iadd").latency +
                                (pins ? ops.at("select").latency : 0) - ops.at("fmul").latency;
      EXPECT_EQ(sv.ii, pv.ii) << name;
      EXPECT_EQ(sv.il, pv.il + classify) << name;
      EXPECT_EQ(sv.cycles, pv.cycles + classify) << name;
      EXPECT_EQ(sv.dsp, pv.dsp) << name; // the move is the velocity's own fsub; compares take no DSP
      // The frame: the plain one, less the predict trips that slept (plus the
      // list read), plus the deeper velocity loops.
      std::uint64_t want = compute(*v, n, plain);
      for (std::uint32_t step = 0; step < steps; ++step) {
        want = want - p0.cycles + time_loop(predict[step], ops).cycles + (sv.cycles - pv.cycles);
      }
      EXPECT_EQ(compute(*v, n, sleeping), want) << name;
      EXPECT_EQ(compute(*v, n, plain) - compute(*v, n, sleeping), std::uint64_t{steps} * p0.cycles -
                                                                      (s0.cycles + time_loop(predict[1], ops).cycles) -
                                                                      steps * std::uint64_t{classify})
          << name;
      // Every step awake: only the list read and the classification cost.
      FrameWork awake = sleeping;
      awake.step_rows.assign(std::size_t{steps} * n, n);
      EXPECT_EQ(compute(*v, n, awake), compute(*v, n, plain) + steps * (ops.at("load").latency + classify)) << name;
      // The copy-in: each vertex also written where a skipped vertex keeps its
      // position, the counts cleared and the list filled after new arguments
      // (with pins the bit decides, a select deeper); the same II.
      const LoopTiming ci = time_loop(v->copy_in_loop(n), ops), cs = time_loop(v->copy_in_loop(n, true), ops);
      EXPECT_EQ(cs.ii, ci.ii) << name;
      EXPECT_EQ(cs.cycles, ci.cycles + (pins ? ops.at("select").latency : 0)) << name;
      EXPECT_EQ(v->copy_in_cycles(n, true), cs.cycles) << name;
      // The buffers: the counts (8 bits) and the list (10-bit indices at
      // 32x32), a bank a PE; no previous positions.
      const std::vector<BufferSpec> before = v->built_buffers(n, false), after = v->built_buffers(n, true);
      ASSERT_EQ(after.size(), before.size() + 2) << name;
      EXPECT_EQ(after[before.size()].name, "sleep.count");
      EXPECT_EQ(after[before.size()].width_bits, 8u);
      EXPECT_EQ(after[before.size() + 1].name, "sleep.awake");
      EXPECT_EQ(after[before.size() + 1].width_bits, 10u);
      EXPECT_EQ(after[before.size() + 1].partitions, pes ? 4u : 1u) << name;
      const Resources r0 = v->resources(n), r1 = v->resources(n, vu9p(), true);
      EXPECT_GT(r1.memory.bram18k + r1.memory.uram, r0.memory.bram18k + r0.memory.uram) << name;
      EXPECT_TRUE(r1.fits(vu9p())) << name;
      // Every buffer a sleeping loop names is one the design declares, within its ports.
      std::map<std::string, double> ports;
      for (const BufferSpec& b : after) {
        ports[b.name] = 2.0 * b.partitions;
      }
      std::vector<LoopSpec> loops = {v->copy_in_loop(n, true), predict[0], velocity[0]};
      for (const LoopSpec& l : loops) {
        for (const auto& [buffer, busy] : buffer_ports_busy(l, time_loop(l, ops).ii)) {
          ASSERT_EQ(ports.count(buffer), 1u) << name << ": " << l.name << " names " << buffer;
          EXPECT_LE(busy, ports[buffer] * l.copies) << name << " " << l.name << " " << buffer;
        }
      }
    }
  }
}

// ---- docs/textbook-hw.md

std::string ms(std::uint64_t cycles) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", static_cast<double>(cycles) / 1e5);
  return b;
}

// Per design: its loops for the textbook datapath (sphere, Quake rsqrt) at 64x64.
std::string loops_table() {
  std::string s = "| design | order | loop | trips | II (what sets it) | IL | cycles | DSP |\n"
                  "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const std::string& name : designs()) {
    const auto v = built(name, textbook(order_of(name)));
    for (const LoopTiming& t : v->loop_timings(64)) {
      s += "| `" + name + "` | " + clothsoc::kernel::to_string(order_of(name)) + " | " + t.name + " | " +
           with_thousands(t.trips) + " | " + std::to_string(t.ii) + " (" + t.ii_bound + ") | " + std::to_string(t.il) +
           " | " + with_thousands(t.cycles) + " | " + std::to_string(t.dsp) + " |\n";
    }
  }
  return s;
}

// Per design and feature: one frame's kernel cycles (copies included), DSP,
// memory and the fit, at 64x64 with 8 substeps of 4 iterations.
std::string features_table() {
  std::string s = "| design | datapath | kernel cycles | ms at 100 MHz | DSP | BRAM_18K | URAM | fits the VU9P |\n"
                  "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const std::string& name : designs()) {
    for (auto [what, d] : variations(order_of(name))) {
      d.substeps = what == "3 substeps" ? 3 : 8;
      if (what == "XPBD") {
        continue; // with 4 iterations a step, XPBD keeps its multipliers
      }
      const auto v = built(name, d);
      const std::uint64_t c = compute(*v, 64, work(4)) + v->copy_in_cycles(64) + v->copy_out_cycles(64);
      const Resources r = v->resources(64);
      s += "| `" + name + "` | " + d.describe() + " | " + with_thousands(c) + " | " + ms(c) + " | " +
           std::to_string(r.dsp) + " | " + with_thousands(r.memory.bram18k) + " | " + with_thousands(r.memory.uram) +
           " | " + (r.fits(vu9p()) ? "yes" : "no") + " |\n";
    }
  }
  return s;
}

// Per design and mesh: the largest textbook frame it holds (pins, XPBD with
// multipliers, sphere and plane), 8 substeps of 4 iterations.
std::string sizes_table() {
  std::string s = "| design | mesh | kernel cycles | ms at 100 MHz | DSP | BRAM_18K | URAM | fits the VU9P |\n"
                  "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const std::string& name : designs()) {
    Datapath d = textbook(order_of(name), 8);
    d.plane = d.pins = d.compliance = d.multipliers = true;
    const auto v = built(name, d);
    for (std::uint32_t n : {32u, 256u, 1024u}) {
      const std::uint64_t c = compute(*v, n, work(4)) + v->copy_in_cycles(n) + v->copy_out_cycles(n);
      const Resources r = v->resources(n);
      s += "| `" + name + "` | " + std::to_string(n) + "x" + std::to_string(n) + " | " + with_thousands(c) + " | " +
           ms(c) + " | " + std::to_string(r.dsp) + " | " + with_thousands(r.memory.bram18k) + " | " +
           with_thousands(r.memory.uram) + " | " + (r.fits(vu9p()) ? "yes" : "no: " + r.shortfall(vu9p())) + " |\n";
    }
  }
  return s;
}

// Per design that sleeps on the textbook frame (sphere, Quake rsqrt, 8
// substeps): the loops sleeping changes and the memory it adds, at 32x32 and 256x256.
std::string sleep_table() {
  std::string s = "| design | mesh | copy_in cycles | predict IL (walking the list) | velocity IL (classifying) | "
                  "BRAM_18K | URAM |\n| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const std::string& name : designs()) {
    const auto v = built(name, textbook(order_of(name), 8));
    if (!v->can_sleep()) {
      continue;
    }
    FrameWork w = work(4);
    w.sleep = true;
    LoopTiming predict[2], velocity[2];
    for (int k = 0; k < 2; ++k) {
      for (const PlannedStep& p : v->plan(32, k == 0 ? work(4) : w)) {
        if (p.phase == Phase::Predict) {
          predict[k] = time_loop(p.loop, v->operators());
        } else if (p.phase == Phase::Velocity) {
          velocity[k] = time_loop(p.loop, v->operators());
        }
      }
    }
    for (std::uint32_t n : {32u, 256u}) {
      const Resources r0 = v->resources(n), r1 = v->resources(n, vu9p(), true);
      s += "| `" + name + "` | " + std::to_string(n) + "x" + std::to_string(n) + " | " +
           with_thousands(v->copy_in_cycles(n)) + " -> " + with_thousands(v->copy_in_cycles(n, true)) + " | " +
           std::to_string(predict[0].il) + " -> " + std::to_string(predict[1].il) + " | " +
           std::to_string(velocity[0].il) + " -> " + std::to_string(velocity[1].il) + " | " +
           with_thousands(r0.memory.bram18k) + " -> " + with_thousands(r1.memory.bram18k) + " | " +
           with_thousands(r0.memory.uram) + " -> " + with_thousands(r1.memory.uram) + " |\n";
    }
  }
  return s;
}

// Per design: the refusal of each order it does not run.
std::string refusals_table() {
  std::string s = "| design | jacobi | gauss-seidel | colored-gs |\n| --- | --- | --- | --- |\n";
  for (const std::string& name : designs()) {
    const auto v = make_variant(name);
    s += "| `" + name + "` |";
    for (const Solver order : {Solver::Jacobi, Solver::GaussSeidel, Solver::ColoredGaussSeidel}) {
      const std::string why = v->datapath_refusal(textbook(order));
      s += why.empty() ? " carries it |" : " refused: ";
      if (!why.empty()) {
        s.append(why).append(" |");
      }
    }
    s += "\n";
  }
  return s;
}

TEST(HlsTextbook, TheDocsTablesAreTheModels) {
  for (const auto& [block, table] :
       std::vector<std::pair<std::string, std::string>>{{"textbook-loops", loops_table()},
                                                        {"textbook-features", features_table()},
                                                        {"textbook-sizes", sizes_table()},
                                                        {"textbook-orders", refusals_table()},
                                                        {"textbook-sleep", sleep_table()}}) {
    const std::string why = clothsoc::testing::check_marked_block(kDoc, block, table);
    EXPECT_TRUE(why.empty()) << why;
  }
}

} // namespace
