// "Did you mean": the edit distance (with swaps of neighbours) and the choice
// of the nearest name, near enough to be a slip.
#include "tb/suggest.hpp"

#include <gtest/gtest.h>

namespace {

using clothsoc::tb::closest;
using clothsoc::tb::did_you_mean;
using clothsoc::tb::edit_distance;

TEST(Suggest, EditDistanceCountsEachEditOnce) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("frames", "frames"), 0u);
  EXPECT_EQ(edit_distance("frmaes", "frames"), 1u); // two neighbours swapped
  EXPECT_EQ(edit_distance("drap", "drape"), 1u);
  EXPECT_EQ(edit_distance("streming", "streaming"), 1u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
}

TEST(Suggest, TheNearestNameIfNearEnough) {
  const std::vector<std::string> opts = {"--frames", "--frame-rate", "--mesh", "--iterations"};
  EXPECT_EQ(closest("--frmaes", opts), "--frames");
  EXPECT_EQ(closest("--mesg", opts), "--mesh");
  EXPECT_EQ(closest("--bogus", opts), std::nullopt);  // nothing near
  EXPECT_EQ(closest("--frames", opts), std::nullopt); // an exact match needs no suggestion
  EXPECT_EQ(closest("x", {"y"}), "y");                // one edit is always near enough
  EXPECT_EQ(closest("ab", {"xy"}), std::nullopt);
}

TEST(Suggest, DidYouMeanReadsAsTheEndOfAMessage) {
  EXPECT_EQ(did_you_mean("swep", {"run", "sweep"}), "; did you mean 'sweep'?");
  EXPECT_EQ(did_you_mean("zzz", {"run", "sweep"}), "");
}

} // namespace
