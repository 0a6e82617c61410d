#include "hls/variants/paper.hpp"

#include "hls/library.hpp"
#include "hls/registry.hpp"

#include <algorithm>
#include <memory>
#include <string>
#include <utility>

namespace clothsoc::hls {

using library::fields_of;

PaperVariant::PaperVariant(const OperatorTable& ops) : OnChipVariant("reference", ops) {}

std::vector<BufferSpec> PaperVariant::buffers(std::uint32_t max_n) const {
  std::vector<BufferSpec> b;
  const std::uint64_t v = std::uint64_t{max_n} * max_n;
  library::add_vertex_array(b, "vertices_local", v); // process_cloth's copy of the input
  library::add_vertex_array(b, "vertices", v);       // validate_positions' P
  library::add_vertex_array(b, "vertices_copy", v);  // its B (the memcpy target)
  return b;
}

std::string PaperVariant::datapath_refusal(const Datapath& d) const {
  if (!d.textbook) {
    return OnChipVariant::datapath_refusal(d);
  }
  switch (d.order) {
  case kernel::Solver::GaussSeidel:
    return {};
  case kernel::Solver::Jacobi:
    return "its relax loops project in place on one position array, with no accumulators for the Jacobi order's "
           "summed corrections; it runs Gauss-Seidel";
  case kernel::Solver::ColoredGaussSeidel:
    return "its relax loops run the six constraint families one after another, not colour by colour; it runs "
           "Gauss-Seidel";
  }
  return "unknown order";
}

LoopSpec PaperVariant::copy_in(std::uint32_t n) const {
  // Read the memory interface (1 cycle), write the local array.
  return library::copy_loop("copy_in", LoopRole::CopyIn, n, "load_if",
                            {{"vertices_local.<field> (written)", 1, 2, fields_of("vertices_local")}});
}

LoopSpec PaperVariant::update(std::uint32_t n) const {
  // A read and a write of each field array.
  return library::update_loop(n, {{"vertices_local.<field>", 2, 2, fields_of("vertices_local")}});
}

std::vector<LoopSpec> PaperVariant::validate_prologue(std::uint32_t n) const {
  return {library::copy_loop("validate.memcpy", LoopRole::Prologue, n, "load",
                             {{"vertices (memcpy: two halves through one port)", 2, 1, fields_of("vertices")},
                              {"vertices_copy.<field> (written)", 1, 2, fields_of("vertices_copy")}})};
}

LoopSpec PaperVariant::relax_loop(std::uint32_t n, unsigned family) const {
  LoopSpec l;
  l.name = "validate.relax" + std::to_string(family + 1);
  l.role = LoopRole::Relax;
  l.trips = library::relax_trips(n).at(family);
  // Each constraint reads and writes two vertices of one dual-port array.
  l.arrays = {{"vertices.<field> (a and b read and written)", 4, 2, fields_of("vertices", true)}};
  if (!datapath().textbook) {
    // The source's DEPENDENCE pragma removes the recurrence through the array.
    l.body = library::relax_body(true);
    return l;
  }
  l.body = library::textbook_projection_body(datapath());
  const std::uint64_t d = dependence_distances(n).at(family);
  if (d != 0) {
    const auto distance = static_cast<unsigned>(std::min<std::uint64_t>(d, 1u << 30));
    Recurrence r{"Gauss-Seidel: a constraint reads the vertex " + std::to_string(d) + (d == 1 ? " trip" : " trips") +
                     " after one wrote it",
                 library::textbook_projection_body(datapath(), true), distance};
    // Vitis schedules the loop at one II, ceil(latency / distance), not in
    // bursts of `distance` trips: the pragma's II says so to the cycle-stepped mode.
    l.min_ii = (r.chain.latency(ops_) + distance - 1) / distance;
    l.recurrences.push_back(std::move(r));
  }
  return l;
}

const std::vector<std::uint64_t>& PaperVariant::dependence_distances(std::uint32_t n) const {
  auto it = distances_.find(n);
  if (it == distances_.end()) {
    it = distances_.emplace(n, library::relax_dependence_distances(n)).first;
  }
  return it->second;
}

namespace {
// The textbook loops' reads of the pin bitmap (`bits` a trip) and of the
// multipliers, when the datapath has them.
void add_datapath_arrays(LoopSpec& l, const Datapath& dp, unsigned bits, bool multipliers) {
  if (dp.pins && bits > 0) {
    l.arrays.push_back({"pins (read)", bits, 2, {"pins"}});
  }
  if (dp.multipliers && multipliers) {
    l.arrays.push_back({"xpbd.lambda (read and written)", 2, 2, {"xpbd.lambda"}});
  }
}
} // namespace

LoopSpec PaperVariant::textbook_predict(std::uint32_t n) const {
  LoopSpec l = library::textbook_predict_loop(
      n, datapath(),
      {{"vertices_local.<field> (p read; v read and written)", 2, 2, fields_of("vertices_local")},
       {"vertices.<field> (p* written)", 1, 2, fields_of("vertices", true)}});
  add_datapath_arrays(l, datapath(), 1, false);
  return l;
}

std::vector<LoopSpec> PaperVariant::textbook_iteration(std::uint32_t n) const {
  std::vector<LoopSpec> loops;
  for (unsigned family = 0; family < 6; ++family) {
    LoopSpec l = relax_loop(n, family);
    add_datapath_arrays(l, datapath(), 2, true);
    loops.push_back(l);
  }
  return loops;
}

LoopSpec PaperVariant::textbook_culling_test(std::uint32_t n) const {
  return library::textbook_bounds_loop(n, datapath(), fields_of("vertices", true));
}

LoopSpec PaperVariant::textbook_velocity(std::uint32_t n, bool sleep) const {
  std::vector<ArrayUse> arrays = {
      {"vertices.<field> (p* read)", 1, 2, fields_of("vertices", true)},
      {"vertices_local.<field> (p read and written; v written)", 2, 2, fields_of("vertices_local")}};
  // With sleep P keeps p*, the next step's p: what a skipped vertex's predict needs.
  return sleep ? library::textbook_classifying_velocity_loop(n, datapath(), std::move(arrays))
               : library::textbook_velocity_loop(n, std::move(arrays));
}

std::vector<ArrayUse> PaperVariant::textbook_resting_positions() const {
  return {{"vertices.<field> (p written, p* of a skipped vertex)", 1, 2, fields_of("vertices", true)}};
}

std::vector<BufferSpec> PaperVariant::textbook_buffers(std::uint32_t max_n) const {
  std::vector<BufferSpec> b;
  for (const BufferSpec& s : buffers(max_n)) {
    // No iteration-start copy (Gauss-Seidel reads what it writes), and P holds positions only.
    if (s.name.rfind("vertices_copy.", 0) == 0 || s.name.rfind("vertices.v", 0) == 0) {
      continue;
    }
    b.push_back(s);
  }
  return b;
}

LoopSpec PaperVariant::collision_loop(std::uint32_t n) const {
  if (datapath().textbook) {
    LoopSpec c =
        library::textbook_collision_loop(n, datapath(), {{"vertices.<field>", 2, 2, fields_of("vertices", true)}});
    add_datapath_arrays(c, datapath(), 1, false);
    // The published loop's indexing, kept by the design that keeps the published source.
    c.recurrences.push_back({"the collision loop projects the same vertex every trip",
                             library::textbook_collision_body(datapath(), true), 1});
    return c;
  }
  LoopSpec c;
  c.name = "validate.collision";
  c.role = LoopRole::Collision;
  c.trips = std::uint64_t{n} * n;
  c.body = library::collision_chain(false);
  c.arrays = {{"vertices.<field>", 2, 2, fields_of("vertices", true)}};
  // The published loop indexes with the validation counter, the same vertex
  // every trip: each trip reads what the previous one wrote.
  c.recurrences.push_back(
      {"the collision loop projects the same vertex every trip", library::collision_chain(true), 1});
  return c;
}

std::vector<LoopSpec> PaperVariant::iteration(std::uint32_t n) const {
  std::vector<LoopSpec> loops;
  for (unsigned family = 0; family < 6; ++family) {
    loops.push_back(relax_loop(n, family));
  }
  loops.push_back(collision_loop(n));
  return loops;
}

LoopSpec PaperVariant::copy_out(std::uint32_t n) const {
  if (datapath().textbook) {
    // The velocity loop leaves the step's result in process_cloth's copy.
    return library::copy_loop("copy_out", LoopRole::CopyOut, n, "load",
                              {{"vertices_out (memory interface, one port)", 2, 1},
                               {"vertices_local.<field> (read)", 1, 2, fields_of("vertices_local")}});
  }
  return library::copy_loop(
      "copy_out", LoopRole::CopyOut, n, "load",
      {{"vertices_out (memory interface, one port)", 2, 1}, {"vertices.<field> (read)", 1, 2, fields_of("vertices")}});
}

LoopSpec PaperVariant::culling_test(std::uint32_t n) const {
  return library::bounds_loop(n, fields_of("vertices", true));
}

LoopSpec PaperFixedVariant::collision_loop(std::uint32_t n) const {
  LoopSpec c = PaperVariant::collision_loop(n);
  c.recurrences.clear();
  return c;
}

std::unique_ptr<TimedVariant> make_paper(unsigned, const OperatorTable& ops) {
  return std::make_unique<PaperVariant>(ops);
}

std::unique_ptr<TimedVariant> make_paper_fixed(unsigned, const OperatorTable& ops) {
  return std::make_unique<PaperFixedVariant>(ops);
}

} // namespace clothsoc::hls
