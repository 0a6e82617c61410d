// The registry of designs: one table that make_variant, the lists, the
// "unknown variant" message and docs/variants.md all read.
#include "hls/registry.hpp"
#include "tb/testing/docs.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

namespace {

using namespace clothsoc::hls;

std::string error_of(const std::string& name) {
  try {
    (void)make_variant(name);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// What the accelerator refuses to be built as, asked before building it: only
// the streaming designs, approximately timed or with sleeping hardware (which
// they lack); every other design is built either way.
TEST(HlsRegistry, BuildRefusalNamesWhatTheDesignCannotBeBuiltAs) {
  for (const VariantEntry& e : variant_registry()) {
    const auto v = make_variant(e.name);
    EXPECT_EQ(build_refusal(*v, false, false), "") << e.name;
    const std::string at = build_refusal(*v, false, true);
    const std::string sleep = build_refusal(*v, true, false);
    if (v->streams()) {
      EXPECT_NE(at.find("modelled loosely timed only"), std::string::npos) << e.name << ": " << at;
      EXPECT_NE(sleep.find("variant " + v->name() + " has no sleeping hardware"), std::string::npos)
          << e.name << ": " << sleep;
    } else {
      EXPECT_EQ(at, "") << e.name;
      EXPECT_EQ(sleep.empty(), v->can_sleep()) << e.name << ": " << sleep;
    }
  }
}

TEST(HlsRegistry, EveryRowMakesItsDesignUnderItsName) {
  std::set<std::string> names;
  for (const VariantEntry& e : variant_registry()) {
    EXPECT_TRUE(names.insert(e.name).second) << "two rows named " << e.name;
    const auto v = make_variant(e.name);
    if (e.parameter.letter.empty()) {
      EXPECT_EQ(v->name(), e.name);
    } else {
      EXPECT_EQ(v->name(), e.name + ":" + std::to_string(e.parameter.fallback));
      EXPECT_EQ(make_variant(e.name + ":" + std::to_string(e.parameter.max))->name(),
                e.name + ":" + std::to_string(e.parameter.max));
      EXPECT_EQ(v->summary().find("{" + e.parameter.letter + "}"), std::string::npos) << v->summary();
    }
    EXPECT_FALSE(v->summary().empty());
    EXPECT_FALSE(v->functional_kernel().empty());
  }
  ASSERT_EQ(variant_list().size(), variant_registry().size());
  EXPECT_EQ(variant_list()[3].name, "multi-pe:4");
  EXPECT_EQ(variant_list()[3].summary.rfind("4 processing elements", 0), 0u) << variant_list()[3].summary;
}

TEST(HlsRegistry, UnknownNamesListTheKnownOnesFromTheTable) {
  EXPECT_EQ(known_variants(), "paper, paper-fixed, pipelined, multi-pe[:P], streaming[:D], paper-banked[:B]");
  EXPECT_EQ(error_of("papr"), "unknown variant 'papr' (known: " + known_variants() + ")");
  EXPECT_EQ(error_of("paper:2"), "unknown variant 'paper:2' (known: " + known_variants() + ")");
  EXPECT_EQ(error_of(""), "unknown variant '' (known: " + known_variants() + ")");
}

TEST(HlsRegistry, ParametersOutOfRangeNameTheParameter) {
  for (const char* bad : {"multi-pe:0", "multi-pe:65", "multi-pe:", "multi-pe:4x", "multi-pe:-1"}) {
    EXPECT_EQ(error_of(bad), std::string("variant '") + bad + "': the number of processing elements must be 1..64");
  }
  EXPECT_EQ(error_of("streaming:99"), "variant 'streaming:99': the fused depth must be 1..64");
  EXPECT_EQ(make_variant("streaming:1")->name(), "streaming:1");
  EXPECT_EQ(error_of("paper-banked:1"), "variant 'paper-banked:1': the number of banks must be 2..16");
}

TEST(HlsRegistry, TheDocsTableIsTheRegistrys) {
  const std::string why =
      clothsoc::testing::check_marked_block(CLOTHSOC_SOURCE_DIR "/docs/variants.md", "variants", variants_markdown());
  EXPECT_TRUE(why.empty()) << why;
}

} // namespace
