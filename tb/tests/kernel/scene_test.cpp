// The scene file format: every scene in scenes/ loads, paper.json holds the
// reference constants, every bad field is refused with a message naming it, and
// scene_to_json round-trips.
#include "kernel/scene.hpp"

#include "tb/testing/docs.hpp"
#include "tb/testing/helpers.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#ifndef CLOTHSOC_SCENES_DIR
#error "CLOTHSOC_SCENES_DIR must name the scenes folder"
#endif

namespace {

using namespace clothsoc::kernel;

const std::string kScenesDir = CLOTHSOC_SCENES_DIR;

// The message of the SceneError `f` throws, or a marker when it throws none.
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const SceneError& e) {
    return e.what();
  }
  return "<no SceneError thrown>";
}

std::string parse_error(const std::string& json) {
  return error_of([&] { parse_scene(json, "scenes/x.json"); });
}

std::string validate_error(const Scene& s) {
  return error_of([&] { validate_scene(s); });
}

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "message \"" << text << "\" does not contain \"" << part << "\"";
}

std::vector<std::filesystem::path> scene_files() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(kScenesDir)) {
    if (entry.path().extension() == ".json") {
      files.push_back(entry.path());
    }
  }
  return files;
}

using clothsoc::testing::same_bits;

// Every field equal, floats bit for bit.
void expect_same_scene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.n, b.n);
  EXPECT_TRUE(same_bits(a.dt, b.dt)) << a.dt << " vs " << b.dt;
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.substeps, b.substeps);
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_TRUE(same_bits(a.relaxation, b.relaxation));
  EXPECT_EQ(a.rsqrt, b.rsqrt);
  EXPECT_EQ(a.solver, b.solver);
  EXPECT_TRUE(same_bits(a.gravity, b.gravity));
  EXPECT_TRUE(same_bits(a.damping, b.damping));
  ASSERT_EQ(a.damping_per_frame.has_value(), b.damping_per_frame.has_value());
  if (a.damping_per_frame) {
    EXPECT_TRUE(same_bits(*a.damping_per_frame, *b.damping_per_frame));
  }
  EXPECT_EQ(a.cull_collision, b.cull_collision);
  EXPECT_TRUE(same_bits(a.tolerance, b.tolerance));
  EXPECT_TRUE(same_bits(a.sleep_speed, b.sleep_speed));
  EXPECT_EQ(a.sleep_steps, b.sleep_steps);
  EXPECT_EQ(a.zero_length_guard, b.zero_length_guard);
  EXPECT_TRUE(same_bits(a.size, b.size));
  EXPECT_TRUE(same_bits(a.height, b.height));
  EXPECT_EQ(a.pinned, b.pinned);
  ASSERT_EQ(a.sphere.has_value(), b.sphere.has_value());
  if (a.sphere) {
    EXPECT_TRUE(same_bits(a.sphere->center, b.sphere->center));
    EXPECT_TRUE(same_bits(a.sphere->radius, b.sphere->radius));
  }
  EXPECT_TRUE(same_bits(a.compliance.stretch, b.compliance.stretch));
  EXPECT_TRUE(same_bits(a.compliance.shear, b.compliance.shear));
  EXPECT_TRUE(same_bits(a.compliance.bend, b.compliance.bend));
  ASSERT_EQ(a.plane.has_value(), b.plane.has_value());
  if (a.plane) {
    EXPECT_TRUE(same_bits(a.plane->normal, b.plane->normal));
    EXPECT_TRUE(same_bits(a.plane->offset, b.plane->offset));
  }
}

// ---------------------------------------------------------------- the scene files

TEST(KernelScene, EverySceneFileLoadsAndValidates) {
  const auto files = scene_files();
  ASSERT_GE(files.size(), 5u) << "scenes/ should hold paper, drape, hanging, freefall and ground";
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    Scene by_path;
    ASSERT_NO_THROW(by_path = load_scene(file.string(), kScenesDir));
    EXPECT_NO_THROW(validate_scene(by_path));
    EXPECT_EQ(by_path.name, file.stem().string());
    const Scene by_name = load_scene(file.stem().string(), kScenesDir);
    expect_same_scene(by_path, by_name);
  }
}

