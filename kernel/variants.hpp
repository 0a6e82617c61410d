// The functional side of the kernel variants behind one interface, so that the
// SoC model and the command line select a kernel by name.
#pragma once

#include "kernel/scene.hpp"
#include "kernel/state.hpp"
#include "kernel/topology.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace clothsoc::kernel {

// What the last frame computed, for the timing model (the hardware does what
// the kernel did): the steps, the solver iterations each ran (an early exit
// stops short of the scene's count) and, per iteration run, whether its
// collision stage ran (a scene without colliders, or a culled iteration, skips it).
struct FrameStats {
  std::vector<int> iterations;        // per step
  std::vector<std::uint8_t> collided; // per iteration run, all steps in order
  // With a sleeping scene (Scene::sleep_speed > 0), otherwise 0 and empty:
  std::uint64_t slept = 0;                    // integrations skipped by sleeping vertices, all steps
  std::vector<std::uint32_t> integrated_rows; // per grid row: its vertices' integrations, all steps
  std::vector<std::uint32_t> step_rows;       // the textbook frame's, per step then per row (steps x n)
  std::uint64_t collisions_skipped() const;
};

class ClothKernel {
public:
  virtual ~ClothKernel() = default;
  virtual const std::string& name() const = 0;
  // Advances the state by one frame of the scene the kernel was made for.
  virtual void frame(State& s) = 0;
  virtual const FrameStats& last_stats() const = 0;
};

struct KernelInfo {
  std::string name;
  std::string summary;
};

// reference: the paper's Jacobi order (bit-exact and vectorised for the
//            reference model; Jacobi with relaxation for textbook scenes);
// jacobi, gauss-seidel, colored-gs: the projection orders of pbd.hpp.
const std::vector<KernelInfo>& kernel_list();

// Makes the named kernel for a scene and its initial state. `threads` applies to
// the kernels that use threads (their results do not depend on it). Throws
// std::invalid_argument for an unknown name, listing the known ones.
std::unique_ptr<ClothKernel> make_kernel(const std::string& name, const Scene& scene, const State& initial,
                                         int threads = 1);
// The same with the rest lengths given instead of derived from an initial state.
std::unique_ptr<ClothKernel> make_kernel(const std::string& name, const Scene& scene, const RestLengths& rest,
                                         int threads = 1);

// Throws std::invalid_argument for a name that is not in kernel_list(), listing them.
void check_kernel_name(const std::string& name);

// The scene's own kernel: reference for the reference model, else its solver.
std::string default_kernel(const Scene& scene);

} // namespace clothsoc::kernel
