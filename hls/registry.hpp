// The designs by name: one table of {name, summary, parameter, factory} that
// make_variant, the lists (clothsim --list-variants), the "unknown variant"
// message and the table in docs/variants.md all read. Adding a design is a file
// in hls/variants/ and a row of the table in registry.cpp (docs/new-variant.md).
#pragma once

#include "hls/timing.hpp"
#include "hls/variant.hpp"

#include <memory>
#include <string>
#include <vector>

namespace clothsoc::hls {

using VariantFactory = std::unique_ptr<TimedVariant> (*)(unsigned parameter, const OperatorTable& ops);

struct VariantParameter {
  std::string letter;    // as written in NAME[:P]; empty: the design takes none
  std::string meaning;   // for messages: "the number of processing elements"
  unsigned fallback = 0; // for a bare NAME
  unsigned min = 1, max = 64;
};

struct VariantEntry {
  std::string name;
  // What the design is, one line; the parameter's letter in braces ("{P}") is
  // replaced by its value.
  std::string summary;
  VariantParameter parameter;
  VariantFactory factory;
  // Whether `clothsim sweep` without --variants runs it (a design that no
  // point of the sweep needs, like the tutorial's, is still there by name).
  bool in_default_sweep = true;
  std::string usage() const; // "multi-pe[:P]"
};

// Every design, in the order lists and sweeps show them.
const std::vector<VariantEntry>& variant_registry();

struct VariantInfo {
  std::string name;    // with the default parameter: "multi-pe:4"
  std::string summary; // of that
  bool in_default_sweep = true;
};
// Each design with its default parameter.
const std::vector<VariantInfo>& variant_list();

// "paper", "multi-pe" or "multi-pe:8" -> the design, its operators `ops`.
// Throws std::invalid_argument for an unknown name (listing the known ones) or a
// parameter out of range (naming it).
std::unique_ptr<TimedVariant> make_variant(const std::string& name,
                                           const OperatorTable& ops = OperatorTable::vitis_ultrascale_plus());

// The designs (with their default parameter) that can be built for datapath d
// (Schedule::datapath_refusal), in the list's order.
std::vector<std::string> variants_carrying(const Datapath& d);
// "paper, paper-fixed, pipelined, multi-pe[:P], streaming[:D]".
std::string known_variants();

// The table of designs in docs/variants.md (markdown: design, parameter, summary).
std::string variants_markdown();

} // namespace clothsoc::hls