TEST(KernelScene, PaperHoldsTheReferenceConstants) {
  const Scene s = load_scene("paper", kScenesDir);
  EXPECT_EQ(s.model, Model::Reference);
  EXPECT_EQ(s.n, 32);
  EXPECT_TRUE(same_bits(s.dt, 0.025f));
  EXPECT_TRUE(same_bits(s.dt, 0x1.99999ap-6f));
  EXPECT_TRUE(same_bits(s.relaxation, 0.17f));
  EXPECT_TRUE(same_bits(s.relaxation, 0x1.5c28f6p-3f));
  EXPECT_EQ(s.iterations, 96);
  EXPECT_EQ(s.substeps, 1);
  EXPECT_EQ(s.frames, 400);
  EXPECT_EQ(s.rsqrt, Rsqrt::Quake1);
  EXPECT_EQ(s.size, 4.0f);
  EXPECT_EQ(s.height, 2.0f);
  ASSERT_TRUE(s.sphere.has_value());
  EXPECT_EQ(s.sphere->radius, 1.0f);
  EXPECT_EQ(s.sphere->center, (std::array<float, 3>{0.0f, 0.0f, 0.0f}));
  EXPECT_FALSE(s.plane.has_value());
  EXPECT_TRUE(s.pinned.empty());
}

TEST(KernelScene, TextbookScenesHoldTheirSettings) {
  const Scene drape = load_scene("drape", kScenesDir);
  EXPECT_EQ(drape.model, Model::Textbook);
  EXPECT_EQ(drape.solver, Solver::ColoredGaussSeidel);
  EXPECT_EQ(drape.rsqrt, Rsqrt::Exact);
  EXPECT_EQ(drape.substeps, 8);
  EXPECT_EQ(drape.iterations, 4);
  EXPECT_EQ(drape.frames, 300);
  EXPECT_EQ(drape.dt, 1.0f / 60.0f);
  EXPECT_EQ(drape.damping, 0.01f);
  EXPECT_EQ(drape.gravity, (std::array<float, 3>{0.0f, 0.0f, -9.81f}));
  ASSERT_TRUE(drape.sphere.has_value());
  EXPECT_EQ(drape.sphere->radius, 1.0f);

  const Scene hanging = load_scene("hanging", kScenesDir);
  EXPECT_FALSE(hanging.sphere || hanging.plane);
  EXPECT_EQ(clothsoc::kernel::pinned_indices(hanging), (std::vector<int>{0, 31}));

  const Scene freefall = load_scene("freefall", kScenesDir);
  EXPECT_EQ(freefall.solver, Solver::Jacobi);
  EXPECT_FALSE(freefall.sphere || freefall.plane);

  const Scene ground = load_scene("ground", kScenesDir);
  EXPECT_FALSE(ground.sphere.has_value());
  ASSERT_TRUE(ground.plane.has_value());
  EXPECT_EQ(ground.plane->normal, (std::array<float, 3>{0.0f, 0.0f, 1.0f}));
  EXPECT_EQ(ground.plane->offset, -1.0f);
}

TEST(KernelScene, MissingKeysKeepTheDefaults) {
  const Scene s = parse_scene("{}", "inline");
  expect_same_scene(s, Scene{});
}

// ---------------------------------------------------------------- bad JSON fields

TEST(KernelScene, UnknownKeyIsNamed) {
  const std::string e = parse_error(R"({"iteratons": 4})");
  EXPECT_TRUE(Contains(e, "scenes/x.json: unknown key 'iteratons'"));
  EXPECT_TRUE(Contains(e, "did you mean 'iterations'"));
  EXPECT_TRUE(Contains(parse_error(R"({"sphere": {"radus": 2}})"), "unknown key 'radus' in field 'sphere'"));
  EXPECT_TRUE(
      Contains(parse_error(R"({"plane": {"normal": [0,0,1], "zzz": 1}})"), "unknown key 'zzz' in field 'plane'"));
}

TEST(KernelScene, DuplicateKeyIsRefused) {
  EXPECT_TRUE(Contains(parse_error(R"({"n": 8, "n": 16})"), "duplicate key 'n'"));
  EXPECT_TRUE(
      Contains(parse_error(R"({"sphere": {"radius": 1, "radius": 2}})"), "duplicate key 'radius' in field 'sphere'"));
}

