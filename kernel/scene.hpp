// A scene: the cloth, its solver settings and its colliders. Scenes are JSON
// files (scenes/*.json) with command-line overrides; load_scene() validates
// every field and names the one that is wrong.
#pragma once

#include "kernel/rsqrt.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace clothsoc::kernel {

// How a scene's frame is computed.
enum class Model {
  Reference, // the paper's algorithm, bit for bit (reference-algorithm.md)
  Textbook,  // Mueller et al. 2007 PBD: v from positions, substeps, damping
};

// Constraint projection order of the textbook model.
enum class Solver {
  Jacobi,             // every constraint reads the step-start state; corrections summed, scaled by relaxation
  GaussSeidel,        // in place, in the fixed order of the six constraint families
  ColoredGaussSeidel, // in place, in graph-coloured order (constraints of one colour share no vertex)
};

struct SphereCollider {
  std::array<float, 3> center{0.0f, 0.0f, 0.0f};
  float radius = 1.0f;
};

// Points must satisfy dot(normal, p) >= offset; normal is unit length.
struct PlaneCollider {
  std::array<float, 3> normal{0.0f, 0.0f, 1.0f};
  float offset = 0.0f;
};

// XPBD compliance (Macklin et al. 2016), the inverse stiffness in m/N of each
// constraint family: stretch (the edges, one vertex apart), shear (the
// diagonals), bend (two apart). Each step uses alpha~ = alpha / h^2; 0 is a
// rigid constraint, today's PBD projection exactly (the kernels take that path
// unchanged). Textbook model only.
struct Compliance {
  float stretch = 0.0f;
  float shear = 0.0f;
  float bend = 0.0f;
  bool any() const { return stretch != 0.0f || shear != 0.0f || bend != 0.0f; }
};

struct Scene {
  std::string name;
  Model model = Model::Reference;
  int n = 32;               // vertices per side, >= 2
  float dt = 0.025f;        // time step per frame (split into substeps in the textbook model)
  int iterations = 96;      // solver iterations per step, >= 0
  int substeps = 1;         // steps per frame, >= 1 (the reference model has exactly 1)
  int frames = 100;         // default frame count of a run, >= 0
  float relaxation = 0.17f; // the reference's BIAS; the Jacobi relaxation factor; stiffness scale for GS
  Rsqrt rsqrt = Rsqrt::Quake1;
  Solver solver = Solver::Jacobi;                  // textbook model only
  std::array<float, 3> gravity{0.0f, 0.0f, -1.0f}; // textbook model (the reference has its own rule)
  float damping = 0.0f;                            // textbook: fraction of velocity removed per step, in [0, 1)
  // Textbook: the fraction removed per frame instead (the kernels take
  // step_damping()), so a scene means the same damping at any substep count
  // (--substeps); not with a non-zero `damping`.
  std::optional<float> damping_per_frame;
  bool zero_length_guard = true; // a coincident pair gets no correction instead of NaN
  Compliance compliance;         // textbook model; all 0 in the reference model
  // Initial grid: a size x size square at height z, centred on (0, 0), as in the reference.
  float size = 4.0f;
  float height = 2.0f;
  std::vector<std::array<int, 2>> pinned; // (row, column) of vertices that never move
  std::optional<SphereCollider> sphere;
  std::optional<PlaneCollider> plane;
  // Skipping work the scene does not need (both leave the result bit-identical
  // where the skipped work had no effect; both off in `paper`, which times the
  // published design):
  // - cull_collision: an iteration whose positions all lie outside every
  //   collider skips its collision stage (kernel/skip.hpp says how that is decided);
  // - tolerance > 0: the solve of a step ends after the first iteration whose
  //   largest position change is below it (an early exit; changes the result
  //   by at most about that much per remaining iteration).
  bool cull_collision = false;
  float tolerance = 0.0f;
  // Sleeping (also off in `paper`; unlike the two above it changes the result,
  // by at most what the skipped integration would have moved a resting vertex:
  // docs/skipping.md has the bound and the measured error): a free vertex that
  // moved less than sleep_speed * h (h: the step) in each of its last
  // sleep_steps steps skips the next step's integration (no gravity, no
  // velocity: its predicted position is where it is); projections and
  // collisions still move it, and a step that moves it that far wakes it.
  float sleep_speed = 0.0f; // 0: no vertex sleeps
  int sleep_steps = 10;     // in [1, kMaxSleepSteps]
  bool sleeps() const { return sleep_speed > 0.0f; }
};

