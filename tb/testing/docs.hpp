// Tests that hold a document to the code: the text between a pair of marker
// comments in a markdown file (<!-- NAME:begin ... --> and <!-- NAME:end -->).
#pragma once

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace clothsoc::testing {

// The lines strictly between the begin and the end marker of `name` in `path`
// (each with its newline); throws std::runtime_error naming what is missing.
inline std::string marked_block(const std::string& path, const std::string& name) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error("cannot read " + path);
  }
  const std::string begin = "<!-- " + name + ":begin";
  const std::string end = "<!-- " + name + ":end";
  std::string line, block;
  bool inside = false, found_begin = false;
  while (std::getline(in, line)) {
    if (line.rfind(begin, 0) == 0) {
      inside = found_begin = true;
    } else if (line.rfind(end, 0) == 0) {
      if (!inside) {
        break;
      }
      return block;
    } else if (inside) {
      block += line + "\n";
    }
  }
  throw std::runtime_error(path + ": no " + (found_begin ? end : begin) + " marker");
}

} // namespace clothsoc::testing
