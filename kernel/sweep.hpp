// The in-place projection orders (Gauss-Seidel, coloured Gauss-Seidel) as a
// fused, vectorised sweep, bit-identical to PbdKernel's constraint-by-constraint
// loops (kept as the scalar path, tested against this one).
//
// Why the bits are the same: an in-place order's result is fixed by, for each
// pair of constraints that share a vertex, which of the two runs first (every
// constraint reads its two vertices as the earlier ones left them and writes
// them). Any schedule that keeps those pairwise orders computes the same
// operations on the same values.
// - Constraints of one colour share no vertex, so a colour's constraints of one
//   pass and row can run sixteen at a time (a vector; those of other colours in
//   that row are masked out).
// - Gauss-Seidel's own order is the six passes, rows outer, columns inner. In
//   passes 1, 3, 5 and 6 (a and b on different rows) the constraints of one row
//   share no vertex, so they run sixteen at a time too; passes 2 and 4 (a and b
//   on the same row) chain along the row, in column order: that order is the
//   definition and cannot be vectorised along the row, but different rows of
//   these passes share no vertex, so sixteen rows run as the lanes of one chain
//   (16 x 16 tiles transposed in registers), two such chains side by side.
// - A constraint whose vertex a is on row q touches rows q-1..q+2, so two that
//   share a vertex are at most 3 rows apart. Colour g processing row q at step
//   q + 3g, groups in order within a step, keeps every such pair in order; and
//   the rows in flight, about 3 per group, stay in cache (one sweep over the
//   cloth instead of one per group). Gauss-Seidel's passes go by blocks of 16
//   rows (the chains' lanes): pass p's block b at step b + 2p.
#pragma once

#include "kernel/rsqrt.hpp"
#include "kernel/scene.hpp"
#include "kernel/topology.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace clothsoc::kernel {

class InPlaceSweep {
public:
  // The projection rule of one constraint.
  enum class Rule {
    Reference, // the paper's relax: f = (1 - L/|d|) * bias, x_a -= d f, x_b += d f
    Pbd,       // textbook: f = scale (1 - L/|d|) / (w_a + w_b), x_a -= (w_a f) d, x_b += (w_b f) d
  };
  struct Params {
    Rule rule = Rule::Pbd;
    Rsqrt rsqrt = Rsqrt::Exact;
    bool guard = true;
    float scale = 1.0f;           // BIAS (Reference) or the stiffness scale (Pbd)
    const float* w = nullptr;     // inverse masses (Pbd)
    const float* alpha = nullptr; // XPBD (Pbd only): alpha~ per Family, nullptr for PBD
    float* lambda = nullptr;      // XPBD: the multipliers, one per constraint in grid order
    bool unit_masses = false;     // every w is 0 or 1 (PbdKernel's are): PBD's / (w_a + w_b) becomes a product
    // Optional (Pbd, in-place orders): per vertex row, 1 where every w of the row
    // is exactly 1. With scale 1, the segments on such rows skip w (the same bits).
    const std::uint8_t* ones = nullptr;
    // Floats from one vertex row to the next in x, y, z and w (0: n). A stride
    // that is not a multiple of 4 KiB keeps Gauss-Seidel's chains (32 rows read
    // at once) out of each other's cache sets.
    std::ptrdiff_t stride = 0;
  };

  // solver: GaussSeidel or ColoredGaussSeidel. threads >= 1 is used by
  // ColoredGaussSeidel only: Gauss-Seidel's order of the six passes is one
  // sequence (each constraint may depend on the one before), so it runs on one.
  InPlaceSweep(int n, Solver solver, const RestLengths& rest, int threads = 1);

  // One iteration over all constraints of the n x n grid (x, y, z: n rows of
  // Params::stride floats, n of them the row's vertices).
  // With threads, colour by colour: each thread takes the colour's constraints
  // whose vertex a lies in its band of rows, and all meet before the next colour
  // (a colour's constraints share no vertex: the same bits in any order).
  void run(float* x, float* y, float* z, const Params& p) const;

  // The threads run() uses (1 for Gauss-Seidel, at most n).
  int threads() const { return threads_; }

  // Index of constraint (pass, row q, column c) in grid order (grid_constraints).
  std::size_t grid_index(int pass, int q, int c) const;

private:
  struct Segment {
    std::int16_t pass;      // index into kPasses
    std::uint8_t scalar;    // 1: run constraint by constraint in column order (passes 2, 4 of Gauss-Seidel)
    std::uint8_t pair = 0;  // 1: passes 2, 4 of coloured GS, 16 members a 32 columns (see sweep.cpp's pair_row)
    std::uint8_t chain = 0; // > 0: passes 2, 4 of Gauss-Seidel, rows q .. q + chain - 1 (<= 32) at once (chain_rows)
    std::int32_t q;         // row of vertex a
    std::int32_t c0, c1;    // columns [c0, c1) of vertex a
    std::int32_t mask = -1; // index into masks_ of the first 16-column chunk's member bits; -1: all members
  };
  template <Rule R, Rsqrt K, bool Xpbd>
  void run_segments(float* x, float* y, float* z, const Params& p, const Segment* begin, const Segment* end) const;
  void run_range(float* x, float* y, float* z, const Params& p, const Segment* begin, const Segment* end) const;