TEST(KernelScene, WrongTypeIsNamed) {
  EXPECT_TRUE(Contains(parse_error(R"({"n": "32"})"), "scenes/x.json: field 'n' must be an integer, got string"));
  EXPECT_TRUE(Contains(parse_error(R"({"n": 32.5})"), "field 'n' must be an integer, got 32.5"));
  EXPECT_TRUE(Contains(parse_error(R"({"n": 1e12})"), "field 'n' must be an integer that fits in 32 bits"));
  EXPECT_TRUE(Contains(parse_error(R"({"dt": true})"), "field 'dt' must be a number, got boolean"));
  EXPECT_TRUE(Contains(parse_error(R"({"dt": 1e300})"), "field 'dt' must be a number within float range"));
  EXPECT_TRUE(Contains(parse_error(R"({"name": 3})"), "field 'name' must be a string"));
  EXPECT_TRUE(Contains(parse_error(R"({"zero_length_guard": 1})"), "field 'zero_length_guard' must be true or false"));
  EXPECT_TRUE(Contains(parse_error(R"({"model": "refrence"})"), "field 'model' must be one of \"reference\""));
  EXPECT_TRUE(Contains(parse_error(R"({"solver": "gs"})"), "field 'solver' must be one of"));
  EXPECT_TRUE(Contains(parse_error(R"({"rsqrt": 1})"), "field 'rsqrt' must be one of"));
  EXPECT_TRUE(Contains(parse_error(R"({"gravity": [0, -9.81]})"), "field 'gravity' must be an array of 3 numbers"));
  EXPECT_TRUE(Contains(parse_error(R"({"gravity": [0, "a", 1]})"), "field 'gravity[1]' must be a number"));
  EXPECT_TRUE(Contains(parse_error(R"({"pinned": [[0, 0], [1]]})"), "field 'pinned[1]' must be a [row, column] pair"));
  EXPECT_TRUE(Contains(parse_error(R"({"pinned": [[0, 0.5]]})"), "field 'pinned[0][1]' must be an integer"));
  EXPECT_TRUE(Contains(parse_error(R"({"sphere": 1})"), "field 'sphere' must be an object"));
  EXPECT_TRUE(Contains(parse_error(R"({"plane": [0, 0, 1]})"), "field 'plane' must be an object"));
  EXPECT_TRUE(Contains(parse_error(R"([1, 2])"), "a scene must be a JSON object"));
  // An integer written as a float is an integer.
  EXPECT_EQ(parse_scene(R"({"n": 16.0})", "inline").n, 16);
}

TEST(KernelScene, OutOfRangeValuesAreNamed) {
  EXPECT_TRUE(Contains(parse_error(R"({"n": 1})"), "scenes/x.json: field 'n' must be an integer >= 2, got 1"));
  EXPECT_TRUE(
      Contains(parse_error(R"({"dt": -0.1})"), "scenes/x.json: field 'dt' must be a finite number > 0, got -0.1"));
  EXPECT_TRUE(Contains(parse_error(R"({"dt": 0})"), "field 'dt' must be a finite number > 0, got 0"));
  EXPECT_TRUE(Contains(parse_error(R"({"iterations": -3})"), "field 'iterations' must be an integer >= 0, got -3"));
  EXPECT_TRUE(
      Contains(parse_error(R"({"model": "textbook", "substeps": 0})"), "field 'substeps' must be an integer >= 1"));
  EXPECT_TRUE(Contains(parse_error(R"({"substeps": 4})"), "field 'substeps' must be 1 for the reference model"));
  EXPECT_TRUE(Contains(parse_error(R"({"frames": -1})"), "field 'frames' must be an integer >= 0"));
  EXPECT_TRUE(Contains(parse_error(R"({"relaxation": 0})"), "field 'relaxation' must be a finite number > 0"));
  EXPECT_TRUE(Contains(parse_error(R"({"damping": 1})"), "field 'damping' must be a finite number in [0, 1), got 1"));
  EXPECT_TRUE(Contains(parse_error(R"({"damping": -0.5})"), "field 'damping'"));
  EXPECT_TRUE(Contains(parse_error(R"({"size": 0})"), "field 'size' must be a finite number > 0"));
  EXPECT_TRUE(Contains(parse_error(R"({"model": "textbook", "sphere": {"radius": 0}})"),
                       "field 'sphere.radius' must be a finite number > 0"));
  EXPECT_TRUE(Contains(parse_error(R"({"model": "textbook", "plane": {"normal": [0, 0, 0]}})"),
                       "field 'plane.normal' must be non-zero"));
}

