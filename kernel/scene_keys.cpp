// The table of scene keys (kernel/scene_keys.hpp says how it is used) and the
// markdown table of scenes/README.md rendered from it.
#include "kernel/scene_keys.hpp"

#include <unistd.h>

#include <charconv>
#include <optional>
#include <sstream>
#include <type_traits>

namespace clothsoc::kernel {
namespace scene_keys {

// ---------------------------------------------------------------- formatting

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

std::string dump(const Json& j) {
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

namespace {

// Appends j's JSON text to out, stopping (with "...") once out holds `budget`
// characters: a value is never written out whole to be cut afterwards, so a huge
// or deeply nested one costs no more than the message shows (the recursion is
// bounded by the budget, each level writing at least one character).
bool dump_bounded(const Json& j, std::string& out, std::size_t budget) {
  if (out.size() >= budget) {
    return false;
  }
  if (j.is_array() || j.is_object()) {
    out += j.is_array() ? '[' : '{';
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!first) {
        out += ',';
      }
      first = false;
      if (j.is_object()) {
        out += clip(dump(Json(it.key().substr(0, budget))), budget) + ":";
      }
      if (!dump_bounded(*it, out, budget)) {
        return false;
      }
    }
    out += j.is_array() ? ']' : '}';
    return out.size() <= budget;
  }
  if (j.is_string()) {
    const auto& text = j.get_ref<const std::string&>();
    out += dump(Json(text.substr(0, budget)));
  } else {
    out += dump(j); // a number, true, false or null: short
  }
  return out.size() <= budget;
}

} // namespace

std::string clip(std::string_view text, std::size_t max_chars) {
  if (text.size() <= max_chars) {
    return std::string(text);
  }
  return std::string(text.substr(0, max_chars > 3 ? max_chars - 3 : 0)) + "...";
}

std::string describe(const Json& j) {
  if (j.is_null()) {
    return "null";
  }
  constexpr std::size_t kShown = 40;
  std::string text;
  dump_bounded(j, text, kShown);
  return std::string(j.type_name()) + " " + clip(text, kShown);
}

std::string prefix_of(const std::string& origin) {
  return origin.empty() ? std::string() : origin + ": ";
}

namespace {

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

// ---------------------------------------------------------------- the mesh size

// Memory a run needs per vertex, used to refuse meshes that cannot fit: a vertex is
// 6 floats (position and velocity, the 24-byte PackedVertex), and a run holds about
// 4 copies of it (the kernel's state, the solver's scratch buffer, the DDR model's
// memory image and the host's copy of the frame): 6 * 4 bytes * 4 = 96 bytes.
constexpr std::uint64_t kFloatsPerVertex = 6;
constexpr std::uint64_t kCopiesPerVertex = 4;
constexpr std::uint64_t kBytesPerVertex = kFloatsPerVertex * sizeof(float) * kCopiesPerVertex;
static_assert(kBytesPerVertex == 96);

// The machine's physical memory in bytes, or 0 when unknown.
double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) {
    return 0.0;
  }
  return static_cast<double>(pages) * static_cast<double>(page_size);
}

void check_mesh_size(int n, const Checker& c) {
  const auto side = static_cast<std::uint64_t>(n); // n >= 2 here; n*n < 2^62 cannot overflow
  const std::uint64_t vertices = side * side;
  const double needed = static_cast<double>(vertices) * static_cast<double>(kBytesPerVertex);
  const double available = physical_memory_bytes();
  if (available > 0.0 && needed > available) {
    c.fail("field 'n' = " + std::to_string(n) + ": the mesh needs " + format_bytes(needed) + " (" +
           std::to_string(vertices) + " vertices x " + std::to_string(kBytesPerVertex) +
           " bytes), more than this machine's " + format_bytes(available) + " of physical memory");
  }
  // Vertex indices r*n + c are ints (pinned_indices, the kernels' loops).
  if (vertices > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
    c.fail("field 'n' = " + std::to_string(n) + ": n*n = " + std::to_string(vertices) +
           " vertices overflows a 32-bit vertex index (n must be at most 46340)");
  }
}

// ---------------------------------------------------------------- reading and writing a field

template <class T> constexpr bool kIsOptional = false;
template <class T> constexpr bool kIsOptional<std::optional<T>> = true;

// The Scene field a key holds: s.*M, or a field of an object inside the scene
// ((s.*M).*Rest, through the optional of a collider).
template <auto M, auto... Rest> decltype(auto) member(auto& object) {
  if constexpr (sizeof...(Rest) == 0) {
    return (object.*M);
  } else if constexpr (kIsOptional<std::remove_cvref_t<decltype(object.*M)>>) {
    return member<Rest...>(*(object.*M));
  } else {
    return member<Rest...>(object.*M);
  }
}

