// paper-banked:B: the published design with its collision loop fixed
// (paper-fixed) and validate_positions' vertex array cyclically partitioned
// into B banks (ARRAY_PARTITION cyclic factor=B on each field array), so a
// relax loop whose two vertices fall in different banks reads and writes them
// through different ports and runs at II=1. docs/new-variant.md builds it step
// by step.
#include "hls/library.hpp"
#include "hls/variants/paper.hpp"

#include <memory>
#include <string>

namespace clothsoc::hls {

namespace {

class PaperBankedVariant final : public PaperFixedVariant {
public:
  PaperBankedVariant(unsigned banks, const OperatorTable& ops) : PaperFixedVariant(ops), banks_(banks) {}

  // validate_positions' P in B banks; process_cloth's copy and the memcpy
  // target as published (no loop of theirs gains from banks).
  std::vector<BufferSpec> buffers(std::uint32_t max_n) const override {
    std::vector<BufferSpec> b;
    const std::uint64_t v = std::uint64_t{max_n} * max_n;
    library::add_vertex_array(b, "vertices_local", v);
    library::add_vertex_array(b, "vertices", v, banks_);
    library::add_vertex_array(b, "vertices_copy", v);
    return b;
  }

protected:
  // Word w of a field array lives in bank w mod B. A constraint whose two
  // vertices are d apart lands in two different banks when d mod B != 0: each
  // bank then serves one vertex's read and (IL cycles later) one vertex's write
  // a trip, within its two ports. When d mod B = 0 both vertices share a bank:
  // four accesses through two ports, II=2 as published.
  LoopSpec relax_loop(std::uint32_t n, unsigned family) const override {
    LoopSpec l = PaperFixedVariant::relax_loop(n, family);
    const std::uint64_t d = library::relax_index_distances(n).at(family);
    const bool apart = d % banks_ != 0;
    l.arrays = {{apart ? "a bank of vertices.<field> (a and b in different banks)"
                       : "a bank of vertices.<field> (a and b in one bank)",
                 apart ? 2u : 4u, 2, library::fields_of("vertices", true)}};
    return l;
  }

private:
  unsigned banks_;
};

} // namespace

std::unique_ptr<TimedVariant> make_paper_banked(unsigned banks, const OperatorTable& ops) {
  return std::make_unique<PaperBankedVariant>(banks, ops);
}

} // namespace clothsoc::hls