// XPBD's compliance: each family's key, 0 for a missing one, null for none;
// refused out of range, of the wrong type, for the reference model, or where
// alpha / h^2 leaves float range.
TEST(KernelScene, ComplianceIsReadAndChecked) {
  const Scene s = parse_scene(R"({"model": "textbook", "compliance": {"bend": 0.001, "shear": 1e-6}})", "x");
  EXPECT_EQ(s.compliance.stretch, 0.0f);
  EXPECT_EQ(s.compliance.shear, 1e-6f);
  EXPECT_EQ(s.compliance.bend, 0.001f);
  EXPECT_TRUE(s.compliance.any());
  EXPECT_FALSE(parse_scene(R"({"model": "textbook", "compliance": null})", "x").compliance.any());
  EXPECT_FALSE(parse_scene(R"({"compliance": {"stretch": 0}})", "x").compliance.any()); // 0: the reference's rigid
  EXPECT_TRUE(Contains(parse_error(R"({"model": "textbook", "compliance": {"stretch": -1e-6}})"),
                       "field 'compliance.stretch' must be a finite number in [0, 1000] (m/N; 0: rigid), got -1e-06"));
  EXPECT_TRUE(Contains(parse_error(R"({"model": "textbook", "compliance": {"bend": 1e4}})"),
                       "field 'compliance.bend' must be a finite number in [0, 1000]"));
  EXPECT_TRUE(Contains(parse_error(R"({"model": "textbook", "compliance": {"shear": "soft"}})"),
                       "field 'compliance.shear' must be a number, got string"));
  EXPECT_TRUE(
      Contains(parse_error(R"({"model": "textbook", "compliance": 0.1})"), "field 'compliance' must be an object"));
  EXPECT_TRUE(Contains(parse_error(R"({"model": "textbook", "compliance": {"stretc": 0.1}})"),
                       "unknown key 'stretc' in field 'compliance' (did you mean 'stretch'?)"));
  EXPECT_TRUE(Contains(parse_error(R"({"compliance": {"bend": 0.01}})"),
                       "field 'compliance.bend' is not supported by the reference model"));
  EXPECT_TRUE(Contains(parse_error(R"({"model": "textbook", "dt": 1e-30, "compliance": {"bend": 1000}})"),
                       "field 'compliance' over the step h = dt / substeps = 1e-30 gives alpha / h^2 beyond float"));
  Scene bad;
  bad.model = Model::Textbook;
  bad.compliance.shear = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(Contains(validate_error(bad), "field 'compliance.shear' must be a finite number in [0, 1000]"));
  bad.compliance.shear = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(Contains(validate_error(bad), "field 'compliance.shear' must be a finite number in [0, 1000]"));
}

// The reference model is the paper's algorithm: one unit sphere at the origin,
// no pins, no plane. Asking it for more is refused rather than ignored.
TEST(KernelScene, ReferenceModelRefusesWhatThePaperLacks) {
  EXPECT_TRUE(Contains(parse_error(R"({"sphere": {"radius": 2}})"),
                       "field 'sphere' must be the unit sphere at the origin for the reference model"));
  EXPECT_TRUE(Contains(parse_error(R"({"pinned": [[0, 0]]})"), "field 'pinned' is not supported by the reference"));
  EXPECT_TRUE(Contains(parse_error(R"({"plane": {"normal": [0, 0, 1]}})"), "field 'plane' is not supported"));
}

TEST(KernelScene, PinnedOutsideTheGridIsNamed) {
  const std::string e = parse_error(R"({"model": "textbook", "pinned": [[0, 0], [0, 31], [40, 0]]})");
  EXPECT_TRUE(Contains(e, "scenes/x.json: field 'pinned[2]' = [40, 0] is outside the 32x32 grid"));
  EXPECT_TRUE(Contains(parse_error(R"({"model": "textbook", "pinned": [[0, -33]]})"),
                       "field 'pinned[0]' = [0, -33] is outside"));
  EXPECT_TRUE(Contains(parse_error(R"({"model": "textbook", "n": 8, "pinned": [[8, 0]]})"), "outside the 8x8 grid"));
}

