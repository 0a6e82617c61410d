// Tests that hold a document to the code: a block of a markdown file between a
// pair of marker comments, <!-- NAME:begin ... --> and <!-- NAME:end -->, must
// be what the code renders. With CLOTHSOC_UPDATE_DOCS=1 in the environment the
// check rewrites the block instead (then review the diff and commit it).
#pragma once

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace clothsoc::testing {

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
  }
  return lines;
}

// A line diff (longest common subsequence; the blocks are a few dozen lines):
// "-" lines are in `have` only, "+" lines in `want` only.
inline std::string line_diff(const std::vector<std::string>& have, const std::vector<std::string>& want) {
  const std::size_t n = have.size(), m = want.size();
  std::vector<std::vector<std::size_t>> common(n + 1, std::vector<std::size_t>(m + 1, 0));
  for (std::size_t i = n; i-- > 0;) {
    for (std::size_t j = m; j-- > 0;) {
      common[i][j] = have[i] == want[j] ? common[i + 1][j + 1] + 1 : std::max(common[i + 1][j], common[i][j + 1]);
    }
  }
  std::string diff;
  std::size_t i = 0, j = 0;
  while (i < n || j < m) {
    if (i < n && j < m && have[i] == want[j]) {
      ++i, ++j;
    } else if (i < n && (j == m || common[i + 1][j] >= common[i][j + 1])) {
      diff += "- " + have[i++] + "\n";
    } else {
      diff += "+ " + want[j++] + "\n";
    }
  }
  return diff;
}

// Empty when the block `name` of `path` is `want` (the block stands between
// blank lines, so that markdown sees a table; they are not part of it), or was
// rewritten to it; else why not, with a line diff and the text to paste.
inline std::string check_marked_block(const std::string& path, const std::string& name, const std::string& want) {
  std::string doc;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      return "cannot read " + path;
    }
    std::ostringstream text;
    text << in.rdbuf();
    doc = text.str();
  }
  const std::string begin_marker = "<!-- " + name + ":begin";
  const std::string end_marker = "<!-- " + name + ":end -->";
  const auto begin = doc.find(begin_marker);
  if (begin == std::string::npos) {
    return path + " has no line starting " + begin_marker;
  }
  const auto start = doc.find('\n', begin);
  const auto end = doc.find(end_marker, begin);
  if (start == std::string::npos || end == std::string::npos || end < start) {
    return path + " has no " + end_marker + " after " + begin_marker;
  }
  const std::string region = "\n\n" + want + "\n";
  const std::string have = doc.substr(start, end - start);
  if (have == region) {
    return {};
  }
  if (const char* update = std::getenv("CLOTHSOC_UPDATE_DOCS"); update != nullptr && std::string(update) == "1") {
    std::ofstream out(path, std::ios::binary);
    out << doc.substr(0, start) << region << doc.substr(end);
    return out.good() ? std::string{} : "cannot write " + path;
  }
  return path + ": the block '" + name + "' differs from what the code renders.\n" +
         "Lines with - are in the document only, lines with + in the code's only:\n" +
         line_diff(lines_of(have), lines_of(region)) +
         "\nThe block to paste between the markers (or run the test with CLOTHSOC_UPDATE_DOCS=1 to rewrite it):\n" +
         want;
}

} // namespace clothsoc::testing
