// The datapath a design is built with. A variant is an architecture (its
// loops, buffers and ports); the scene decides the datapath those loops carry:
// the paper's frame (the published operators), or the textbook frame of
// Mueller et al. 2007 with the scene's features (each a piece of hardware: a
// pin is a bit read, a plane a dot product, an exact rsqrt an fsqrt and an
// fdiv, XPBD its multiplier terms). Hardware is synthesised for one datapath:
// a design built for one refuses the arguments of another.
#pragma once

#include "kernel/scene.hpp"

#include <cstdint>
#include <string>

namespace clothsoc::hls {

struct Datapath {
  // false: the paper's frame (reference model; every other field as below).
  bool textbook = false;
  // The reciprocal square root: the exact one (fsqrt, fdiv) or the Quake unit.
  kernel::Rsqrt rsqrt = kernel::Rsqrt::Quake1;
  // The projection order the solve runs (textbook; the paper's frame has its own).
  kernel::Solver order = kernel::Solver::Jacobi;
  bool sphere = false;      // a sphere collider (the paper's: the unit sphere at the origin)
  bool plane = false;       // a plane collider (textbook)
  bool pins = false;        // pinned vertices (a bit per vertex, read from DDR at copy-in)
  bool damping = false;     // the velocity scaled each step
  bool compliance = false;  // XPBD: alpha~ and the multiplier terms in the projection
  bool multipliers = false; // XPBD with more than one iteration a step: a multiplier kept per constraint
  std::uint32_t substeps = 1;

  // What `s` asks of the hardware.
  static Datapath of(const kernel::Scene& s);
  // The published design's: the paper scene.
  static Datapath paper();
  // One line for messages and reports: "paper" or "textbook: colored-gs, exact rsqrt, sphere, 8 substeps, ...".
  std::string describe() const;
  bool operator==(const Datapath&) const = default;
};

} // namespace clothsoc::hls
