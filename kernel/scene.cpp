// Scene files: parsing JSON into a Scene, validating every field (the message
// names the field and where the scene came from), and writing a Scene back as
// JSON, each by walking the table of scene keys (kernel/scene_keys.cpp). The
// format is documented in scenes/README.md.
#include "kernel/scene.hpp"

#include "kernel/scene_keys.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace clothsoc::kernel {
namespace {

using scene_keys::describe;
using scene_keys::dump;
using scene_keys::Json;
using scene_keys::Key;
using scene_keys::name_or_number;
using scene_keys::prefix_of;
using scene_keys::Reader;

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

void validate(const Scene& s, const std::string& origin) {
  const scene_keys::Checker checker(origin);
  for (const Key* key : scene_keys::check_order()) {
    if (key->check) {
      key->check(s, checker, std::string(key->name));
    }
  }
  for (const Key& key : scene_keys::keys()) {
    if (key.check_last) {
      key.check_last(s, checker, std::string(key.name));
    }
  }
}

} // namespace

// ---------------------------------------------------------------- public functions

std::string to_string(Model m) {
  return name_or_number(scene_keys::kModels, m);
}
std::string to_string(Solver s) {
  return name_or_number(scene_keys::kSolvers, s);
}
std::string to_string(Rsqrt r) {
  return name_or_number(scene_keys::kRsqrts, r);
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
  static const std::vector<std::string_view> allowed = scene_keys::names(scene_keys::keys());
  reader.check_keys(root, allowed, "");

  Scene s;
  for (const Key* key : scene_keys::read_order()) {
    const std::string name(key->name);
    if (root.contains(name)) {
      key->read(reader, root[name], s, name);
    }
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
  // In the table's order, one key a line.
  const auto keys = scene_keys::keys();
  std::string out = "{\n";
  for (std::size_t k = 0; k < keys.size(); ++k) {
    out += "  " + dump(Json(std::string(keys[k].name))) + ": " + dump(keys[k].write(s));
    out += k + 1 < keys.size() ? ",\n" : "\n";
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
    if (!scene_keys::pin_inside(pin, s.n)) {
      throw SceneError(prefix_of(s.name.empty() ? "scene" : "scene '" + s.name + "'") +
                       scene_keys::pin_outside_message(s, k));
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
