// Position-based dynamics beyond the reference: the textbook loop of Mueller et
// al. 2007 (velocity from positions, substeps, damping, gravity always on,
// pinned vertices, sphere and plane colliders) with Jacobi, Gauss-Seidel and
// graph-coloured Gauss-Seidel projection, and the reference model's frame with
// an in-place (Gauss-Seidel) constraint order.
#pragma once

#include "kernel/scene.hpp"
#include "kernel/state.hpp"
#include "kernel/sweep.hpp"
#include "kernel/topology.hpp"
#include "kernel/variants.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace clothsoc::kernel {

struct Constraint {
  std::int32_t a, b;
  float rest;
  Family family;
};

// The constraints of an n x n grid in the reference's pass order.
std::vector<Constraint> grid_constraints(int n, const RestLengths& rest);

// Greedy colouring: constraints of one colour share no vertex, so projecting
// them in any order (or in parallel) gives the same result. Returns the colour
// of each constraint; colours are 0..count-1.
std::vector<int> color_constraints(const std::vector<Constraint>& cs, int vertices, int* color_count = nullptr);

// XPBD: alpha~ = alpha / h^2 of each family (indexed by Family) for a step of
// length h, computed in double and rounded once to float, as the host writes it
// into the accelerator's registers.
std::array<float, kFamilies> compliance_per_step(const Compliance& c, float h);

// How PbdKernel projects: Fast runs every order as kernel/sweep.hpp's fused,
// vectorised sweeps (InPlaceSweep, JacobiSweep); Scalar constraint by
// constraint in order (the definition, kept as the yardstick: the two give the
// same bits, tested).
enum class PbdPath { Fast, Scalar };

class PbdKernel {
public:
  // `solver` chooses the projection order; the scene's model chooses the frame:
  // Model::Reference runs the paper's update rule and relax formula (BIAS),
  // Model::Textbook the textbook loop.
  // `threads` (>= 1) splits the fast path's sweeps into bands of rows where the
  // order allows it (see threads()); the results do not depend on it.
  PbdKernel(const Scene& scene, const State& initial, Solver solver, PbdPath path = PbdPath::Fast, int threads = 1);
  // With the rest lengths given (as the accelerator receives them in registers).
  PbdKernel(const Scene& scene, const RestLengths& rest, Solver solver, PbdPath path = PbdPath::Fast, int threads = 1);

  void frame(State& s);
  // What the last frame ran (kernel/variants.hpp).
  const FrameStats& last_stats() const { return stats_; }

  Solver solver() const { return solver_; }
  // The threads the projection runs on: 1 on the scalar path and for Gauss-Seidel
  // (its order is sequential), else the threads asked for (at most n).
  int threads() const;
  int colors() const { return colors_; }
  const std::vector<Constraint>& constraints() const { return order_; }

private:
  void reference_frame(State& s);
  void textbook_step(State& s, float h);
  // One iteration in the Jacobi order (averaged, relaxed by omega) or in place
  // (f scaled by the stiffness). With xpbd (a non-zero compliance) each
  // constraint's multiplier is in lambda_; a family whose alpha~ is 0 takes
  // the PBD arithmetic exactly.
  void project_jacobi(float omega, bool xpbd);
  void project_in_place(float stiffness, bool xpbd);
  // Constraint k's f (its ends move by -w_a f d and +w_b f d): `scale` times
  // PBD's correction, or XPBD's for a compliant family, whose multiplier then
  // moves by -f |d| (in place the relaxation scales dlambda as it scales f).
  float factor(std::size_t k, const Constraint& c, float n2, float wsum, bool xpbd, float scale);
  // PbdPath::Fast's Jacobi: one JacobiSweep iteration from p into the d*_
  // buffers, which then become p.
  void jacobi_sweep(float omega, bool xpbd);
  // The fast path's PBD parameters (JacobiSweep and InPlaceSweep share them):
  // f scaled by `scale`, the multipliers with xpbd.
  InPlaceSweep::Params sweep_params(float scale, bool xpbd);
  void collide();
  // The inverse masses of vertex rows [r0, r1) for the per-vertex loops, or
  // nullptr where every one of them is 1 (those loops then read none).
  const float* masses(int r0, int r1) const;
  // PbdPath::Fast's collide() of vertex rows [r0, r1) of (x, y, z).
  void collide_rows(float* x, float* y, float* z, int r0, int r1) const;
  // With scene.cull_collision: whether a collision stage would move any vertex.
  bool collision_needed() const;
  // The largest coordinate change since positions were saved into save*_ (early exit).
  float largest_change(const Array& x, const Array& y, const Array& z) const;
  // Sleeping: whether vertex i skips this step's integration, and the count of
  // slow steps after a step that moved the vertices from (x0, y0, z0) to (x, y, z).
  bool asleep(std::size_t i) const { return scene_.sleeps() && still_[i] >= scene_.sleep_steps; }
  void count_integrated(std::size_t i);
  void update_sleep(const Array& x0, const Array& y0, const Array& z0, const Array& x, const Array& y, const Array& z,
                    float h);

  Scene scene_;
  Solver solver_;
  std::vector<Constraint> order_; // in projection order (coloured order for ColoredGaussSeidel)
  int colors_ = 1;
  std::optional<InPlaceSweep> sweep_; // PbdPath::Fast, in-place orders
  std::optional<JacobiSweep> jacobi_; // PbdPath::Fast, Jacobi
  bool unit_masses_ = false;          // every inverse mass is 0 or 1 (InPlaceSweep::Params::unit_masses)
  bool fused_collide_ = false;        // jacobi_ collides each row as it is finished (colliders, not culled)
  // A textbook step's integration and end fused into the Jacobi sweeps of its
  // first and last iterations, row by row (one thread, no early exit, no sleeping).
  struct FusedStep {
    State* s = nullptr;
    float h = 0.0f, inv_h = 0.0f, keep = 1.0f;
    std::array<float, 3> hg{};
    bool integrate = false; // this sweep integrates the rows it is about to read
    bool finish = false;    // this sweep ends the step on each row it finishes
    int next_row = 0;       // the first row not integrated yet
  };
  FusedStep fused_;
  std::vector<float> inv_mass_;      // 0 for pinned vertices
  std::ptrdiff_t stride_ = 0;        // floats a row of px_, py_, pz_ (n, or padded: padded())
  std::vector<float> inv_mass_rows_; // padded(): inv_mass_ in rows of stride_
  bool padded() const { return stride_ != scene_.n; }
  std::vector<std::uint8_t> ones_rows_;  // per vertex row: 1 where every inverse mass is 1 (InPlaceSweep::Params::ones)
  Array px_, py_, pz_;                   // predicted positions p (rows stride_ apart)
  Array dx_, dy_, dz_;                   // Jacobi accumulators (with jacobi_: the sweep's output)
  std::vector<int> count_;               // Jacobi: constraints that touched each vertex
  std::array<float, kFamilies> alpha_{}; // XPBD: this step's alpha~ per family (all 0: PBD)
  std::vector<float> lambda_;            // XPBD: each constraint's multiplier in this step, in order_'s order
                                         // (in grid order with sweep_: the layout is the sweep's own)
  std::vector<float> lambda_next_;       // XPBD, Jacobi on several threads: the multipliers moved this iteration
  Array savex_, savey_, savez_;          // positions at an iteration's start (early exit)
  std::vector<std::uint8_t> still_;      // per vertex: consecutive slow steps, saturating (sleeping)
  Array startx_, starty_, startz_;       // positions at a reference frame's start (sleeping)
  FrameStats stats_;
};

} // namespace clothsoc::kernel
