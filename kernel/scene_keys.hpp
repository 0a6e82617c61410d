// The keys of a scene file as one table (kernel/scene_keys.cpp): each row is a
// key with the text scenes/README.md documents it by and the code that reads,
// writes and checks it. parse_scene, validate_scene and scene_to_json
// (kernel/scene.cpp) walk the rows and scene_keys_markdown() renders the
// README's table from them, so adding a key means a field in struct Scene and
// a row here, nothing else.
//
// Internal to kernel/: it includes nlohmann/json, which kernel/ links privately.
#pragma once

#include "kernel/scene.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace clothsoc::kernel::scene_keys {

using Json = nlohmann::json;

// ---------------------------------------------------------------- names of enums

template <class E> struct Named {
  E value;
  const char* name;
};

inline constexpr std::array<Named<Model>, 2> kModels{{{Model::Reference, "reference"}, {Model::Textbook, "textbook"}}};
inline constexpr std::array<Named<Solver>, 3> kSolvers{{
    {Solver::Jacobi, "jacobi"},
    {Solver::GaussSeidel, "gauss-seidel"},
    {Solver::ColoredGaussSeidel, "colored-gs"},
}};
inline constexpr std::array<Named<Rsqrt>, 4> kRsqrts{{
    {Rsqrt::Exact, "exact"},
    {Rsqrt::Quake0, "quake0"},
    {Rsqrt::Quake1, "quake1"},
    {Rsqrt::Quake2, "quake2"},
}};

template <class E, std::size_t N> const char* find_name(const std::array<Named<E>, N>& table, E value) {
  for (const auto& entry : table) {
    if (entry.value == value) {
      return entry.name;
    }
  }
  return nullptr;
}

template <class E, std::size_t N> std::string name_or_number(const std::array<Named<E>, N>& table, E value) {
  const char* name = find_name(table, value);
  return name ? std::string(name) : "invalid value " + std::to_string(static_cast<int>(value));
}

// ---------------------------------------------------------------- formatting

// The shortest decimal that reads back as the same float ("0.025", "1e-30", "nan").
std::string format_float(float v);
std::string format_vec3(const std::array<float, 3>& v);
std::string dump(const Json& j);
// "string \"32\"", "number 1.5", "array [1,2]", "null": what a JSON value is, for messages.
// Built without writing the whole value out: bounded for any size or depth.
std::string describe(const Json& j);
// text, cut to at most max_chars characters (ending in "..." when cut).
std::string clip(std::string_view text, std::size_t max_chars);
std::string prefix_of(const std::string& origin);

// ---------------------------------------------------------------- reading JSON values

// Reads typed values out of a JSON document; every failure names the field.
class Reader {
public:
  explicit Reader(const std::string& origin) : prefix_(prefix_of(origin)) {}

  [[noreturn]] void fail(const std::string& message) const { throw SceneError(prefix_ + message); }

  void check_keys(const Json& object, const std::vector<std::string_view>& allowed, const std::string& where) const {
    for (const auto& item : object.items()) {
      const std::string& key = item.key();
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) {
        continue;
      }
      std::string message = "unknown key '" + clip(key, 40) + "'";
      if (!where.empty()) {
        message += " in field '" + where + "'";
      }
      const std::string_view guess = key.size() <= 64 ? closest(key, allowed) : std::string_view();
      if (!guess.empty()) {
        message += " (did you mean '" + std::string(guess) + "'?)";
      } else {
        message += "; the keys are:";
        for (std::size_t k = 0; k < allowed.size(); ++k) {
          message += (k ? ", " : " ") + std::string(allowed[k]);
        }
      }
      fail(message);
    }
  }

  int read_int(const Json& j, const std::string& field) const {
    constexpr auto lo = std::numeric_limits<int>::min();
    constexpr auto hi = std::numeric_limits<int>::max();
    if (j.is_number_unsigned()) {
      const auto v = j.get<std::uint64_t>();
      if (v > static_cast<std::uint64_t>(hi)) {
        fail("field '" + field + "' must be an integer that fits in 32 bits, got " + dump(j));
      }
      return static_cast<int>(v);
    }
    if (j.is_number_integer()) {
      const auto v = j.get<std::int64_t>();
      if (v < lo || v > hi) {
        fail("field '" + field + "' must be an integer that fits in 32 bits, got " + dump(j));
      }
      return static_cast<int>(v);
    }
    if (j.is_number_float()) { // 32.0 is an integer written as a float: accept it
      const auto v = j.get<double>();
      if (std::trunc(v) != v) {
        fail("field '" + field + "' must be an integer, got " + dump(j));
      }
      if (v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
        fail("field '" + field + "' must be an integer that fits in 32 bits, got " + dump(j));
      }
      return static_cast<int>(v);
    }
    fail("field '" + field + "' must be an integer, got " + describe(j));
  }

  float read_float(const Json& j, const std::string& field) const {
    if (!j.is_number()) {
      fail("field '" + field + "' must be a number, got " + describe(j));
    }
    const auto v = j.get<double>();
    if (std::isfinite(v) && std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max())) {
      fail("field '" + field + "' must be a number within float range (about 3.4e38), got " + dump(j));
    }
    return static_cast<float>(v);
  }

  bool read_bool(const Json& j, const std::string& field) const {
    if (!j.is_boolean()) {
      fail("field '" + field + "' must be true or false, got " + describe(j));
    }
    return j.get<bool>();
  }

  std::string read_string(const Json& j, const std::string& field) const {
    if (!j.is_string()) {
      fail("field '" + field + "' must be a string, got " + describe(j));
    }
    return j.get<std::string>();
  }

  std::array<float, 3> read_vec3(const Json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != 3) {
      fail("field '" + field + "' must be an array of 3 numbers [x, y, z], got " + describe(j));
    }
    std::array<float, 3> v{};
    for (std::size_t k = 0; k < 3; ++k) {
      v[k] = read_float(j[k], field + "[" + std::to_string(k) + "]");
    }
    return v;
  }

  template <class E, std::size_t N>
  E read_enum(const Json& j, const std::string& field, const std::array<Named<E>, N>& table) const {
    const std::string text = j.is_string() ? j.get<std::string>() : std::string();
    for (const auto& entry : table) {
      if (j.is_string() && text == entry.name) {
        return entry.value;
      }
    }
    std::string choices;
    for (std::size_t k = 0; k < N; ++k) {
      choices += (k ? ", \"" : "\"") + std::string(table[k].name) + "\"";
    }
    fail("field '" + field + "' must be one of " + choices + ", got " + describe(j));
  }