constexpr const auto& names_of(Model) {
  return kModels;
}
constexpr const auto& names_of(Solver) {
  return kSolvers;
}
constexpr const auto& names_of(Rsqrt) {
  return kRsqrts;
}
template <class T>
constexpr bool kIsEnum = std::is_same_v<T, Model> || std::is_same_v<T, Solver> || std::is_same_v<T, Rsqrt>;

// Reads a key into the field by the field's type; an optional field is left
// empty by a JSON null.
template <auto... Path> void read_field(const Reader& r, const Json& j, Scene& s, const std::string& f) {
  auto& v = member<Path...>(s);
  using T = std::remove_cvref_t<decltype(v)>;
  if constexpr (std::is_same_v<T, int>) {
    v = r.read_int(j, f);
  } else if constexpr (std::is_same_v<T, float>) {
    v = r.read_float(j, f);
  } else if constexpr (std::is_same_v<T, std::optional<float>>) {
    if (!j.is_null()) {
      v = r.read_float(j, f);
    }
  } else if constexpr (std::is_same_v<T, bool>) {
    v = r.read_bool(j, f);
  } else if constexpr (std::is_same_v<T, std::string>) {
    v = r.read_string(j, f);
  } else if constexpr (std::is_same_v<T, std::array<float, 3>>) {
    v = r.read_vec3(j, f);
  } else {
    static_assert(kIsEnum<T>);
    v = r.read_enum(j, f, names_of(T{}));
  }
}

template <auto... Path> Json write_field(const Scene& s) {
  const auto& v = member<Path...>(s);
  using T = std::remove_cvref_t<decltype(v)>;
  if constexpr (std::is_same_v<T, float>) {
    return float_json(v);
  } else if constexpr (std::is_same_v<T, std::optional<float>>) {
    return v ? float_json(*v) : Json(nullptr);
  } else if constexpr (std::is_same_v<T, std::array<float, 3>>) {
    return vec3_json(v);
  } else if constexpr (kIsEnum<T>) {
    return name_or_number(names_of(T{}), v);
  } else {
    return v;
  }
}

// ---------------------------------------------------------------- common rules

// An enum set in code to a value outside the enum.
template <auto M> void check_named(const Scene& s, const Checker& c, const std::string& f) {
  const auto v = s.*M;
  if (!find_name(names_of(v), v)) {
    c.fail(f, "has an " + name_or_number(names_of(v), v));
  }
}

template <auto... Path> void check_finite(const Scene& s, const Checker& c, const std::string& f) {
  const auto& v = member<Path...>(s);
  if constexpr (std::is_same_v<std::remove_cvref_t<decltype(v)>, float>) {
    c.finite(v, f);
  } else {
    c.finite3(v, f);
  }
}

template <auto... Path> void check_positive(const Scene& s, const Checker& c, const std::string& f) {
  c.positive(member<Path...>(s), f);
}

void check_at_least(int v, int lo, const Checker& c, const std::string& f) {
  if (v < lo) {
    c.fail(f, "must be an integer >= " + std::to_string(lo) + ", got " + std::to_string(v));
  }
}

void check_at_most(int v, int hi, const Checker& c, const std::string& f, const std::string& why) {
  if (v > hi) {
    c.fail(f, "must be at most " + std::to_string(hi) + " (" + why + "), got " + std::to_string(v));
  }
}

// The damping fractions: [0, 1), as a velocity cannot lose all of itself.
void check_fraction(float v, const Checker& c, const std::string& f) {
  if (!(std::isfinite(v) && v >= 0.0f && v < 1.0f)) {
    c.fail(f, "must be a finite number in [0, 1), got " + format_float(v));
  }
}

// ---------------------------------------------------------------- object values

// Reads an object's keys (each optional) into the collider `read` has just made.
void read_object(const Reader& r, const Json& j, Scene& s, std::span<const Key> fields, const std::string& where) {
  r.check_keys(j, names(fields), where);
  for (const Key& key : fields) {
    const std::string name(key.name);
    if (j.contains(name)) {
      key.read(r, j[name], s, where + "." + name);
    }
  }
}

Json write_object(const Scene& s, std::span<const Key> fields) {
  Json object = Json::object();
  for (const Key& key : fields) {
    object[std::string(key.name)] = key.write(s);
  }
  return object;
}

