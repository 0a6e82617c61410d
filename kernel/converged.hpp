// A converged reference run (fast-and-accurate.md, "Distance to a reference
// run (b)"): the scene's frame in double precision, with the exact square root
// and a solver budget the caller makes far larger than any it measures, so that
// what is left of its error is the model's, not the solver's.
//
// Both models, as the float kernels define them:
// - Model::Reference: the paper's update rule (vz -= dt only outside the unit
//   sphere), then `iterations` times: the relax formula f = (1 - L/|d|) BIAS,
//   then the unit-sphere collision (reference.hpp, pbd.hpp reference_frame);
//   exactly one step per frame.
// - Model::Textbook: PbdKernel's loop (gravity vector, damping, pinned vertices
//   of inverse mass 0, substeps, sphere and plane colliders), with
//   f = (1 - L/|d|) / (w_a + w_b) scaled by the relaxation factor.
// In either, a coincident pair gets no correction (with the exact 1/sqrt it
// would be 0 * inf = NaN) whatever the scene's zero_length_guard says: a
// reference must stay finite.
//
// The caller's State holds floats; the kernel keeps its own double copy and
// carries on from it as long as the State it is handed is the one it wrote last,
// so rounding to float for the caller never feeds back into the run.
#pragma once

#include "kernel/scene.hpp"
#include "kernel/state.hpp"
#include "kernel/topology.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace clothsoc::kernel {

struct ConvergedBudget {
  int substeps = 1;    // steps per frame; exactly 1 for the reference model
  int iterations = 64; // projections of every constraint per step, >= 0
  // Projection order. GaussSeidel: in place, in the six passes' order (both
  // models). ColoredGaussSeidel: in place, in the greedy colouring's order.
  // Jacobi: every constraint reads the iteration-start state; corrections
  // summed (reference model, the paper's own order) or averaged and scaled by
  // the relaxation factor (textbook model), as the float kernels do.
  Solver solver = Solver::GaussSeidel;
};

class ConvergedKernel {
public:
  // Throws std::invalid_argument for a budget the model cannot run (substeps
  // < 1, or != 1 for the reference model; iterations < 0) and SceneError for
  // pins outside the grid. The scene's own substeps, iterations, solver and
  // rsqrt are ignored: the budget replaces them, and the square root is exact.
  ConvergedKernel(const Scene& scene, const RestLengths& rest, const ConvergedBudget& budget);
  ConvergedKernel(const Scene& scene, const State& initial, const ConvergedBudget& budget);

  // Advances by one frame and writes the result, rounded to float, into s.
  // Throws std::invalid_argument unless s is the scene's n x n grid.
  void frame(State& s);

  // Forgets the double state: the next frame starts from the State it is given.
  void reset() { synced_ = false; }

  const ConvergedBudget& budget() const { return budget_; }
  // The double state after the last frame (empty before the first).
  const Eigen::ArrayXd& x() const { return x_; }
  const Eigen::ArrayXd& y() const { return y_; }
  const Eigen::ArrayXd& z() const { return z_; }

private:
  struct Link {
    std::int32_t a, b;
    double rest;
    Family family;
  };

  void load(const State& s);
  void store(State& s) const;
  void reference_frame();
  void textbook_step(double h);
  void project_reference_jacobi();
  void project_reference_in_place();
  void project_textbook_jacobi();
  void project_textbook_in_place();
  void collide_unit_sphere();
  void collide_textbook();

  Scene scene_;
  ConvergedBudget budget_;
  std::vector<Link> links_; // in projection order
  std::vector<double> inv_mass_;
  Eigen::ArrayXd x_, y_, z_, vx_, vy_, vz_; // the run's state
  Eigen::ArrayXd px_, py_, pz_;             // textbook: predicted positions
  Eigen::ArrayXd ax_, ay_, az_;             // Jacobi: iteration-start copy or accumulated corrections
  std::vector<int> touches_;                // textbook Jacobi: constraints on each vertex
  std::array<double, kFamilies> alpha_{};   // XPBD: alpha~ = alpha / h^2 per family
  std::vector<double> lambda_;              // XPBD: each link's multiplier in this step (empty: PBD)
  bool synced_ = false;
  State written_; // what frame() last handed out, to know whether s is still ours
};

} // namespace clothsoc::kernel