private:
  // The allowed key nearest to a misspelt one (edit distance <= 2), or "".
  static std::string_view closest(std::string_view key, const std::vector<std::string_view>& allowed) {
    std::string_view best;
    std::size_t best_distance = 3;
    for (const std::string_view candidate : allowed) {
      const std::size_t d = edit_distance(key, candidate);
      if (d < best_distance && d < std::max<std::size_t>(candidate.size(), 2)) {
        best = candidate;
        best_distance = d;
      }
    }
    return best;
  }

  static std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) {
      row[j] = j;
    }
    for (std::size_t i = 1; i <= a.size(); ++i) {
      std::size_t diagonal = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t above = row[j];
        const std::size_t substitute = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
        row[j] = std::min({above + 1, row[j - 1] + 1, substitute});
        diagonal = above;
      }
    }
    return row[b.size()];
  }

  std::string prefix_;
};

// ---------------------------------------------------------------- checking values

// Validation failures: the message names the field, after the scene's origin.
class Checker {
public:
  explicit Checker(const std::string& origin) : prefix_(prefix_of(origin)) {}

  [[noreturn]] void fail(const std::string& message) const { throw SceneError(prefix_ + message); }
  // "field 'F' " + what.
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    fail("field '" + field + "' " + what);
  }

  void finite(float v, const std::string& field) const {
    if (!std::isfinite(v)) {
      fail(field, "must be a finite number, got " + format_float(v));
    }
  }
  void finite3(const std::array<float, 3>& v, const std::string& field) const {
    for (std::size_t k = 0; k < 3; ++k) {
      finite(v[k], field + "[" + std::to_string(k) + "]");
    }
  }
  void positive(float v, const std::string& field) const {
    if (!(std::isfinite(v) && v > 0.0f)) {
      fail(field, "must be a finite number > 0, got " + format_float(v));
    }
  }

private:
  std::string prefix_;
};

// ---------------------------------------------------------------- the table

// One key of a scene file, or of an object inside one (sphere.center). `field`
// is the key's name in messages: "n", "sphere.radius".
struct Key {
  std::string_view name;

  // The columns of scenes/README.md's table. An empty `default_text` means the
  // default is whatever `write` gives for a default Scene, so it cannot drift.
  std::string_view type{};
  std::string_view default_text{};
  std::string_view range{};
  std::string_view models{};
  std::string_view meaning{};

  // Sets the key's field from its JSON value (called only for a key present).
  void (*read)(const Reader& reader, const Json& j, Scene& s, const std::string& field) = nullptr;
  Json (*write)(const Scene& s) = nullptr;
  // The key's own rules: range, and what the reference model refuses.
  void (*check)(const Scene& s, const Checker& c, const std::string& field) = nullptr;
  // Rules run after every key's `check`: what needs the rest of the scene valid
  // first (pins need n), and a collider's contents.
  void (*check_last)(const Scene& s, const Checker& c, const std::string& field) = nullptr;

  // The keys of an object value (sphere, plane); empty for other keys.
  std::span<const Key> fields{};
};

// The top-level keys in the order scene_to_json writes them and unknown-key
// messages list them (which also breaks ties between equally close suggestions).
std::span<const Key> keys();
// The order parse_scene reads them in, and validate_scene checks them in: it
// decides the message of a scene with several faults.
std::span<const Key* const> read_order();
std::span<const Key* const> check_order();

std::vector<std::string_view> names(std::span<const Key> table);

// Pinned vertex k of s against the n x n grid (pinned_indices checks it too).
bool pin_inside(const std::array<int, 2>& pin, int n);
std::string pin_outside_message(const Scene& s, std::size_t k);

} // namespace clothsoc::kernel::scene_keys