void check_object(const Scene& s, const Checker& c, std::span<const Key> fields, const std::string& where) {
  for (const Key& key : fields) {
    key.check(s, c, where + "." + std::string(key.name));
  }
}

// ---------------------------------------------------------------- the keys

constexpr std::string_view kBoth = "both";
constexpr std::string_view kTextbookIgnored = "textbook (reference: ignored)";

constexpr std::array<Key, 2> kSphereKeys{{
    {.name = "center",
     .type = "array of 3 numbers",
     .range = "each finite",
     .models = "both (reference: only `[0, 0, 0]`)",
     .meaning = "the sphere's centre",
     .read = read_field<&Scene::sphere, &SphereCollider::center>,
     .write = write_field<&Scene::sphere, &SphereCollider::center>,
     .check = check_finite<&Scene::sphere, &SphereCollider::center>},
    {.name = "radius",
     .type = "number",
     .range = "finite, > 0",
     .models = "both (reference: only 1)",
     .meaning = "the sphere's radius",
     .read = read_field<&Scene::sphere, &SphereCollider::radius>,
     .write = write_field<&Scene::sphere, &SphereCollider::radius>,
     .check = check_positive<&Scene::sphere, &SphereCollider::radius>},
}};

constexpr std::array<Key, 2> kPlaneKeys{{
    {.name = "normal",
     .type = "array of 3 numbers",
     .range = "each finite, not all 0",
     .models = "textbook",
     .meaning = "the plane's normal, normalised on load (a normal set in code must be unit length)",
     .read = read_field<&Scene::plane, &PlaneCollider::normal>,
     .write = write_field<&Scene::plane, &PlaneCollider::normal>,
     .check =
         [](const Scene& s, const Checker& c, const std::string& f) {
           const auto& normal = s.plane->normal;
           c.finite3(normal, f);
           const double x = normal[0], y = normal[1], z = normal[2];
           const double length = std::sqrt(x * x + y * y + z * z);
           if (length == 0.0) {
             c.fail(f, "must be non-zero, got " + format_vec3(normal));
           }
           if (std::fabs(length - 1.0) > 1e-5) {
             c.fail(f, "must be unit length, got " + format_vec3(normal) +
                           " (scene files are normalised on load; normalise a normal set in code)");
           }
         }},
    {.name = "offset",
     .type = "number",
     .range = "finite",
     .models = "textbook",
     .meaning = "points are kept where dot(normal, p) >= offset",
     .read = read_field<&Scene::plane, &PlaneCollider::offset>,
     .write = write_field<&Scene::plane, &PlaneCollider::offset>,
     .check = check_finite<&Scene::plane, &PlaneCollider::offset>},
}};

// A compliance: finite, in [0, kMaxCompliance]; the reference model takes only 0.
template <auto M> void check_compliance(const Scene& s, const Checker& c, const std::string& f) {
  const float v = s.compliance.*M;
  if (!(std::isfinite(v) && v >= 0.0f && v <= kMaxCompliance)) {
    c.fail(f, "must be a finite number in [0, " + format_float(kMaxCompliance) + "] (m/N; 0: rigid), got " +
                  format_float(v));
  }
  if (s.model == Model::Reference && v != 0.0f) {
    c.fail(f, "is not supported by the reference model (the paper's constraints are rigid); use model 'textbook'");
  }
}

constexpr std::array<Key, 3> kComplianceKeys{{
    {.name = "stretch",
     .type = "number",
     .range = "finite, in [0, 1000]",
     .models = "textbook (reference: only 0)",
     .meaning = "the compliance alpha (m/N) of the edges (vertices one apart)",
     .read = read_field<&Scene::compliance, &Compliance::stretch>,
     .write = write_field<&Scene::compliance, &Compliance::stretch>,
     .check = check_compliance<&Compliance::stretch>},
    {.name = "shear",
     .type = "number",
     .range = "finite, in [0, 1000]",
     .models = "textbook (reference: only 0)",
     .meaning = "the compliance of the diagonals",
     .read = read_field<&Scene::compliance, &Compliance::shear>,
     .write = write_field<&Scene::compliance, &Compliance::shear>,
     .check = check_compliance<&Compliance::shear>},
    {.name = "bend",
     .type = "number",
     .range = "finite, in [0, 1000]",
     .models = "textbook (reference: only 0)",
     .meaning = "the compliance of the bending pairs (vertices two apart)",
     .read = read_field<&Scene::compliance, &Compliance::bend>,
     .write = write_field<&Scene::compliance, &Compliance::bend>,
     .check = check_compliance<&Compliance::bend>},
}};