TEST(KernelScene, MalformedJsonGivesTheParseErrorPosition) {
  const std::string e = parse_error("{\n  \"n\": 32,\n  \"dt\": ,\n}");
  EXPECT_TRUE(Contains(e, "scenes/x.json: malformed JSON"));
  EXPECT_TRUE(Contains(e, "line 3, column"));
  EXPECT_FALSE(Contains(e, "[json.exception"));
  EXPECT_TRUE(Contains(parse_error(""), "malformed JSON"));
  EXPECT_TRUE(Contains(parse_error(R"({"dt": NaN})"), "malformed JSON"));
}

TEST(KernelScene, TooLargeMeshIsRefused) {
  const std::string e = parse_error(R"({"n": 200000})");
  EXPECT_TRUE(Contains(e, "scenes/x.json: field 'n' = 200000: the mesh needs 3.8 TB"));
  EXPECT_TRUE(Contains(e, "more than this machine's"));
  Scene s;
  s.n = std::numeric_limits<int>::max(); // n*n overflows 32 and nearly 64 bits
  EXPECT_TRUE(Contains(validate_error(s), "field 'n' = 2147483647"));
  s.n = 46341; // n*n just past INT_MAX: refused for memory or index overflow, whichever the machine hits
  EXPECT_TRUE(Contains(validate_error(s), "field 'n' = 46341"));
}

// ---------------------------------------------------------------- overrides in code

TEST(KernelScene, NonFiniteOverridesInCodeAreNamed) {
  const float values[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity()};
  struct Field {
    const char* name;
    std::function<void(Scene&, float)> set;
  };
  const std::vector<Field> fields{
      {"dt", [](Scene& s, float v) { s.dt = v; }},
      {"relaxation", [](Scene& s, float v) { s.relaxation = v; }},
      {"gravity[0]", [](Scene& s, float v) { s.gravity[0] = v; }},
      {"gravity[1]", [](Scene& s, float v) { s.gravity[1] = v; }},
      {"gravity[2]", [](Scene& s, float v) { s.gravity[2] = v; }},
      {"damping", [](Scene& s, float v) { s.damping = v; }},
      {"size", [](Scene& s, float v) { s.size = v; }},
      {"height", [](Scene& s, float v) { s.height = v; }},
      {"sphere.center[0]", [](Scene& s, float v) { s.sphere->center[0] = v; }},
      {"sphere.center[1]", [](Scene& s, float v) { s.sphere->center[1] = v; }},
      {"sphere.center[2]", [](Scene& s, float v) { s.sphere->center[2] = v; }},
      {"sphere.radius", [](Scene& s, float v) { s.sphere->radius = v; }},
      {"plane.normal[0]", [](Scene& s, float v) { s.plane->normal[0] = v; }},
      {"plane.normal[1]", [](Scene& s, float v) { s.plane->normal[1] = v; }},
      {"plane.normal[2]", [](Scene& s, float v) { s.plane->normal[2] = v; }},
      {"plane.offset", [](Scene& s, float v) { s.plane->offset = v; }},
  };
  for (const Field& field : fields) {
    for (const float v : values) {
      Scene s = load_scene("ground", kScenesDir); // textbook: every collider allowed
      s.sphere = SphereCollider{};
      s.plane = PlaneCollider{};
      ASSERT_NO_THROW(validate_scene(s));
      field.set(s, v);
      const std::string e = validate_error(s);
      EXPECT_TRUE(Contains(e, "scene 'ground': field '" + std::string(field.name) + "'")) << "value " << v;
    }
  }
}

