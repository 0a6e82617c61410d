#include "hls/registry.hpp"

#include <stdexcept>

namespace clothsoc::hls {

// Each design's factory, defined in its file of hls/variants/.
std::unique_ptr<TimedVariant> make_paper(unsigned, const OperatorTable&);
std::unique_ptr<TimedVariant> make_paper_fixed(unsigned, const OperatorTable&);
std::unique_ptr<TimedVariant> make_pipelined(unsigned, const OperatorTable&);
std::unique_ptr<TimedVariant> make_multi_pe(unsigned pes, const OperatorTable&);
std::unique_ptr<TimedVariant> make_streaming(unsigned depth, const OperatorTable&);
std::unique_ptr<TimedVariant> make_paper_banked(unsigned banks, const OperatorTable&);

const std::vector<VariantEntry>& variant_registry() {
  static const std::vector<VariantEntry> table = {
      {"paper",
       "the published design: copy in, update II=1, memcpy, six relax loops II=2, collision II=31 (the indexing "
       "bug), copy out",
       {},
       make_paper},
      {"paper-fixed", "the published design with the collision loop indexed correctly (II=1)", {}, make_paper_fixed},
      {"pipelined",
       "one processing element at II=1, constraints in graph-coloured order, x/y/z in banked simple-dual-port "
       "arrays, collision fused into the relax pipeline",
       {},
       make_pipelined},
      {"multi-pe",
       "{P} processing elements over row strips with their own banks, coloured order, seams projected after the "
       "strips",
       {"P", "the number of processing elements", 4},
       make_multi_pe},
      {"streaming",
       "rows streamed from DDR through line buffers, {D} iterations fused per pass (temporal blocking), one vertex "
       "a cycle per stage",
       {"D", "the fused depth", 4},
       make_streaming},
      {"paper-banked",
       "paper-fixed with its vertex array in {B} cyclic banks: the relax loops whose two vertices fall in different "
       "banks run at II=1",
       {"B", "the number of banks", 2, 2, 16},
       make_paper_banked,
       false}, // docs/new-variant.md: dominated by streaming and pipelined
  };
  return table;
}

namespace {

std::string describe(const VariantEntry& e, const std::string& value) {
  std::string s = e.summary;
  if (!e.parameter.letter.empty()) {
    const std::string mark = "{" + e.parameter.letter + "}";
    for (auto at = s.find(mark); at != std::string::npos; at = s.find(mark, at)) {
      s.replace(at, mark.size(), value);
      at += value.size();
    }
  }
  return s;
}

// The entry `name` calls for and its parameter; nullptr when none matches.
const VariantEntry* find(const std::string& name, unsigned& value) {
  for (const VariantEntry& e : variant_registry()) {
    if (name == e.name) {
      value = e.parameter.fallback;
      return &e;
    }
    if (e.parameter.letter.empty() || name.rfind(e.name + ":", 0) != 0) {
      continue;
    }
    const std::string digits = name.substr(e.name.size() + 1);
    std::size_t used = 0;
    unsigned long v = 0;
    try {
      v = std::stoul(digits, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != digits.size() || v < e.parameter.min || v > e.parameter.max) {
      throw std::invalid_argument("variant '" + name + "': " + e.parameter.meaning + " must be " +
                                  std::to_string(e.parameter.min) + ".." + std::to_string(e.parameter.max));
    }
    value = static_cast<unsigned>(v);
    return &e;
  }
  return nullptr;
}

} // namespace

std::string VariantEntry::usage() const {
  return parameter.letter.empty() ? name : name + "[:" + parameter.letter + "]";
}

std::string known_variants() {
  std::string s;
  for (const VariantEntry& e : variant_registry()) {
    s += (s.empty() ? "" : ", ") + e.usage();
  }
  return s;
}

std::unique_ptr<TimedVariant> make_variant(const std::string& name, const OperatorTable& ops) {
  unsigned value = 0;
  const VariantEntry* e = find(name, value);
  if (e == nullptr) {
    throw std::invalid_argument("unknown variant '" + name + "' (known: " + known_variants() + ")");
  }
  std::unique_ptr<TimedVariant> v = e->factory(value, ops);
  v->set_identity(e->parameter.letter.empty() ? e->name : e->name + ":" + std::to_string(value),
                  describe(*e, std::to_string(value)));
  return v;
}

const std::vector<VariantInfo>& variant_list() {
  static const std::vector<VariantInfo> list = [] {
    std::vector<VariantInfo> l;
    for (const VariantEntry& e : variant_registry()) {
      const auto v = make_variant(e.name);
      l.push_back({v->name(), v->summary(), e.in_default_sweep});
    }
    return l;
  }();
  return list;
}

std::string variants_markdown() {
  std::string s =
      "| design | parameter | default | in the default sweep | what it is |\n| --- | --- | --- | --- | --- |\n";
  for (const VariantEntry& e : variant_registry()) {
    const VariantParameter& p = e.parameter;
    const std::string param =
        p.letter.empty() ? "none"
                         : p.letter + ": " + p.meaning + ", " + std::to_string(p.min) + ".." + std::to_string(p.max);
    const std::string fallback = p.letter.empty() ? "" : std::to_string(p.fallback);
    s += "| `" + e.usage() + "` | " + param + " | " + fallback + " | " + (e.in_default_sweep ? "yes" : "no") + " | " +
         describe(e, p.letter) + " |\n";
  }
  return s;
}

std::vector<std::string> variants_carrying(const Datapath& d) {
  std::vector<std::string> names;
  for (const VariantInfo& v : variant_list()) {
    if (make_variant(v.name)->datapath_refusal(d).empty()) {
      names.push_back(v.name);
    }
  }
  return names;
}

} // namespace clothsoc::hls
