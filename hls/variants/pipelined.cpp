#include "hls/variants/pipelined.hpp"

#include "hls/library.hpp"

#include "kernel/pbd.hpp"

#include <memory>
#include <string>
#include <utility>

namespace clothsoc::hls {

PipelinedVariant::PipelinedVariant(const OperatorTable& ops) : OnChipVariant("colored-gs", ops) {}

std::vector<BufferSpec> PipelinedVariant::buffers(std::uint32_t max_n) const {
  return library::coordinate_buffers(max_n, 5);
}

LoopSpec PipelinedVariant::copy_in(std::uint32_t n) const {
  // A 192-bit vertex per beat of the 256-bit port, into the write ports.
  return library::copy_loop("copy_in", LoopRole::CopyIn, n, "load_if",
                            {{"x/y/z/vx/vy/vz (write port)", 1, 1, {"x", "y", "z", "vx", "vy", "vz"}}});
}

LoopSpec PipelinedVariant::update(std::uint32_t n) const {
  return library::update_loop(n, {{"x/y/z bank (read port)", 1, 1, {"x", "y", "z"}},
                                  {"x/y/z bank (write port)", 1, 1, {"x", "y", "z"}},
                                  {"vz", 2, 2, {"vz"}},
                                  {"vx/vy (read)", 1, 2, {"vx", "vy"}}});
}

LoopSpec PipelinedVariant::relax_loop() const {
  LoopSpec l;
  l.role = LoopRole::Relax;
  l.unit = "pe";
  const Datapath& dp = datapath();
  l.body = dp.textbook ? library::textbook_projection_body(dp) : library::fused_relax_collision_body();
  const std::vector<std::string> xyz = {"x", "y", "z"};
  l.arrays = {{"bank of a (read port)", 1, 1, xyz},
              {"bank of b (read port)", 1, 1, xyz},
              {"bank of a (write port)", 1, 1, xyz},
              {"bank of b (write port)", 1, 1, xyz}};
  if (dp.textbook && dp.pins) {
    l.arrays.push_back({"pins (the two ends' bits)", 2, 2, {"pins"}});
  }
  if (dp.textbook && dp.multipliers) {
    l.arrays.push_back({"xpbd.lambda (read and written)", 2, 2, {"xpbd.lambda"}});
  }
  return l;
}

std::string PipelinedVariant::datapath_refusal(const Datapath& d) const {
  if (!d.textbook) {
    return OnChipVariant::datapath_refusal(d);
  }
  switch (d.order) {
  case kernel::Solver::ColoredGaussSeidel:
    return {};
  case kernel::Solver::Jacobi:
    return "it projects in place, with no accumulators for the Jacobi order's summed corrections; it runs "
           "colored Gauss-Seidel";
  case kernel::Solver::GaussSeidel:
    return "its relax loops run the constraints colour by colour, not in the six families' order, whose chains of "
           "shared vertices its II=1 pipeline cannot follow; it runs colored Gauss-Seidel";
  }
  return "unknown order";
}

namespace {
const std::vector<std::string> kXyz = {"x", "y", "z"};
const std::vector<std::string> kPrev = {"prev.x", "prev.y", "prev.z"};
const std::vector<std::string> kVel = {"vx", "vy", "vz"};
} // namespace

// Each loop over the vertices split between the elements, each over its strip.
static LoopSpec split(LoopSpec l, unsigned elements) {
  l.trips = (l.trips + elements - 1) / elements;
  l.copies = elements;
  return l;
}

LoopSpec PipelinedVariant::textbook_predict(std::uint32_t n) const {
  LoopSpec l = library::textbook_predict_loop(n, datapath(),
                                              {{"x/y/z bank (read port)", 1, 1, kXyz},
                                               {"x/y/z bank (write port: p*)", 1, 1, kXyz},
                                               {"prev.x/y/z (written: p)", 1, 2, kPrev},
                                               {"vx/vy/vz (read and written)", 2, 2, kVel}});
  if (datapath().pins) {
    l.arrays.push_back({"pins (read)", 1, 2, {"pins"}});
  }
  return split(l, elements());
}

LoopSpec PipelinedVariant::textbook_collision(std::uint32_t n) const {
  LoopSpec l = library::textbook_collision_loop(
      n, datapath(), {{"x/y/z bank (read port)", 1, 1, kXyz}, {"x/y/z bank (write port)", 1, 1, kXyz}});
  if (datapath().pins) {
    l.arrays.push_back({"pins (read)", 1, 2, {"pins"}});
  }
  return split(l, elements());
}

LoopSpec PipelinedVariant::textbook_culling_test(std::uint32_t n) const {
  LoopSpec l = library::textbook_bounds_loop(n, datapath(), kXyz);
  l.arrays = {{"x/y/z bank (read port)", 1, 1, kXyz}};
  return split(l, elements());
}

LoopSpec PipelinedVariant::textbook_velocity(std::uint32_t n, bool sleep) const {
  if (sleep) {
    return split(
        library::textbook_classifying_velocity_loop(n, datapath(),
                                                    {{"x/y/z bank (read port: p*, which stays as p)", 1, 1, kXyz},
                                                     {"prev.x/y/z (read; written: p*, the next step's p)", 2, 2, kPrev},
                                                     {"vx/vy/vz (written)", 1, 2, kVel}}),
        elements());
  }
  return split(library::textbook_velocity_loop(n, {{"x/y/z bank (read port: p*, which stays as p)", 1, 1, kXyz},
                                                   {"prev.x/y/z (read)", 1, 2, kPrev},
                                                   {"vx/vy/vz (written)", 1, 2, kVel}}),
               elements());
}

std::vector<ArrayUse> PipelinedVariant::textbook_resting_positions() const {
  return {{"prev.x/y/z (written: p)", 1, 2, kPrev}};
}

std::vector<BufferSpec> PipelinedVariant::textbook_buffers(std::uint32_t max_n) const {
  std::vector<BufferSpec> b = buffers(max_n);
  for (const std::string& name : kPrev) {
    BufferSpec s;
    s.name = name;
    s.depth = std::uint64_t{max_n} * max_n;
    s.width_bits = 32;
    s.kind = MemoryKind::Auto;
    s.partitions = elements();
    b.push_back(s);
  }
  return b;
}

std::vector<LoopSpec> PipelinedVariant::iteration(std::uint32_t n) const {
  const std::vector<std::uint64_t>& count = color_sizes(n);
  std::vector<LoopSpec> loops;
  for (std::size_t c = 0; c < count.size(); ++c) {
    LoopSpec l = relax_loop();
    l.name = "validate.relax" + std::to_string(c + 1);
    l.trips = count[c];
    loops.push_back(l);
  }
  return loops;
}

LoopSpec PipelinedVariant::copy_out(std::uint32_t n) const {
  return library::copy_loop("copy_out", LoopRole::CopyOut, n, "load",
                            {{"vertices_out (one 256-bit write a vertex)", 1, 1},
                             {"x/y/z/vx/vy/vz (read port)", 1, 1, {"x", "y", "z", "vx", "vy", "vz"}}});
}

const std::vector<std::uint64_t>& PipelinedVariant::color_sizes(std::uint32_t n) const {
  auto it = colors_.find(n);
  if (it == colors_.end()) {
    const auto cs = clothsoc::kernel::grid_constraints(static_cast<int>(n), clothsoc::kernel::RestLengths{1, 2, 1});
    int colors = 0;
    const auto color = clothsoc::kernel::color_constraints(cs, static_cast<int>(n * n), &colors);
    std::vector<std::uint64_t> count(static_cast<std::size_t>(colors), 0);
    for (int c : color) {
      ++count[static_cast<std::size_t>(c)];
    }
    it = colors_.emplace(n, std::move(count)).first;
  }
  return it->second;
}

std::unique_ptr<TimedVariant> make_pipelined(unsigned, const OperatorTable& ops) {
  return std::make_unique<PipelinedVariant>(ops);
}

} // namespace clothsoc::hls
