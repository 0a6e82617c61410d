#include "hls/variants/paper.hpp"

#include "hls/library.hpp"
#include "hls/registry.hpp"

#include <memory>
#include <string>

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
  l.body = library::relax_body(true);
  // Each constraint reads and writes two vertices of one dual-port array; the
  // source's DEPENDENCE pragma removes the recurrence through it.
  l.arrays = {{"vertices.<field> (a and b read and written)", 4, 2, fields_of("vertices", true)}};
  return l;
}

LoopSpec PaperVariant::collision_loop(std::uint32_t n) const {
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