// The longest sleep_steps: the hardware keeps each vertex's count of slow steps in 8 bits.
inline constexpr int kMaxSleepSteps = 255;
// The most solver iterations a step and steps a frame: the accelerator model
// plans every iteration of a frame as its own step, so a larger count costs
// memory and days before it computes anything.
inline constexpr int kMaxIterations = 100000;
inline constexpr int kMaxSubsteps = 100000;
// The largest compliance a scene takes, in m/N: far softer than any cloth (a
// pair of unit-mass vertices at 60 steps a second gets alpha~ = 3.6e6 from it,
// a correction of about 6e-7 of a rigid one's), so a larger one is a mistake.
inline constexpr float kMaxCompliance = 1e3f;

// A scene file or an override that is wrong: the message names the field.
class SceneError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// The limits of a scene's text, refused before it is parsed: a scene file (or
// text) larger than kMaxSceneBytes, and arrays or objects nested deeper than
// kMaxSceneDepth (a scene needs 3 levels).
inline constexpr std::size_t kMaxSceneBytes = std::size_t{1} << 20; // 1 MiB
inline constexpr int kMaxSceneDepth = 64;

// Loads a scene by name (a file scenes/NAME.json under scenes_dir) or by path (a
// name containing '/' or ending in .json). Only a regular file is read (a FIFO,
// a device such as /dev/zero or a socket is refused without opening it for
// reading), and only up to kMaxSceneBytes. Throws SceneError.
Scene load_scene(const std::string& name_or_path, const std::string& scenes_dir);
// The scenes in a scenes folder (its *.json files without the extension),
// sorted; ec says why the folder could not be read (names so far returned).
std::vector<std::string> scene_names(const std::string& scenes_dir, std::error_code& ec);

// Parses and validates a scene from JSON text; `origin` names it in messages.
Scene parse_scene(const std::string& json_text, const std::string& origin);

// Validates a scene built or overridden in code (the same checks as parsing),
// including that the mesh fits in memory. Throws SceneError.
void validate_scene(const Scene& s);
// The same, with messages prefixed by `origin` (e.g. "scenes/paper.json + --mesh").
void validate_scene(const Scene& s, const std::string& origin);

// The linear indices r*n + c of the pinned vertices, in file order without
// duplicates. A negative row or column counts from the end (-1 is n-1), so pins
// given as corners follow a changed n. Throws SceneError for a pin outside the grid.
std::vector<int> pinned_indices(const Scene& s);

// The fraction of velocity the textbook loop removes per step: `damping`, or
// 1 - (1 - damping_per_frame)^(1 / substeps) (computed in double).
double step_damping(const Scene& s);

// The largest sleep_speed the scene allows: above it a vertex released from
// rest under gravity could stay slow for sleep_steps steps and fall asleep in
// mid-air (float max without gravity: nothing accelerates a vertex at rest).
float sleep_speed_limit(const Scene& s);

// The scene's JSON form (round-trips through parse_scene).
std::string scene_to_json(const Scene& s);

// The table of scene keys in markdown (key, type, default, valid range, models
// that accept it, meaning), as scenes/README.md holds it between its
// scene-keys markers; rendered from the same table parsing uses.
std::string scene_keys_markdown();

std::string to_string(Model m);
std::string to_string(Solver s);
std::string to_string(Rsqrt r);

} // namespace clothsoc::kernel