constexpr std::array<Key, 24> kKeys{{
    {.name = "name",
     .type = "string",
     .default_text = "the file name without `.json`",
     .range = "any",
     .models = kBoth,
     .meaning = "the scene's name, used in messages and reports",
     .read = read_field<&Scene::name>,
     .write = write_field<&Scene::name>},
    {.name = "model",
     .type = R"(`"reference"` or `"textbook"`)",
     .models = kBoth,
     .meaning = "`reference`: the paper's algorithm exactly (gravity `vz -= dt` only outside the unit sphere, no "
                "velocity update from corrections). `textbook`: Mueller et al. PBD with velocities from positions, "
                "substeps, damping",
     .read = read_field<&Scene::model>,
     .write = write_field<&Scene::model>,
     .check = check_named<&Scene::model>},
    {.name = "n",
     .type = "integer",
     .range = ">= 2, and the mesh must fit in memory (below)",
     .models = kBoth,
     .meaning = "vertices per side of the square grid (n x n vertices)",
     .read = read_field<&Scene::n>,
     .write = write_field<&Scene::n>,
     .check =
         [](const Scene& s, const Checker& c, const std::string& f) {
           check_at_least(s.n, 2, c, f);
           check_mesh_size(s.n, c);
         }},
    {.name = "dt",
     .type = "number",
     .range = "finite, > 0",
     .models = kBoth,
     .meaning = "time step per frame in seconds; the textbook model divides it into `substeps` steps",
     .read = read_field<&Scene::dt>,
     .write = write_field<&Scene::dt>,
     .check = check_positive<&Scene::dt>},
    {.name = "iterations",
     .type = "integer",
     .range = "0 to 100000",
     .models = kBoth,
     .meaning = "solver iterations per step",
     .read = read_field<&Scene::iterations>,
     .write = write_field<&Scene::iterations>,
     .check =
         [](const Scene& s, const Checker& c, const std::string& f) {
           check_at_least(s.iterations, 0, c, f);
           check_at_most(s.iterations, kMaxIterations, c, f, "the accelerator plans every iteration of a frame");
         }},
    {.name = "substeps",
     .type = "integer",
     .range = "1 to 100000",
     .models = "both (reference: only 1)",
     .meaning = "steps per frame",
     .read = read_field<&Scene::substeps>,
     .write = write_field<&Scene::substeps>,
     .check =
         [](const Scene& s, const Checker& c, const std::string& f) {
           check_at_least(s.substeps, 1, c, f);
           check_at_most(s.substeps, kMaxSubsteps, c, f, "more steps a frame run for days before the first frame ends");
           if (s.model == Model::Reference && s.substeps != 1) {
             c.fail(f, "must be 1 for the reference model (the paper's algorithm has one step per frame), got " +
                           std::to_string(s.substeps));
           }
         }},
    {.name = "frames",
     .type = "integer",
     .range = ">= 0",
     .models = kBoth,
     .meaning = "frames a run computes unless the command line says otherwise",
     .read = read_field<&Scene::frames>,
     .write = write_field<&Scene::frames>,
     .check = [](const Scene& s, const Checker& c, const std::string& f) { check_at_least(s.frames, 0, c, f); }},
    {.name = "relaxation",
     .type = "number",
     .range = "finite, > 0",
     .models = kBoth,
     .meaning = "the reference's BIAS; the Jacobi relaxation factor; the stiffness scale of Gauss-Seidel (1 = full "
                "projection)",
     .read = read_field<&Scene::relaxation>,
     .write = write_field<&Scene::relaxation>,
     .check = check_positive<&Scene::relaxation>},
    {.name = "rsqrt",
     .type = R"(`"exact"`, `"quake0"`, `"quake1"`, `"quake2"`)",
     .models = kBoth,
     .meaning = "the reciprocal square root: exact `1/sqrt`, or the Quake approximation with 0, 1 or 2 Newton steps "
                "(the reference uses `quake1`)",
     .read = read_field<&Scene::rsqrt>,
     .write = write_field<&Scene::rsqrt>,
     .check = check_named<&Scene::rsqrt>},
    {.name = "solver",
     .type = R"(`"jacobi"`, `"gauss-seidel"`, `"colored-gs"`)",
     .models = kTextbookIgnored,
     .meaning = "the constraint order. `jacobi` reads the step-start state and sums corrections; `gauss-seidel` "
                "projects in place in the fixed order of the six constraint families; `colored-gs` in place in "
                "graph-coloured order",
     .read = read_field<&Scene::solver>,
     .write = write_field<&Scene::solver>,
     .check = check_named<&Scene::solver>},
    {.name = "gravity",
     .type = "array of 3 numbers",
     .range = "each finite",
     .models = kTextbookIgnored,
     .meaning = "the acceleration applied every step (the reference has its own rule)",
     .read = read_field<&Scene::gravity>,
     .write = write_field<&Scene::gravity>,
     .check = check_finite<&Scene::gravity>},
    {.name = "damping",
     .type = "number",
     .range = "finite, in [0, 1)",
     .models = kTextbookIgnored,
     .meaning = "the fraction of velocity removed per step (so its meaning per frame changes with `substeps`; see "
                "`damping_per_frame`)",
     .read = read_field<&Scene::damping>,
     .write = write_field<&Scene::damping>,
     .check = [](const Scene& s, const Checker& c, const std::string& f) { check_fraction(s.damping, c, f); }},
    {.name = "damping_per_frame",
     .type = "number or `null`",
     .range = "finite, in [0, 1); not with a non-zero `damping`",
     .models = "textbook (reference: only 0 or `null`)",
     .meaning =
         "the fraction of velocity removed per frame; each of the frame's steps removes 1 - (1 - d)^(1/substeps), "
         "so `--substeps` keeps the damping",
     .read = read_field<&Scene::damping_per_frame>,
     .write = write_field<&Scene::damping_per_frame>,
     .check =
         [](const Scene& s, const Checker& c, const std::string& f) {
           if (!s.damping_per_frame) {
             return;
           }
           const float d = *s.damping_per_frame;
           check_fraction(d, c, f);
           if (s.damping != 0.0f) {
             c.fail("fields 'damping' (per step) and 'damping_per_frame' both given: give one");
           }
           if (s.model == Model::Reference && d != 0.0f) {
             c.fail(f, "is not supported by the reference model (the paper damps nothing); use model 'textbook'");
           }
         }},
    {.name = "zero_length_guard",
     .type = "boolean",
     .models = kBoth,
     .meaning = "a coincident pair of vertices gets no correction instead of NaN (with an exact 1/sqrt, d = 0 gives 0 "
                "* inf). Reference model: a pair at distance 0 whose 1/sqrt is infinite gets none; the paper's Quake "
                "rsqrt is finite at 0, so `paper` is the same bit for bit",
     .read = read_field<&Scene::zero_length_guard>,
     .write = write_field<&Scene::zero_length_guard>},
    {.name = "compliance",
     .type = R"(`{"stretch": a, "shear": b, "bend": c}` or `null`)",
     .default_text = "each `0` (rigid)",
     .range = "as its keys below",
     .models = "textbook (reference: only zeros)",
     .meaning = "XPBD: each family's compliance (inverse stiffness, m/N); a step of length h uses alpha / h^2, and "
                "a non-zero one makes the stiffness independent of the iteration count. A key missing inside the "
                "object is 0; `null`, absent or all 0: rigid constraints, PBD exactly",
     .read =
         [](const Reader& r, const Json& j, Scene& s, const std::string& f) {
           if (j.is_null()) {
             return;
           }
           if (!j.is_object()) {
             r.fail("field '" + f + "' must be an object {\"stretch\": a, \"shear\": b, \"bend\": c} or null, got " +
                    describe(j));
           }
           read_object(r, j, s, kComplianceKeys, f);
         },
     .write = [](const Scene& s) { return write_object(s, kComplianceKeys); },
     .check_last =
         [](const Scene& s, const Checker& c, const std::string& f) {
           check_object(s, c, kComplianceKeys, f);
           // alpha / h^2 is what the kernels and the accelerator's registers hold, in float.
           const double h = static_cast<double>(s.dt) / static_cast<double>(std::max(s.substeps, 1));
           for (const float alpha : {s.compliance.stretch, s.compliance.shear, s.compliance.bend}) {
             if (alpha > 0.0f && !(static_cast<double>(alpha) / (h * h) <= std::numeric_limits<float>::max())) {
               c.fail(f, "over the step h = dt / substeps = " + format_float(static_cast<float>(h)) +
                             " gives alpha / h^2 beyond float range: use a smaller compliance or a longer step");
             }
           }
         },
     .fields = kComplianceKeys},
    {.name = "size",
     .type = "number",
     .range = "finite, > 0",
     .models = kBoth,
     .meaning = "the initial grid is a `size` x `size` square centred on (0, 0)",
     .read = read_field<&Scene::size>,
     .write = write_field<&Scene::size>,
     .check = check_positive<&Scene::size>},
    {.name = "height",
     .type = "number",
     .range = "finite",
     .models = kBoth,
     .meaning = "the initial grid's z",
     .read = read_field<&Scene::height>,
     .write = write_field<&Scene::height>,
     .check = check_finite<&Scene::height>},
    {.name = "pinned",
     .type = "array of `[row, column]` integer pairs",
     .range = "each index in -n .. n-1",
     .models = "textbook (reference: only `[]`)",
     .meaning = "vertices that never move; a negative index counts from the end (-1 is n-1); a vertex named twice is "
                "pinned once",
     .read =
         [](const Reader& r, const Json& pins, Scene& s, const std::string& f) {
           if (!pins.is_array()) {
             r.fail("field '" + f + "' must be an array of [row, column] pairs, got " + describe(pins));
           }
           for (std::size_t k = 0; k < pins.size(); ++k) {
             const std::string field = f + "[" + std::to_string(k) + "]";
             const Json& pin = pins[k];
             if (!pin.is_array() || pin.size() != 2) {
               r.fail("field '" + field + "' must be a [row, column] pair of integers, got " + describe(pin));
             }
             s.pinned.push_back({r.read_int(pin[0], field + "[0]"), r.read_int(pin[1], field + "[1]")});
           }
         },
     .write =
         [](const Scene& s) {
           Json pinned = Json::array();
           for (const auto& pin : s.pinned) {
             pinned.push_back(Json::array({pin[0], pin[1]}));
           }
           return pinned;
         },
     .check =
         [](const Scene& s, const Checker& c, const std::string& f) {
           if (s.model == Model::Reference && !s.pinned.empty()) {
             c.fail(f, "is not supported by the reference model (the paper pins nothing); use model 'textbook'");
           }
         },
     .check_last =
         [](const Scene& s, const Checker& c, const std::string&) {
           for (std::size_t k = 0; k < s.pinned.size(); ++k) {
             if (!pin_inside(s.pinned[k], s.n)) {
               c.fail(pin_outside_message(s, k));
             }
           }
         }},
    {.name = "sphere",
     .type = R"(`{"center": [x, y, z], "radius": r}` or `null`)",
     .range = "as its keys below",
     .models = "both (reference: only the unit sphere at the origin, the paper's collider)",
     .meaning = "a sphere collider; a key missing inside the object has the default below. `null` or absent: no sphere",
     .read =
         [](const Reader& r, const Json& j, Scene& s, const std::string& f) {
           if (j.is_null()) {
             return;
           }
           if (!j.is_object()) {
             r.fail("field '" + f + "' must be an object {\"center\": [x, y, z], \"radius\": r} or null, got " +
                    describe(j));
           }
           s.sphere.emplace();
           read_object(r, j, s, kSphereKeys, f);
         },
     .write = [](const Scene& s) { return s.sphere ? write_object(s, kSphereKeys) : Json(nullptr); },
     .check =
         [](const Scene& s, const Checker& c, const std::string& f) {
           if (s.model == Model::Reference && s.sphere &&
               (s.sphere->radius != 1.0f || s.sphere->center != std::array<float, 3>{0.0f, 0.0f, 0.0f})) {
             c.fail(f, "must be the unit sphere at the origin for the reference model (the paper's collider); use "
                       "model 'textbook' for another sphere");
           }
         },
     .check_last =
         [](const Scene& s, const Checker& c, const std::string& f) {
           if (s.sphere) {
             check_object(s, c, kSphereKeys, f);
           }
         },
     .fields = kSphereKeys},
    {.name = "plane",
     .type = R"(`{"normal": [x, y, z], "offset": o}` or `null`)",
     .range = "as its keys below",
     .models = "textbook (reference: only `null`)",
     .meaning = "a plane collider; a key missing inside the object has the default below. `null` or absent: no plane",
     .read =
         [](const Reader& r, const Json& j, Scene& s, const std::string& f) {
           if (j.is_null()) {
             return;
           }
           if (!j.is_object()) {
             r.fail("field '" + f + "' must be an object {\"normal\": [x, y, z], \"offset\": o} or null, got " +
                    describe(j));
           }
           s.plane.emplace();
           read_object(r, j, s, kPlaneKeys, f);
           normalise(s.plane->normal);
         },
     .write = [](const Scene& s) { return s.plane ? write_object(s, kPlaneKeys) : Json(nullptr); },
     .check =
         [](const Scene& s, const Checker& c, const std::string& f) {
           if (s.model == Model::Reference && s.plane) {
             c.fail(f, "is not supported by the reference model (the paper has only the sphere); use model "
                       "'textbook'");
           }
         },
     .check_last =
         [](const Scene& s, const Checker& c, const std::string& f) {
           if (s.plane) {
             check_object(s, c, kPlaneKeys, f);
           }
         },
     .fields = kPlaneKeys},
    {.name = "cull_collision",
     .type = "boolean",
     .models = kBoth,
     .meaning = "an iteration whose cloth lies wholly outside every collider skips its collision stage (an exact "
                "test: the result is bit-identical); the SoC model then runs a test loop before the paper design's "
                "collision loop and skips the loop (see `docs/skipping.md`)",
     .read = read_field<&Scene::cull_collision>,
     .write = write_field<&Scene::cull_collision>},
    {.name = "tolerance",
     .type = "number",
     .range = "finite, >= 0",
     .models = kBoth,
     .meaning = "an early exit: the solve of a step ends after the first iteration whose largest position change is "
                "below it (0: off, as in `paper`)",
     .read = read_field<&Scene::tolerance>,
     .write = write_field<&Scene::tolerance>,
     .check =
         [](const Scene& s, const Checker& c, const std::string& f) {
           if (!(std::isfinite(s.tolerance) && s.tolerance >= 0.0f)) {
             c.fail(f, "must be a finite number >= 0 (0: no early exit), got " + format_float(s.tolerance));
           }
         }},
    {.name = "sleep_speed",
     .type = "number",
     .range = "finite, >= 0, at most the scene's limit",
     .models = kBoth,
     .meaning = "sleeping: a free vertex that moved less than `sleep_speed` x h (h: the step) in each of its last "
                "`sleep_steps` steps skips the next step's integration; it wakes when the solve moves it that far "
                "(0: off, as in `paper`). Above (K-1) g h (1-d) / (2 + (K-1) d) (g: gravity's largest component, d: "
                "the damping per step; the reference: g = 1, h = dt, d = 0) a vertex released from rest could fall "
                "asleep in mid-air: refused, with the limit in the message. On the SoC the design is built with its "
                "sleeping hardware (not `streaming`); see `docs/skipping.md`",
     .read = read_field<&Scene::sleep_speed>,
     .write = write_field<&Scene::sleep_speed>,
     .check =
         [](const Scene& s, const Checker& c, const std::string& f) {
           if (!(std::isfinite(s.sleep_speed) && s.sleep_speed >= 0.0f)) {
             c.fail(f, "must be a finite number >= 0 (0: no vertex sleeps), got " + format_float(s.sleep_speed));
           }
           // The limit is only meaningful for a valid sleep_steps, whose own check comes next.
           if (s.sleeps() && s.sleep_steps >= 1 && s.sleep_steps <= kMaxSleepSteps) {
             const float limit = sleep_speed_limit(s);
             if (s.sleep_speed > limit) {
               c.fail(f, "must be at most " + format_float(limit) + " with sleep_steps " +
                             std::to_string(s.sleep_steps) + " and this gravity, step and damping, got " +
                             format_float(s.sleep_speed) +
                             ": a vertex released from rest would stay that slow for sleep_steps steps and fall "
                             "asleep in mid-air");
             }
           }
         }},
    {.name = "sleep_steps",
     .type = "integer",
     .range = "1 .. 255",
     .models = kBoth,
     .meaning = "K above: the steps a vertex must stay slow before it sleeps (the hardware keeps an 8-bit count a "
                "vertex)",
     .read = read_field<&Scene::sleep_steps>,
     .write = write_field<&Scene::sleep_steps>,
     .check =
         [](const Scene& s, const Checker& c, const std::string& f) {
           if (s.sleep_steps < 1 || s.sleep_steps > kMaxSleepSteps) {
             c.fail(f, "must be an integer in [1, " + std::to_string(kMaxSleepSteps) + "], got " +
                           std::to_string(s.sleep_steps));
           }
         }},
}};

