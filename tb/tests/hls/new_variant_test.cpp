// docs/new-variant.md, the tutorial that adds a design, cannot rot: its code is
// the tree's (every C++ block it shows stands in the file it names), and its
// figures are the model's (its tables are rendered here; CLOTHSOC_UPDATE_DOCS=1
// rewrites them). tb/tests/cli/clothsim_cli_test.sh new_variant_tutorial runs
// its commands and holds the SoC's cycles to the same tables.
#include "hls/library.hpp"
#include "hls/registry.hpp"
#include "tb/testing/docs.hpp"
#include "tb/testing/helpers.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace clothsoc::hls;

const std::string kDoc = CLOTHSOC_SOURCE_DIR "/docs/new-variant.md";

const auto& slurp = clothsoc::testing::read_file;

std::string thousands(std::uint64_t v) {
  return with_thousands(v);
}

// Kernel cycles of one frame of a design that keeps the mesh on chip, as the
// SoC times it with the paper's 256-bit port (the copy loops bind, not the DMA).
std::uint64_t kernel_cycles(const TimedVariant& v, std::uint32_t n, std::uint32_t iterations) {
  std::uint64_t c = v.copy_in_cycles(n) + v.copy_out_cycles(n);
  for (const PhaseStep& s : v.compute_steps(n, iterations)) {
    c += s.cycles;
  }
  return c;
}

const std::vector<std::string> kDesigns = {"paper-fixed", "paper-banked:2", "paper-banked:5", "paper-banked:7"};

// Per design and mesh: the six relax loops' II.
std::string relax_table() {
  std::string s = "| design | mesh | II of relax1..6 | relax cycles an iteration |\n| --- | --- | --- | --- |\n";
  for (const std::string& name : kDesigns) {
    const auto v = make_variant(name);
    for (std::uint32_t n : {32u, 64u, 256u}) {
      std::string ii;
      std::uint64_t cycles = 0;
      for (const LoopTiming& t : v->loop_timings(n)) {
        if (t.name.rfind("validate.relax", 0) == 0) {
          if (!ii.empty()) {
            ii += ' ';
          }
          ii += std::to_string(t.ii);
          cycles += t.cycles;
        }
      }
      s += "| `" + name + "` | " + std::to_string(n) + "x" + std::to_string(n) + " | " + ii + " | " +
           thousands(cycles) + " |\n";
    }
  }
  return s;
}

// Per design and point: kernel cycles, time at 100 MHz, buffers, DSP and the fit.
std::string figures_table() {
  std::string s = "| design | mesh | iterations | kernel cycles | ms at 100 MHz | BRAM_18K | DSP | fits the VU9P |\n"
                  "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  struct Point {
    std::uint32_t n, iterations;
  };
  for (const std::string& name : kDesigns) {
    const auto v = make_variant(name);
    for (const Point p : {Point{32, 1}, Point{32, 96}, Point{64, 1}, Point{256, 1}}) {
      const std::uint64_t c = kernel_cycles(*v, p.n, p.iterations);
      const Resources r = v->resources(p.n);
      char ms[32];
      std::snprintf(ms, sizeof ms, "%.4f", static_cast<double>(c) / 1e5);
      s += "| `" + name + "` | " + std::to_string(p.n) + "x" + std::to_string(p.n) + " | " +
           std::to_string(p.iterations) + " | " + thousands(c) + " | " + ms + " | " + thousands(r.memory.bram18k) +
           " | " + std::to_string(r.dsp) + " | " + (r.fits(vu9p()) ? "yes" : "no") + " |\n";
    }
  }
  return s;
}

TEST(HlsNewVariant, TheTutorialsTablesAreTheModels) {
  for (const auto& [block, table] : std::vector<std::pair<std::string, std::string>>{
           {"new-variant-relax", relax_table()}, {"new-variant-figures", figures_table()}}) {
    const std::string why = clothsoc::testing::check_marked_block(kDoc, block, table);
    EXPECT_TRUE(why.empty()) << why;
  }
}

// Each ```cpp block after a line "<!-- file: PATH -->" stands verbatim in PATH
// (relative to the source tree), so the tutorial shows what the tree builds.
TEST(HlsNewVariant, TheTutorialsCodeIsTheTrees) {
  std::istringstream doc(slurp(kDoc));
  std::string line, path, block;
  bool in_block = false;
  int blocks = 0;
  while (std::getline(doc, line)) {
    if (in_block) {
      if (line == "```") {
        in_block = false;
        const std::string file = slurp(std::string(CLOTHSOC_SOURCE_DIR) + "/" + path);
        ASSERT_FALSE(file.empty()) << "the tutorial names " << path << ", which is empty or missing";
        EXPECT_NE(file.find(block), std::string::npos)
            << "docs/new-variant.md shows code that is not in " << path << ":\n"
            << block;
        ++blocks;
        path.clear();
      } else {
        block += line + "\n";
      }
    } else if (line.rfind("<!-- file: ", 0) == 0) {
      path = line.substr(11, line.find(" -->") - 11);
    } else if (line == "```cpp" && !path.empty()) {
      in_block = true;
      block.clear();
    }
  }
  EXPECT_FALSE(in_block) << "an unterminated code block";
  EXPECT_GE(blocks, 3) << "the tutorial's code blocks (the design's file, the registry row, the factory)";
}

// The tutorial's design is in the registry under its name, apart from the
// default sweep, and computes what the reference computes.
TEST(HlsNewVariant, TheTutorialsDesignIsRegistered) {
  const auto v = make_variant("paper-banked:5");
  EXPECT_EQ(v->name(), "paper-banked:5");
  EXPECT_EQ(v->functional_kernel(), "reference");
  bool found = false;
  for (const VariantInfo& info : variant_list()) {
    if (info.name == "paper-banked:2") {
      found = true;
      EXPECT_FALSE(info.in_default_sweep);
    }
  }
  EXPECT_TRUE(found);
}

} // namespace
