// Scene files: parsing JSON into a Scene, validating every field (the message
// names the field and where the scene came from), and writing a Scene back as
// JSON. The format is documented in scenes/README.md.
#include "kernel/scene.hpp"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>

namespace clothsoc::kernel {
namespace {

using Json = nlohmann::json;

// Memory a run needs per vertex, used to refuse meshes that cannot fit: a vertex is
// 6 floats (position and velocity, the 24-byte PackedVertex), and a run holds about
// 4 copies of it (the kernel's state, the solver's scratch buffer, the DDR model's
// memory image and the host's copy of the frame): 6 * 4 bytes * 4 = 96 bytes.
constexpr std::uint64_t kFloatsPerVertex = 6;
constexpr std::uint64_t kCopiesPerVertex = 4;
constexpr std::uint64_t kBytesPerVertex = kFloatsPerVertex * sizeof(float) * kCopiesPerVertex;
static_assert(kBytesPerVertex == 96);

// ---------------------------------------------------------------- names of enums

template <class E> struct Named {
  E value;
  const char* name;
};

constexpr std::array<Named<Model>, 2> kModels{{{Model::Reference, "reference"}, {Model::Textbook, "textbook"}}};
constexpr std::array<Named<Solver>, 3> kSolvers{{
    {Solver::Jacobi, "jacobi"},
    {Solver::GaussSeidel, "gauss-seidel"},
    {Solver::ColoredGaussSeidel, "colored-gs"},
}};
constexpr std::array<Named<Rsqrt>, 4> kRsqrts{{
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
std::string format_float(float v) {
  if (std::isnan(v)) {
    return "nan";
  }
  if (std::isinf(v)) {
    return v > 0 ? "inf" : "-inf";
  }
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string format_vec3(const std::array<float, 3>& v) {
  return "[" + format_float(v[0]) + ", " + format_float(v[1]) + ", " + format_float(v[2]) + "]";
}

// A byte count in decimal units: "3.8 TB", "25 GB".
std::string format_bytes(double bytes) {
  static constexpr std::array<const char*, 7> kUnits{"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
  std::size_t unit = 0;
  while (bytes >= 1000.0 && unit + 1 < kUnits.size()) {
    bytes /= 1000.0;
    ++unit;
  }
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(unit > 0 && bytes < 10.0 ? 1 : 0);
  out << bytes << ' ' << kUnits[unit];
  return out.str();
}

std::string dump(const Json& j) {
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// "string \"32\"", "number 1.5", "array [1,2]", "null": what a JSON value is, for messages.
std::string describe(const Json& j) {
  if (j.is_null()) {
    return "null";
  }
  std::string text = dump(j);
  if (text.size() > 40) {
    text = text.substr(0, 37) + "...";
  }
  return std::string(j.type_name()) + " " + text;
}

std::string prefix_of(const std::string& origin) {
  return origin.empty() ? std::string() : origin + ": ";
}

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
      std::string message = "unknown key '" + key + "'";
      if (!where.empty()) {
        message += " in field '" + where + "'";
      }
      const std::string_view guess = closest(key, allowed);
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

const std::vector<std::string_view> kSceneKeys{
    "name",        "model",       "n",      "dt",      "iterations", "substeps",          "frames",
    "relaxation",  "rsqrt",       "solver", "gravity", "damping",    "damping_per_frame", "zero_length_guard",
    "size",        "height",      "pinned", "sphere",  "plane",      "cull_collision",    "tolerance",
    "sleep_speed", "sleep_steps",
};
const std::vector<std::string_view> kSphereKeys{"center", "radius"};
const std::vector<std::string_view> kPlaneKeys{"normal", "offset"};

// Parses JSON text, refusing a key repeated within one object (nlohmann would keep
// the last one silently).
Json parse_json(const std::string& text, const Reader& reader) {
  struct Level {
    std::set<std::string> keys;
    std::string last_key;
  };
  std::vector<Level> objects;
  std::string duplicate;
  const Json::parser_callback_t callback = [&](int /*depth*/, Json::parse_event_t event, Json& parsed) {
    if (event == Json::parse_event_t::object_start) {
      objects.emplace_back();
    } else if (event == Json::parse_event_t::object_end && !objects.empty()) {
      objects.pop_back();
    } else if (event == Json::parse_event_t::key && !objects.empty() && parsed.is_string()) {
      const std::string key = parsed.get<std::string>();
      if (!objects.back().keys.insert(key).second && duplicate.empty()) {
        duplicate = "duplicate key '" + key + "'";
        if (objects.size() > 1) {
          duplicate += " in field '" + objects[objects.size() - 2].last_key + "'";
        }
      }
      objects.back().last_key = key;
    }
    return true;
  };
  Json root;
  try {
    root = Json::parse(text, callback);
  } catch (const Json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line L, column C: ...".
    std::string what = e.what();
    const auto bracket = what.find("] ");
    if (what.rfind("[json.exception.", 0) == 0 && bracket != std::string::npos) {
      what = what.substr(bracket + 2);
    }
    reader.fail("malformed JSON: " + what);
  }
  if (!duplicate.empty()) {
    reader.fail(duplicate);
  }
  return root;
}

// Makes a plane normal unit length (in double, rounded once to float). A normal that
// is already unit length to float precision is kept as is, so that writing a scene
// and reading it back gives the same bits.
void normalise(std::array<float, 3>& v) {
  const double x = v[0], y = v[1], z = v[2];
  const double length = std::sqrt(x * x + y * y + z * z);
  if (!std::isfinite(length) || length == 0.0 || std::fabs(length - 1.0) <= 1e-7) {
    return; // zero or non-finite normals are reported by validation
  }
  v = {static_cast<float>(x / length), static_cast<float>(y / length), static_cast<float>(z / length)};
}

// A float as a JSON number that prints as the shortest decimal reading back as the
// same float ("0.025" rather than 0.025000000372529030).
Json float_json(float v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  double d = 0.0;
  const auto back = std::from_chars(buf, res.ptr, d);
  if (back.ec != std::errc() || static_cast<float>(d) != v) {
    d = static_cast<double>(v); // exact, always reads back
  }
  return Json(d);
}

Json vec3_json(const std::array<float, 3>& v) {
  return Json::array({float_json(v[0]), float_json(v[1]), float_json(v[2])});
}

// ---------------------------------------------------------------- validation

bool pin_inside(const std::array<int, 2>& pin, int n) {
  return pin[0] >= -n && pin[0] < n && pin[1] >= -n && pin[1] < n;
}

std::string pin_outside_message(const Scene& s, std::size_t k) {
  const auto& pin = s.pinned[k];
  return "field 'pinned[" + std::to_string(k) + "]' = [" + std::to_string(pin[0]) + ", " + std::to_string(pin[1]) +
         "] is outside the " + std::to_string(s.n) + "x" + std::to_string(s.n) + " grid (rows and columns run 0.." +
         std::to_string(s.n - 1) + ", or -" + std::to_string(s.n) + "..-1 counting from the end)";
}

// The machine's physical memory in bytes, or 0 when unknown.
double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) {
    return 0.0;
  }
  return static_cast<double>(pages) * static_cast<double>(page_size);
}

void check_mesh_size(int n, const std::function<void(const std::string&)>& bad) {
  const auto side = static_cast<std::uint64_t>(n); // n >= 2 here; n*n < 2^62 cannot overflow
  const std::uint64_t vertices = side * side;
  const double needed = static_cast<double>(vertices) * static_cast<double>(kBytesPerVertex);
  const double available = physical_memory_bytes();
  if (available > 0.0 && needed > available) {
    bad("field 'n' = " + std::to_string(n) + ": the mesh needs " + format_bytes(needed) + " (" +
        std::to_string(vertices) + " vertices x " + std::to_string(kBytesPerVertex) +
        " bytes), more than this machine's " + format_bytes(available) + " of physical memory");
  }
  // Vertex indices r*n + c are ints (pinned_indices, the kernels' loops).
  if (vertices > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
    bad("field 'n' = " + std::to_string(n) + ": n*n = " + std::to_string(vertices) +
        " vertices overflows a 32-bit vertex index (n must be at most 46340)");
  }
}

void validate(const Scene& s, const std::string& origin) {
  const std::string prefix = prefix_of(origin);
  const std::function<void(const std::string&)> bad = [&](const std::string& message) {
    throw SceneError(prefix + message);
  };
  const auto finite = [&](float v, const std::string& field) {
    if (!std::isfinite(v)) {
      bad("field '" + field + "' must be a finite number, got " + format_float(v));
    }
  };
  const auto finite3 = [&](const std::array<float, 3>& v, const std::string& field) {
    for (std::size_t k = 0; k < 3; ++k) {
      finite(v[k], field + "[" + std::to_string(k) + "]");
    }
  };
  const auto positive = [&](float v, const std::string& field) {
    if (!(std::isfinite(v) && v > 0.0f)) {
      bad("field '" + field + "' must be a finite number > 0, got " + format_float(v));
    }
  };

  if (!find_name(kModels, s.model)) {
    bad("field 'model' has an " + name_or_number(kModels, s.model));
  }
  if (!find_name(kRsqrts, s.rsqrt)) {
    bad("field 'rsqrt' has an " + name_or_number(kRsqrts, s.rsqrt));
  }
  if (!find_name(kSolvers, s.solver)) {
    bad("field 'solver' has an " + name_or_number(kSolvers, s.solver));
  }

  if (s.n < 2) {
    bad("field 'n' must be an integer >= 2, got " + std::to_string(s.n));
  }
  check_mesh_size(s.n, bad);

  positive(s.dt, "dt");
  if (s.iterations < 0) {
    bad("field 'iterations' must be an integer >= 0, got " + std::to_string(s.iterations));
  }
  if (s.substeps < 1) {
    bad("field 'substeps' must be an integer >= 1, got " + std::to_string(s.substeps));
  }
  if (s.model == Model::Reference && s.substeps != 1) {
    bad("field 'substeps' must be 1 for the reference model (the paper's algorithm has one step per frame), got " +
        std::to_string(s.substeps));
  }
  // The paper's algorithm knows one collider, the unit sphere at the origin, no
  // pins and no plane: a reference scene asking for more would silently get less.
  if (s.model == Model::Reference) {
    if (s.sphere && (s.sphere->radius != 1.0f || s.sphere->center != std::array<float, 3>{0.0f, 0.0f, 0.0f})) {
      bad("field 'sphere' must be the unit sphere at the origin for the reference model (the paper's collider); "
          "use model 'textbook' for another sphere");
    }
    if (!s.pinned.empty()) {
      bad("field 'pinned' is not supported by the reference model (the paper pins nothing); use model 'textbook'");
    }
    if (s.plane) {
      bad("field 'plane' is not supported by the reference model (the paper has only the sphere); use model "
          "'textbook'");
    }
  }
  if (s.frames < 0) {
    bad("field 'frames' must be an integer >= 0, got " + std::to_string(s.frames));
  }
  positive(s.relaxation, "relaxation");
  finite3(s.gravity, "gravity");
  if (!(std::isfinite(s.damping) && s.damping >= 0.0f && s.damping < 1.0f)) {
    bad("field 'damping' must be a finite number in [0, 1), got " + format_float(s.damping));
  }
  if (s.damping_per_frame) {
    const float d = *s.damping_per_frame;
    if (!(std::isfinite(d) && d >= 0.0f && d < 1.0f)) {
      bad("field 'damping_per_frame' must be a finite number in [0, 1), got " + format_float(d));
    }
    if (s.damping != 0.0f) {
      bad("fields 'damping' (per step) and 'damping_per_frame' both given: give one");
    }
    if (s.model == Model::Reference && d != 0.0f) {
      bad("field 'damping_per_frame' is not supported by the reference model (the paper damps nothing); use model "
          "'textbook'");
    }
  }
  positive(s.size, "size");
  finite(s.height, "height");
  if (!(std::isfinite(s.tolerance) && s.tolerance >= 0.0f)) {
    bad("field 'tolerance' must be a finite number >= 0 (0: no early exit), got " + format_float(s.tolerance));
  }
  if (!(std::isfinite(s.sleep_speed) && s.sleep_speed >= 0.0f)) {
    bad("field 'sleep_speed' must be a finite number >= 0 (0: no vertex sleeps), got " + format_float(s.sleep_speed));
  }
  if (s.sleep_steps < 1 || s.sleep_steps > kMaxSleepSteps) {
    bad("field 'sleep_steps' must be an integer in [1, " + std::to_string(kMaxSleepSteps) + "], got " +
        std::to_string(s.sleep_steps));
  }
  if (s.sleeps() && s.sleep_steps >= 1 && s.sleep_steps <= kMaxSleepSteps) {
    const float limit = sleep_speed_limit(s);
    if (s.sleep_speed > limit) {
      bad("field 'sleep_speed' must be at most " + format_float(limit) + " with sleep_steps " +
          std::to_string(s.sleep_steps) + " and this gravity, step and damping, got " + format_float(s.sleep_speed) +
          ": a vertex released from rest would stay that slow for sleep_steps steps and fall asleep in mid-air");
    }
  }

  for (std::size_t k = 0; k < s.pinned.size(); ++k) {
    if (!pin_inside(s.pinned[k], s.n)) {
      bad(pin_outside_message(s, k));
    }
  }

  if (s.sphere) {
    finite3(s.sphere->center, "sphere.center");
    positive(s.sphere->radius, "sphere.radius");
  }
  if (s.plane) {
    const auto& normal = s.plane->normal;
    finite3(normal, "plane.normal");
    const double x = normal[0], y = normal[1], z = normal[2];
    const double length = std::sqrt(x * x + y * y + z * z);
    if (length == 0.0) {
      bad("field 'plane.normal' must be non-zero, got " + format_vec3(normal));
    }
    if (std::fabs(length - 1.0) > 1e-5) {
      bad("field 'plane.normal' must be unit length, got " + format_vec3(normal) +
          " (scene files are normalised on load; normalise a normal set in code)");
    }
    finite(s.plane->offset, "plane.offset");
  }
}

} // namespace

// ---------------------------------------------------------------- public functions

std::string to_string(Model m) {
  return name_or_number(kModels, m);
}
std::string to_string(Solver s) {
  return name_or_number(kSolvers, s);
}
std::string to_string(Rsqrt r) {
  return name_or_number(kRsqrts, r);
}

void validate_scene(const Scene& s) {
  validate(s, s.name.empty() ? std::string("scene") : "scene '" + s.name + "'");
}

void validate_scene(const Scene& s, const std::string& origin) {
  validate(s, origin);
}

Scene parse_scene(const std::string& json_text, const std::string& origin) {
  const Reader reader(origin);
  const Json root = parse_json(json_text, reader);
  if (!root.is_object()) {
    reader.fail("a scene must be a JSON object {...}, got " + describe(root));
  }
  reader.check_keys(root, kSceneKeys, "");

  Scene s;
  const auto has = [&](const char* key) { return root.contains(key); };
  if (has("name")) {
    s.name = reader.read_string(root["name"], "name");
  }
  if (has("model")) {
    s.model = reader.read_enum(root["model"], "model", kModels);
  }
  if (has("n")) {
    s.n = reader.read_int(root["n"], "n");
  }
  if (has("dt")) {
    s.dt = reader.read_float(root["dt"], "dt");
  }
  if (has("iterations")) {
    s.iterations = reader.read_int(root["iterations"], "iterations");
  }
  if (has("substeps")) {
    s.substeps = reader.read_int(root["substeps"], "substeps");
  }
  if (has("frames")) {
    s.frames = reader.read_int(root["frames"], "frames");
  }
  if (has("relaxation")) {
    s.relaxation = reader.read_float(root["relaxation"], "relaxation");
  }
  if (has("rsqrt")) {
    s.rsqrt = reader.read_enum(root["rsqrt"], "rsqrt", kRsqrts);
  }
  if (has("solver")) {
    s.solver = reader.read_enum(root["solver"], "solver", kSolvers);
  }
  if (has("gravity")) {
    s.gravity = reader.read_vec3(root["gravity"], "gravity");
  }
  if (has("damping")) {
    s.damping = reader.read_float(root["damping"], "damping");
  }
  if (has("damping_per_frame") && !root["damping_per_frame"].is_null()) {
    s.damping_per_frame = reader.read_float(root["damping_per_frame"], "damping_per_frame");
  }
  if (has("zero_length_guard")) {
    s.zero_length_guard = reader.read_bool(root["zero_length_guard"], "zero_length_guard");
  }
  if (has("size")) {
    s.size = reader.read_float(root["size"], "size");
  }
  if (has("cull_collision")) {
    s.cull_collision = reader.read_bool(root["cull_collision"], "cull_collision");
  }
  if (has("tolerance")) {
    s.tolerance = reader.read_float(root["tolerance"], "tolerance");
  }
  if (has("sleep_speed")) {
    s.sleep_speed = reader.read_float(root["sleep_speed"], "sleep_speed");
  }
  if (has("sleep_steps")) {
    s.sleep_steps = reader.read_int(root["sleep_steps"], "sleep_steps");
  }
  if (has("height")) {
    s.height = reader.read_float(root["height"], "height");
  }
  if (has("pinned")) {
    const Json& pins = root["pinned"];
    if (!pins.is_array()) {
      reader.fail("field 'pinned' must be an array of [row, column] pairs, got " + describe(pins));
    }
    for (std::size_t k = 0; k < pins.size(); ++k) {
      const std::string field = "pinned[" + std::to_string(k) + "]";
      const Json& pin = pins[k];
      if (!pin.is_array() || pin.size() != 2) {
        reader.fail("field '" + field + "' must be a [row, column] pair of integers, got " + describe(pin));
      }
      s.pinned.push_back({reader.read_int(pin[0], field + "[0]"), reader.read_int(pin[1], field + "[1]")});
    }
  }
  if (has("sphere") && !root["sphere"].is_null()) {
    const Json& j = root["sphere"];
    if (!j.is_object()) {
      reader.fail("field 'sphere' must be an object {\"center\": [x, y, z], \"radius\": r} or null, got " +
                  describe(j));
    }
    reader.check_keys(j, kSphereKeys, "sphere");
    SphereCollider sphere;
    if (j.contains("center")) {
      sphere.center = reader.read_vec3(j["center"], "sphere.center");
    }
    if (j.contains("radius")) {
      sphere.radius = reader.read_float(j["radius"], "sphere.radius");
    }
    s.sphere = sphere;
  }
  if (has("plane") && !root["plane"].is_null()) {
    const Json& j = root["plane"];
    if (!j.is_object()) {
      reader.fail("field 'plane' must be an object {\"normal\": [x, y, z], \"offset\": o} or null, got " + describe(j));
    }
    reader.check_keys(j, kPlaneKeys, "plane");
    PlaneCollider plane;
    if (j.contains("normal")) {
      plane.normal = reader.read_vec3(j["normal"], "plane.normal");
    }
    if (j.contains("offset")) {
      plane.offset = reader.read_float(j["offset"], "plane.offset");
    }
    normalise(plane.normal);
    s.plane = plane;
  }

  validate(s, origin);
  return s;
}

Scene load_scene(const std::string& name_or_path, const std::string& scenes_dir) {
  namespace fs = std::filesystem;
  const bool is_path = name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".json");
  const std::string path = is_path ? name_or_path : scenes_dir + "/" + name_or_path + ".json";
  std::error_code ec;

  if (!is_path && !fs::exists(path, ec)) {
    std::string message = "unknown scene '" + name_or_path + "' (there is no " + path + ")";
    std::vector<std::string> names;
    for (fs::directory_iterator it(scenes_dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() == ".json") {
        names.push_back(it->path().stem().string());
      }
    }
    std::sort(names.begin(), names.end());
    if (ec) {
      message += "; the scenes folder '" + scenes_dir + "' cannot be read: " + ec.message();
    } else if (names.empty()) {
      message += "; the scenes folder '" + scenes_dir + "' holds no .json scene";
    } else {
      message += "; available scenes:";
      for (std::size_t k = 0; k < names.size(); ++k) {
        message += (k ? ", " : " ") + names[k];
      }
    }
    throw SceneError(message);
  }
  if (fs::is_directory(path, ec)) {
    throw SceneError("cannot read scene file '" + path + "': it is a directory");
  }

  std::ifstream file(path, std::ios::binary);
  if (!file) {
    const int error = errno;
    throw SceneError("cannot read scene file '" + path + "': " + (error ? std::strerror(error) : "open failed"));
  }
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) {
    throw SceneError("cannot read scene file '" + path + "': read error");
  }

  Scene s = parse_scene(text.str(), path);
  if (s.name.empty()) {
    s.name = fs::path(path).stem().string();
  }
  return s;
}

std::string scene_to_json(const Scene& s) {
  Json pinned = Json::array();
  for (const auto& pin : s.pinned) {
    pinned.push_back(Json::array({pin[0], pin[1]}));
  }
  Json sphere = nullptr;
  if (s.sphere) {
    sphere = Json{{"center", vec3_json(s.sphere->center)}, {"radius", float_json(s.sphere->radius)}};
  }
  Json plane = nullptr;
  if (s.plane) {
    plane = Json{{"normal", vec3_json(s.plane->normal)}, {"offset", float_json(s.plane->offset)}};
  }
  // In the struct's order, one field a line.
  const std::vector<std::pair<const char*, Json>> fields{
      {"name", s.name},
      {"model", to_string(s.model)},
      {"n", s.n},
      {"dt", float_json(s.dt)},
      {"iterations", s.iterations},
      {"substeps", s.substeps},
      {"frames", s.frames},
      {"relaxation", float_json(s.relaxation)},
      {"rsqrt", to_string(s.rsqrt)},
      {"solver", to_string(s.solver)},
      {"gravity", vec3_json(s.gravity)},
      {"damping", float_json(s.damping)},
      {"damping_per_frame", s.damping_per_frame ? float_json(*s.damping_per_frame) : Json(nullptr)},
      {"zero_length_guard", s.zero_length_guard},
      {"size", float_json(s.size)},
      {"height", float_json(s.height)},
      {"pinned", pinned},
      {"sphere", sphere},
      {"plane", plane},
      {"cull_collision", s.cull_collision},
      {"tolerance", float_json(s.tolerance)},
      {"sleep_speed", float_json(s.sleep_speed)},
      {"sleep_steps", s.sleep_steps},
  };
  std::string out = "{\n";
  for (std::size_t k = 0; k < fields.size(); ++k) {
    out += "  " + dump(Json(fields[k].first)) + ": " + dump(fields[k].second);
    out += k + 1 < fields.size() ? ",\n" : "\n";
  }
  out += "}\n";
  return out;
}

double step_damping(const Scene& s) {
  if (!s.damping_per_frame) {
    return double{s.damping};
  }
  return 1.0 - std::pow(1.0 - double{*s.damping_per_frame}, 1.0 / std::max(1, s.substeps));
}

float sleep_speed_limit(const Scene& s) {
  // A free vertex's velocity changes by g h keep - |v| (1 - keep) or more a step
  // (g: gravity's largest component, as the test is per component; keep = 1 -
  // damping); to stay within (-S, S) for K steps it must change by less than 2S
  // over K - 1 steps, so S <= (K - 1) g h keep / (2 + (K - 1)(1 - keep)) keeps it awake.
  // The reference model's rule is vz -= dt a frame (g = 1, h = dt, no damping).
  const bool reference = s.model == Model::Reference;
  const double g =
      reference
          ? 1.0
          : std::max({std::abs(double{s.gravity[0]}), std::abs(double{s.gravity[1]}), std::abs(double{s.gravity[2]})});
  if (g == 0.0) {
    return std::numeric_limits<float>::max(); // nothing accelerates a vertex at rest
  }
  const double h = reference ? double{s.dt} : double{s.dt} / std::max(1, s.substeps);
  const double keep = reference ? 1.0 : 1.0 - step_damping(s);
  const double k1 = static_cast<double>(s.sleep_steps - 1);
  return static_cast<float>(k1 * g * h * keep / (2.0 + k1 * (1.0 - keep)));
}

std::vector<int> pinned_indices(const Scene& s) {
  std::vector<int> indices;
  indices.reserve(s.pinned.size());
  for (std::size_t k = 0; k < s.pinned.size(); ++k) {
    const auto& pin = s.pinned[k];
    if (!pin_inside(pin, s.n)) {
      throw SceneError(prefix_of(s.name.empty() ? "scene" : "scene '" + s.name + "'") + pin_outside_message(s, k));
    }
    const std::int64_t r = pin[0] < 0 ? pin[0] + s.n : pin[0];
    const std::int64_t c = pin[1] < 0 ? pin[1] + s.n : pin[1];
    const std::int64_t index = r * s.n + c;
    if (index > std::numeric_limits<int>::max()) {
      throw SceneError("field 'n' = " + std::to_string(s.n) + ": vertex indices overflow 32 bits");
    }
    if (std::find(indices.begin(), indices.end(), static_cast<int>(index)) == indices.end()) {
      indices.push_back(static_cast<int>(index));
    }
  }
  return indices;
}

} // namespace clothsoc::kernel