TEST(KernelScene, BadOverridesInCodeAreNamed) {
  Scene s = load_scene("paper", kScenesDir);
  s.n = 1;
  EXPECT_TRUE(Contains(validate_error(s), "scene 'paper': field 'n' must be an integer >= 2, got 1"));
  s = load_scene("paper", kScenesDir);
  s.iterations = -3;
  EXPECT_TRUE(Contains(validate_error(s), "field 'iterations' must be an integer >= 0, got -3"));
  s = load_scene("hanging", kScenesDir);
  s.n = 8;
  EXPECT_NO_THROW(validate_scene(s)); // corners given from the end follow n
  s.pinned.push_back({8, 0});
  EXPECT_TRUE(Contains(validate_error(s), "field 'pinned[2]' = [8, 0] is outside the 8x8 grid"));
  s = load_scene("ground", kScenesDir);
  s.plane->normal = {0.0f, 0.0f, 2.0f};
  EXPECT_TRUE(Contains(validate_error(s), "field 'plane.normal' must be unit length"));
  s.model = static_cast<Model>(7);
  EXPECT_TRUE(Contains(validate_error(s), "field 'model'"));
  // The origin given by the caller leads the message.
  s = load_scene("paper", kScenesDir);
  s.dt = -1.0f;
  EXPECT_TRUE(Contains(error_of([&] { validate_scene(s, "scenes/paper.json + --dt"); }),
                       "scenes/paper.json + --dt: field 'dt' must be a finite number > 0, got -1"));
}

// ---------------------------------------------------------------- loading by name

TEST(KernelScene, UnknownSceneNameListsTheScenes) {
  const std::string e = error_of([] { load_scene("no-such-scene", kScenesDir); });
  EXPECT_TRUE(Contains(e, "unknown scene 'no-such-scene'"));
  EXPECT_TRUE(Contains(e, "available scenes:"));
  for (const char* name : {"drape", "freefall", "ground", "hanging", "paper"}) {
    EXPECT_TRUE(Contains(e, name));
  }
}

TEST(KernelScene, UnreadableFileNamesThePath) {
  const std::string missing = kScenesDir + "/does/not/exist.json";
  const std::string e = error_of([&] { load_scene(missing, kScenesDir); });
  EXPECT_TRUE(Contains(e, "cannot read scene file '" + missing + "'"));
  EXPECT_TRUE(Contains(error_of([] { load_scene(kScenesDir + "/", kScenesDir); }), "is a directory"));
}

TEST(KernelScene, ErrorsInAFileNameTheFile) {
  const auto path = std::filesystem::temp_directory_path() / "clothsoc_kernel_scene_test_bad.json";
  {
    std::ofstream out(path);
    out << R"({"model": "textbook", "iteratons": 4})";
  }
  const std::string e = error_of([&] { load_scene(path.string(), kScenesDir); });
  std::filesystem::remove(path);
  EXPECT_TRUE(Contains(e, path.string() + ": unknown key 'iteratons'"));
}

// ---------------------------------------------------------------- the limits of a scene's text

TEST(KernelScene, DeepNestingIsRefusedBeforeParsing) {
  // 100,000 levels crashed the message builder, which wrote the whole value out.
  for (const std::string& open : {std::string("["), std::string("{\"a\":")}) {
    std::string text = "{\"n\": ";
    for (int k = 0; k < 100000; ++k) {
      text += open;
    }
    const std::string e = error_of([&] { parse_scene(text, "deep"); });
    EXPECT_TRUE(Contains(e, "deep: arrays and objects nested more than 64 levels deep")) << e;
    EXPECT_LT(e.size(), 200u);
  }
  // 64 levels parse (and are refused as the wrong type, quoted in 40 characters).
  std::string text = "{\"n\": ";
  for (int k = 0; k < kMaxSceneDepth - 1; ++k) {
    text += "[";
  }
  for (int k = 0; k < kMaxSceneDepth - 1; ++k) {
    text += "]";
  }
  text += "}";
  const std::string e = error_of([&] { parse_scene(text, "ok"); });
  EXPECT_TRUE(Contains(e, "field 'n' must be an integer, got array [[[[")) << e;
  EXPECT_LT(e.size(), 120u);
  // Brackets inside strings do not count.
  EXPECT_NO_THROW(parse_scene("{\"name\": \"" + std::string(1000, '[') + "\"}", "strings"));
}

TEST(KernelScene, LongValuesAndKeysAreQuotedShort) {
  const std::string long_text(400000, 'x');
  for (const std::string& text :
       {"{\"n\": \"" + long_text + "\"}", "{\"" + long_text + "\": 1}",
        "{\"n\": 1, \"" + long_text + "\": 1, \"" + long_text + "\": 2}", "{\"gravity\": [\"" + long_text + "\"]}"}) {
    const std::string e = error_of([&] { parse_scene(text, "long"); });
    EXPECT_TRUE(Contains(e, "...")) << e.substr(0, 200);
    EXPECT_LT(e.size(), 400u) << e.substr(0, 200);
  }
}