// Parsing and validation do not go in the table's order but in the orders they
// had before the table existed, which decide the message of a scene with
// several faults: `height` is read after the sleeping keys, the enums are
// checked first, and what the reference model refuses of the colliders right
// after `substeps`. Going in the table's order would change only such messages.
// clang-format off
constexpr std::array<std::string_view, kKeys.size()> kReadOrder{
    "name", "model", "n", "dt", "iterations", "substeps", "frames", "relaxation", "rsqrt", "solver", "gravity",
    "damping", "damping_per_frame", "zero_length_guard", "size", "cull_collision", "tolerance", "sleep_speed",
    "sleep_steps", "height", "pinned", "sphere", "plane", "compliance"};
constexpr std::array<std::string_view, kKeys.size()> kCheckOrder{
    "name", "model", "rsqrt", "solver", "n", "dt", "iterations", "substeps", "sphere", "pinned", "plane", "frames",
    "relaxation", "gravity", "damping", "damping_per_frame", "zero_length_guard", "size", "height", "cull_collision",
    "tolerance", "sleep_speed", "sleep_steps", "compliance"};
// clang-format on

// Each order names every key once.
constexpr bool is_order_of_keys(const std::array<std::string_view, kKeys.size()>& order) {
  for (const Key& key : kKeys) {
    if (std::count(order.begin(), order.end(), key.name) != 1) {
      return false;
    }
  }
  return true;
}
static_assert(is_order_of_keys(kReadOrder), "kReadOrder must name every key once");
static_assert(is_order_of_keys(kCheckOrder), "kCheckOrder must name every key once");