  int n_;
  std::array<float, 6> rest_{};
  std::array<std::size_t, 6> pass_offset_{};
  std::vector<Segment> segments_;
  std::vector<std::uint16_t> masks_;
  int threads_ = 1;
  int colors_ = 0;
  // threads_ > 1: the segments by colour, then row; band w of colour g is
  // by_color_[band_[g * threads_ + w], band_[g * threads_ + w + 1]).
  std::vector<Segment> by_color_;
  std::vector<std::size_t> band_;
};

// The Jacobi order fused as ReferenceKernel fuses the paper's frame: the
// constraint rows a vertex row needs are projected into a small ring (once per
// iteration each, so an XPBD multiplier moves once), then each vertex sums its
// up to twelve corrections in the order the constraint-by-constraint loop adds
// them (pass by pass; within a pass as vertex b of the earlier constraint, then
// as a, pass 6 the other way round: its b lies on the next row). Same operations
// in the same order on the same values: the same bits, sixteen vertices at a time
// inside the grid, one by one with every check on its two outer rows and columns.
//
// Threads: as ReferenceKernel, each thread owns a band of whole vertex rows and
// its own ring; the constraint rows next to a band's edge are computed by both
// neighbours (the same values), and only the owner of a constraint row (the
// thread whose band holds its vertex a) writes its XPBD multipliers.
class JacobiSweep {
public:
  // Params as InPlaceSweep's, but with Rule::Pbd `scale` is the relaxation omega
  // applied to each vertex's averaged sum (Jacobi with averaging), not to f.
  using Rule = InPlaceSweep::Rule;
  using Params = InPlaceSweep::Params;

  // threads >= 1; the results do not depend on it.
  JacobiSweep(int n, const RestLengths& rest, int threads = 1);

  // One iteration: every constraint reads (x, y, z); the result goes to (ox, oy,
  // oz). XPBD: the multipliers are read from p.lambda and written to lambda_out,
  // which may be p.lambda itself only with one thread (with more, a band's
  // neighbour may still read a multiplier its owner has moved).
  // after_row, if set, is called with each vertex row r once its outputs are
  // final (on the thread that owns the row; it may change that row's outputs);
  // before_row with r before vertex row r is started, which reads the inputs of
  // rows up to r + 2 (it may write them: with one thread only, as neighbouring
  // bands read each other's rows).
  void run(const float* x, const float* y, const float* z, float* ox, float* oy, float* oz, const Params& p,
           float* lambda_out, const std::function<void(int r)>& after_row = {},
           const std::function<void(int r)>& before_row = {});

  int threads() const { return threads_; }

private:
  template <Rule R, Rsqrt K>
  void run_rows(const float* x, const float* y, const float* z, float* ox, float* oy, float* oz, const Params& p,
                float* lambda_out, int r0, int r1, float* ring, const std::function<void(int r)>& after_row,
                const std::function<void(int r)>& before_row) const;

  int n_;
  int threads_;
  std::size_t stride_; // floats per ring row (n rounded up to whole vectors)
  std::array<float, 6> rest_{};
  std::array<std::size_t, 6> pass_offset_{};
  std::vector<float> rings_; // per thread: 11 constraint rows x 4 components (d*f, or d and f; see sweep.cpp)
};

// PbdKernel's per-vertex loops on PbdPath::Fast, sixteen vertices at a time:
// the scalar loops' operations per vertex, both sides of each choice computed
// and one selected, so the same bits.
// The integration without sleeping: p = x + h v' with v' = (v + hg) keep, hg
// being h times gravity; a pinned vertex (w = 0) predicts its own position. v'
// itself is not stored: the step's end (finish_vertices, over every vertex)
// overwrites every velocity before anything reads it. w = nullptr: none pinned.
void integrate_vertices(const float* x, const float* y, const float* z, const float* vx, const float* vy,
                        const float* vz, float* px, float* py, float* pz, const float* w, std::ptrdiff_t count,
                        const std::array<float, 3>& hg, float h, float keep);
// The step's end: v = (p - x) / h (times inv_h), then x = p.
void finish_vertices(float* x, float* y, float* z, float* vx, float* vy, float* vz, const float* px, const float* py,
                     const float* pz, std::ptrdiff_t count, float inv_h);
// The sphere (if given), then the plane (if given), for vertices with w != 0
// (w = nullptr: every vertex).
// With `end`, the step's end too, in the same pass: finish_vertices on the
// collided positions into end's state, (x, y, z) left as they were.
struct StepEnd {
  float *x, *y, *z, *vx, *vy, *vz;
  float inv_h;
};
void collide_vertices(float* x, float* y, float* z, const float* w, std::ptrdiff_t count, const SphereCollider* sphere,
                      const PlaneCollider* plane, const StepEnd* end = nullptr);

// The reference model's frame (PbdKernel::reference_frame) on PbdPath::Fast:
// update_positions without sleeping, and the unit-sphere projection with the
// scene's 1/sqrt.
void reference_update_vertices(float* x, float* y, float* z, const float* vx, const float* vy, float* vz,
                               std::ptrdiff_t count, float dt);
void reference_collide_vertices(float* x, float* y, float* z, std::ptrdiff_t count, Rsqrt kind);

} // namespace clothsoc::kernel
