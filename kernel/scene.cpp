// Scene files: parsing JSON into a Scene, validating every field (the message
// names the field and where the scene came from), and writing a Scene back as
// JSON, each by walking the table of scene keys (kernel/scene_keys.cpp). The
// format is documented in scenes/README.md.
#include "kernel/scene.hpp"

#include "kernel/scene_keys.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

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

// Refuses text larger than kMaxSceneBytes or nesting arrays and objects deeper
// than kMaxSceneDepth, by a scan outside strings before anything is parsed (so no
// deep value is ever built, printed or destroyed).
void check_text_limits(const std::string& text, const Reader& reader) {
  if (text.size() > kMaxSceneBytes) {
    reader.fail("the scene is " + std::to_string(text.size()) + " bytes, more than the limit of " +
                std::to_string(kMaxSceneBytes) + " bytes (1 MiB)");
  }
  int depth = 0;
  bool in_string = false, escaped = false;
  std::size_t line = 1;
  for (const char ch : text) {
    if (ch == '\n') {
      ++line;
    }
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (ch == '\\') {
        escaped = true;
      } else if (ch == '"') {
        in_string = false;
      }
    } else if (ch == '"') {
      in_string = true;
    } else if (ch == '[' || ch == '{') {
      if (++depth > kMaxSceneDepth) {
        reader.fail("arrays and objects nested more than " + std::to_string(kMaxSceneDepth) + " levels deep (at line " +
                    std::to_string(line) + "); a scene needs 3");
      }
    } else if (ch == ']' || ch == '}') {
      --depth; // unbalanced text is the parser's to report
    }
  }
}

// Parses JSON text, refusing a key repeated within one object (nlohmann would keep
// the last one silently).
Json parse_json(const std::string& text, const Reader& reader) {
  check_text_limits(text, reader);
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
        duplicate = "duplicate key '" + scene_keys::clip(key, 40) + "'";
        if (objects.size() > 1) {
          duplicate += " in field '" + scene_keys::clip(objects[objects.size() - 2].last_key, 40) + "'";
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

std::vector<std::string> scene_names(const std::string& scenes_dir, std::error_code& ec) {
  std::vector<std::string> names;
  ec.clear();
  for (std::filesystem::directory_iterator it(scenes_dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() == ".json") {
      names.push_back(it->path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

Scene load_scene(const std::string& name_or_path, const std::string& scenes_dir) {
  namespace fs = std::filesystem;
  const bool is_path = name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".json");
  const std::string path = is_path ? name_or_path : scenes_dir + "/" + name_or_path + ".json";
  std::error_code ec;

  if (!is_path && !fs::exists(path, ec)) {
    std::string message = "unknown scene '" + name_or_path + "' (there is no " + path + ")";
    const std::vector<std::string> names = scene_names(scenes_dir, ec);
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
  // stat before opening: a FIFO would block the open (and a read), a device such
  // as /dev/zero never ends; only a regular file of at most kMaxSceneBytes is read.
  const auto refuse = [&](const std::string& why) {
    throw SceneError("cannot read scene file '" + path + "': " + why);
  };
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    refuse(std::strerror(errno));
  }
  const auto check_stat = [&](const struct stat& info) {
    if (S_ISDIR(info.st_mode)) {
      refuse("it is a directory");
    }
    if (!S_ISREG(info.st_mode)) {
      refuse(std::string("it is not a regular file (") +
             (S_ISFIFO(info.st_mode)   ? "a FIFO"
              : S_ISCHR(info.st_mode)  ? "a character device"
              : S_ISBLK(info.st_mode)  ? "a block device"
              : S_ISSOCK(info.st_mode) ? "a socket"
                                       : "not a file") +
             ")");
    }
    if (static_cast<std::uint64_t>(info.st_size) > kMaxSceneBytes) {
      refuse("it is " + std::to_string(info.st_size) + " bytes, more than the limit of " +
             std::to_string(kMaxSceneBytes) + " bytes (1 MiB)");
    }
  };
  check_stat(st);
  // O_NONBLOCK: should the path become a FIFO between stat and open, the open does
  // not block, and fstat refuses it.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    refuse(std::strerror(errno));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (::fstat(fd, &st) != 0) {
    refuse(std::strerror(errno));
  }
  check_stat(st);
  std::string text;
  char buffer[65536];
  for (;;) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got < 0) {
      if (errno == EINTR) {
        continue;
      }
      refuse(std::string("read error: ") + std::strerror(errno));
    }
    if (got == 0) {
      break;
    }
    text.append(buffer, static_cast<std::size_t>(got));
    if (text.size() > kMaxSceneBytes) { // it grew after the stat
      refuse("it is more than the limit of " + std::to_string(kMaxSceneBytes) + " bytes (1 MiB)");
    }
  }

  Scene s = parse_scene(text, path);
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