std::vector<const Key*> in_order(const std::array<std::string_view, kKeys.size()>& order) {
  std::vector<const Key*> keys;
  for (const std::string_view name : order) {
    keys.push_back(&*std::find_if(kKeys.begin(), kKeys.end(), [&](const Key& key) { return key.name == name; }));
  }
  return keys;
}

// ---------------------------------------------------------------- the README table

// A default as documentation writes it: "`[0, 0, -1]`", "`0.025`", "none".
std::string doc_value(const Json& j) {
  if (j.is_array()) {
    std::string text = "[";
    for (std::size_t k = 0; k < j.size(); ++k) {
      text += (k ? ", " : "") + doc_value(j[k]);
    }
    return text + "]";
  }
  if (j.is_number_float()) { // written by float_json: the shortest double is the shortest float
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof buf, j.get<double>());
    return std::string(buf, res.ptr);
  }
  return dump(j);
}

std::string default_cell(const Key& key, const Scene& defaults) {
  if (!key.default_text.empty()) {
    return std::string(key.default_text);
  }
  const Json value = key.write(defaults);
  return value.is_null() ? "none" : "`" + doc_value(value) + "`";
}

// A table cell: a '|' would end the cell early.
std::string cell(std::string_view text) {
  std::string out;
  for (const char ch : text) {
    if (ch == '|') {
      out += '\\';
    }
    out += ch;
  }
  return out;
}

