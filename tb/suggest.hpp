// "Did you mean": the nearest of a set of names to a misspelt one, by edit
// distance (insertions, deletions, substitutions and swaps of two neighbours
// each count one), if it is near enough to be a likely slip.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace clothsoc::tb {

// The optimal-string-alignment distance between a and b.
std::size_t edit_distance(const std::string& a, const std::string& b);

// The candidate nearest to `word`, if within max(1, |word| / 3) edits (the
// first of equals, in the order given); none for an exact match or none near.
std::optional<std::string> closest(const std::string& word, const std::vector<std::string>& candidates);

// "; did you mean 'X'?" for the closest candidate, else "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

} // namespace clothsoc::tb