TEST(KernelScene, TextOverTheSizeLimitIsRefused) {
  const std::string text = "{\"name\": \"" + std::string(kMaxSceneBytes, 'x') + "\"}";
  EXPECT_TRUE(Contains(error_of([&] { parse_scene(text, "big"); }), "more than the limit of 1048576 bytes (1 MiB)"));
  const std::string path = clothsoc::testing::temp_path("scene", "big");
  {
    std::ofstream out(path);
    out << text;
  }
  const std::string e = error_of([&] { load_scene(path, kScenesDir); });
  std::filesystem::remove(path);
  EXPECT_TRUE(Contains(e, "cannot read scene file '" + path + "': it is " + std::to_string(text.size()) +
                              " bytes, more than the limit of 1048576 bytes (1 MiB)"))
      << e;
}

TEST(KernelScene, OnlyARegularFileIsRead) {
  // A FIFO would block the open, /dev/zero would be read until memory runs out.
  const std::string fifo = clothsoc::testing::temp_path("scene", "fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string e = error_of([&] { load_scene(fifo, kScenesDir); });
  std::filesystem::remove(fifo);
  EXPECT_TRUE(Contains(e, "cannot read scene file '" + fifo + "': it is not a regular file (a FIFO)")) << e;
  EXPECT_TRUE(Contains(error_of([] { load_scene("/dev/zero", kScenesDir); }),
                       "cannot read scene file '/dev/zero': it is not a regular file (a character device)"));
  EXPECT_TRUE(Contains(error_of([] { load_scene("/dev/null", kScenesDir); }), "not a regular file"));
}

// ---------------------------------------------------------------- round trip

TEST(KernelScene, SceneToJsonRoundTrips) {
  for (const auto& file : scene_files()) {
    SCOPED_TRACE(file.string());
    const Scene s = load_scene(file.string(), kScenesDir);
    expect_same_scene(parse_scene(scene_to_json(s), "round trip"), s);
  }
  Scene odd;
  odd.name = "odd \"quoted\" name";
  odd.model = Model::Textbook;
  odd.n = 7;
  odd.dt = 1.0f / 3.0f;
  odd.iterations = 0;
  odd.substeps = 3;
  odd.frames = 0;
  odd.relaxation = 0x1.fffffep-1f;
  odd.rsqrt = Rsqrt::Quake2;
  odd.solver = Solver::GaussSeidel;
  odd.gravity = {1e-30f, -0.0f, 3.4e38f};
  odd.damping = 0.999f;
  odd.zero_length_guard = false;
  odd.size = 0.1f;
  odd.height = -7.25f;
  odd.pinned = {{0, 0}, {-1, -7}, {6, 3}};
  odd.sphere = SphereCollider{{0.1f, 0.2f, 0.3f}, 1e-3f};
  odd.plane = PlaneCollider{{0.0f, 0.6f, 0.8f}, -2.5f};
  odd.compliance = Compliance{1e-9f, 0x1.fffffep-1f, 1000.0f};
  ASSERT_NO_THROW(validate_scene(odd));
  const Scene back = parse_scene(scene_to_json(odd), "round trip");
  expect_same_scene(back, odd);
  EXPECT_EQ(scene_to_json(back), scene_to_json(odd));
  EXPECT_TRUE(Contains(scene_to_json(load_scene("paper", kScenesDir)), "\"dt\": 0.025"));
}

// damping_per_frame: the per-step damping the kernels apply follows the
// substep count, so a frame loses the same fraction of its velocity at any
// --substeps; with 8 substeps, 1 - 0.99^8 per frame is drape's 0.01 a step.
TEST(KernelScene, DampingPerFrameMeansTheSameAtAnySubstepCount) {
  Scene s = load_scene("drape", kScenesDir);
  EXPECT_EQ(step_damping(s), double{0.01f}); // `damping` is per step, as it is
  const double per_frame = 1.0 - std::pow(1.0 - double{0.01f}, 8);
  s.damping = 0.0f;
  s.damping_per_frame = static_cast<float>(per_frame);
  ASSERT_NO_THROW(validate_scene(s));
  for (int substeps : {1, 8, 64}) {
    s.substeps = substeps;
    const double lost = 1.0 - std::pow(1.0 - step_damping(s), substeps);
    EXPECT_NEAR(lost, per_frame, 1e-7) << substeps;
  }
  s.substeps = 8;
  EXPECT_NEAR(step_damping(s), 0.01, 1e-7);
  const Scene back = parse_scene(scene_to_json(s), "round trip");
  ASSERT_TRUE(back.damping_per_frame.has_value());
  EXPECT_EQ(*back.damping_per_frame, *s.damping_per_frame);
  // Both fields, a value outside [0, 1), or the reference model: named.
  Scene both = s;
  both.damping = 0.01f;
  EXPECT_THROW(validate_scene(both), SceneError);
  Scene bad = s;
  bad.damping_per_frame = 1.0f;
  EXPECT_THROW(validate_scene(bad), SceneError);
  Scene paper = load_scene("paper", kScenesDir);
  paper.damping_per_frame = 0.1f;
  EXPECT_THROW(validate_scene(paper), SceneError);
  EXPECT_TRUE(
      Contains(parse_error(R"({"model": "textbook", "damping": 0.1, "damping_per_frame": 0.1})"), "both given"));
}

TEST(KernelScene, PlaneNormalIsNormalisedOnLoad) {
  const Scene s = parse_scene(R"({"model": "textbook", "plane": {"normal": [0, 3, 4], "offset": 1}})", "inline");
  ASSERT_TRUE(s.plane.has_value());
  EXPECT_FLOAT_EQ(s.plane->normal[0], 0.0f);
  EXPECT_FLOAT_EQ(s.plane->normal[1], 0.6f);
  EXPECT_FLOAT_EQ(s.plane->normal[2], 0.8f);
  EXPECT_EQ(s.plane->offset, 1.0f);
}

// ---------------------------------------------------------------- pinned indices

TEST(KernelScene, NegativePinnedIndicesCountFromTheEnd) {
  Scene s;
  s.n = 32;
  s.pinned = {{0, 0}, {0, -1}, {-1, -1}, {-1, 0}, {2, 3}};
  EXPECT_EQ(clothsoc::kernel::pinned_indices(s), (std::vector<int>{0, 31, 1023, 992, 67}));
  s.n = 8; // the same corners on a smaller mesh
  EXPECT_EQ(clothsoc::kernel::pinned_indices(s), (std::vector<int>{0, 7, 63, 56, 19}));
  s.pinned = {{0, 7}, {0, -1}}; // one vertex given twice
  EXPECT_EQ(clothsoc::kernel::pinned_indices(s), (std::vector<int>{7}));
  s.pinned = {{0, -9}};
  EXPECT_THROW(clothsoc::kernel::pinned_indices(s), SceneError);
}

TEST(KernelScene, EnumNames) {
  EXPECT_EQ(clothsoc::kernel::to_string(Model::Reference), "reference");
  EXPECT_EQ(clothsoc::kernel::to_string(Model::Textbook), "textbook");
  EXPECT_EQ(clothsoc::kernel::to_string(Solver::Jacobi), "jacobi");
  EXPECT_EQ(clothsoc::kernel::to_string(Solver::GaussSeidel), "gauss-seidel");
  EXPECT_EQ(clothsoc::kernel::to_string(Solver::ColoredGaussSeidel), "colored-gs");
  EXPECT_EQ(clothsoc::kernel::to_string(Rsqrt::Exact), "exact");
  EXPECT_EQ(clothsoc::kernel::to_string(Rsqrt::Quake0), "quake0");
  EXPECT_EQ(clothsoc::kernel::to_string(Rsqrt::Quake1), "quake1");
  EXPECT_EQ(clothsoc::kernel::to_string(Rsqrt::Quake2), "quake2");
}

// ---------------------------------------------------------------- the README's key table

// scenes/README.md's key table, between its markers, is the one the code
// renders from its table of keys, so the documentation cannot drift from the
// parser (CLOTHSOC_UPDATE_DOCS=1 rewrites it: tb/testing/docs.hpp).
TEST(KernelScene, ReadmeKeyTableIsTheRenderedTable) {
  const std::string why =
      clothsoc::testing::check_marked_block(kScenesDir + "/README.md", "scene-keys", scene_keys_markdown());
  EXPECT_TRUE(why.empty()) << why;
}

} // namespace