std::string markdown_row(const std::string& name, const Key& key, const Scene& defaults) {
  return "| `" + name + "` | " + cell(key.type) + " | " + cell(default_cell(key, defaults)) + " | " + cell(key.range) +
         " | " + cell(key.models) + " | " + cell(key.meaning) + " |\n";
}

} // namespace

bool pin_inside(const std::array<int, 2>& pin, int n) {
  return pin[0] >= -n && pin[0] < n && pin[1] >= -n && pin[1] < n;
}

std::string pin_outside_message(const Scene& s, std::size_t k) {
  const auto& pin = s.pinned[k];
  return "field 'pinned[" + std::to_string(k) + "]' = [" + std::to_string(pin[0]) + ", " + std::to_string(pin[1]) +
         "] is outside the " + std::to_string(s.n) + "x" + std::to_string(s.n) + " grid (rows and columns run 0.." +
         std::to_string(s.n - 1) + ", or -" + std::to_string(s.n) + "..-1 counting from the end)";
}

std::span<const Key> keys() {
  return kKeys;
}

std::span<const Key* const> read_order() {
  static const std::vector<const Key*> order = in_order(kReadOrder);
  return order;
}

std::span<const Key* const> check_order() {
  static const std::vector<const Key*> order = in_order(kCheckOrder);
  return order;
}

std::vector<std::string_view> names(std::span<const Key> table) {
  std::vector<std::string_view> out;
  for (const Key& key : table) {
    out.push_back(key.name);
  }
  return out;
}

} // namespace scene_keys

std::string scene_keys_markdown() {
  using scene_keys::Key;
  const Scene defaults;
  Scene collider_defaults; // an object's keys default to the collider's own defaults
  collider_defaults.sphere.emplace();
  collider_defaults.plane.emplace();
  std::string table = "| key | type | default | valid range | models | meaning |\n"
                      "| --- | --- | --- | --- | --- | --- |\n";
  for (const Key& key : scene_keys::keys()) {
    table += scene_keys::markdown_row(std::string(key.name), key, defaults);
    for (const Key& field : key.fields) {
      table +=
          scene_keys::markdown_row(std::string(key.name) + "." + std::string(field.name), field, collider_defaults);
    }
  }
  return table;
}

} // namespace clothsoc::kernel
