// The pieces designs are composed of: the dataflow of one iteration of the
// published loops and of the better designs' pipelines, whole loops that many
// designs share, and buffer layouts. Each is the structure as the HLS source
// would be written; the cycles and DSP follow from the operator table
// (timing.hpp), never from a count written here.
#pragma once

#include "hls/datapath.hpp"
#include "hls/memory.hpp"
#include "hls/timing.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace clothsoc::hls::library {

// ---- dataflow bodies (one iteration)

// update_positions for one vertex, as the published source orders it: the
// gravity test on the old position, then the velocity, then the position.
Dataflow update_body();

// One constraint of the published relax loops. The published source relaxes in
// place and carries the typo `b.k += b_copy.x + d.k*f`: with published_typo, one
// more load and add per lane on b's side (the DSP count of 28 per loop at II=2
// confirms it).
Dataflow relax_body(bool published_typo);

// The sphere collision of one vertex: s = 1/sqrt(|p|^2); if !(s < 1) p *= s.
// Written as the source's branch: the scaling waits for the comparison. With
// the turnaround, the next trip's load reads the word one cycle after this
// trip's store (a loop that projects the same vertex every trip).
Dataflow collision_chain(bool with_turnaround);

// The reference's reciprocal square root in hardware (the Quake estimate and
// one Newton step): x2 = n*0.5 beside the integer estimate, then
// y * (1.5 - (x2*y)*y). Adds it to `d` after node `n`; returns the result's id.
int quake_rsqrt(Dataflow& d, int n);

// One constraint with the Quake rsqrt and the sphere collision fused onto each
// endpoint (the coloured pipelines: the pipeline's depth includes that tail).
Dataflow fused_relax_collision_body();

// ---- loops

// The six relax passes' trip counts for an n x n mesh (reference-algorithm.md):
// horizontal, vertical, the two bending families, the two shear diagonals.
std::vector<std::uint64_t> relax_trips(std::uint32_t n);
// The distance |b - a| between the row-major indices (r*n + c) of the two
// vertices of each relax pass's pairs, in the same order: n, 1, 2n, 2, n+1, n-1.
// It decides whether a cyclic partition puts the two in different banks.
std::vector<std::uint64_t> relax_index_distances(std::uint32_t n);

// For each relax pass (relax_trips' order), the fewest trips between two of its
// constraints that share a vertex, in the kernel's order (row by row): the
// distance of the recurrence a pass projecting in place carries (n, 1, 2n, 2,
// n, n-2 for n >= 3); 0 for a pass whose constraints share no vertex.
std::vector<std::uint64_t> relax_dependence_distances(std::uint32_t n);

// A copy of the whole vertex array: one vertex a trip, a load (load_op) and a
// store; `arrays` says through which ports (a vertex moved as two 96-bit halves
// through a one-port side needs two accesses there).
LoopSpec copy_loop(const char* name, LoopRole role, std::uint32_t n, const char* load_op,
                   std::vector<ArrayUse> arrays = {});

// update_positions over the whole mesh: one vertex a trip (update_body), its
// accesses through `arrays`.
LoopSpec update_loop(std::uint32_t n, std::vector<ArrayUse> arrays);

// The culling test before an iteration's collision loop: one vertex a cycle,
// "is any |p|^2 < 1" carried as a one-bit OR. `positions` names the buffers it
// reads (for traces).
LoopSpec bounds_loop(std::uint32_t n, std::vector<std::string> positions);

// ---- buffers

// A vertex array of the published design: the struct {position[3], velocity[3]}
// disaggregated into six 32-bit field arrays NAME.px .. NAME.vz (Vitis's default
// for arrays of structs), each an array of `banks` cyclic banks of dual-port BRAM.
void add_vertex_array(std::vector<BufferSpec>& out, const std::string& name, std::uint64_t depth, unsigned banks = 1);

// The BufferSpec names of a vertex array's fields (add_vertex_array), or of the
// first three (the positions).
std::vector<std::string> fields_of(const std::string& name, bool positions_only = false);

// The coloured pipelines' buffers: x, y and z each in `banks` cyclic banks of
// simple-dual-port memory (a constraint's two ends in different banks), the
// velocities in one bank each; BRAM or URAM as the allocator finds them fit.
std::vector<BufferSpec> coordinate_buffers(std::uint32_t max_n, unsigned banks);

// ---- the textbook datapath (Datapath::textbook; kernel/pbd.cpp's textbook_step)
//
// Each piece is the kernel's arithmetic as hardware would compute it, with the
// operators the scene's features add. Constants of a frame (h g, inv_h, the
// compliance per family alpha~ = alpha / h^2, the relaxation) are registers
// computed once per frame, never operators of a loop.

// The reciprocal square root the datapath carries, after node `n`: exact = an
// fsqrt then an fdiv (1 / sqrt(n)); Quake0..2 = the integer estimate and 0..2
// Newton steps (quake_rsqrt is one). Returns the result's id.
int rsqrt_unit(Dataflow& d, int n, kernel::Rsqrt r);

// One constraint projected in place (Gauss-Seidel, coloured or not), as
// project_in_place(_xpbd): d = p_a - p_b, |d|^2, the rsqrt, then
//   PBD:  f = (1 - L/|d|) / (w_a + w_b), the division a multiply by 1/(w_a + w_b),
//         which is 1/2 or (with pins) 1 or 0 chosen from the two pin bits: exact
//         (a power of two), and no divider;
//   XPBD: f = (1 - (L - alpha~ lambda)/|d|) / (w_a + w_b + alpha~): an fadd for
//         the denominator (beside the chain) and an fdiv on it; with multipliers
//         the multiplier read, alpha~ lambda (fmul), L - alpha~ lambda (fsub),
//         |d| = |d|^2 / |d| (fmul) and lambda -= f |d| (fmul, fsub) written back;
//         without (one iteration a step) lambda is 0 and none of that is built;
// then the zero-length guard's select (|d|^2 > 0, and w_a + w_b > 0 with pins),
// the stiffness (fmul), f d (3 fmul) and the two ends moved (3 fsub, 3 fadd);
// a pinned end's write is disabled by its bit (no operator). With the
// turnaround: the next dependent trip reads the word one cycle after the store.
Dataflow textbook_projection_body(const Datapath& dp, bool with_turnaround = false);

// The predict loop of one step over the whole mesh: v += h g (3 fadd), with
// damping v *= 1 - damping (3 fmul), p* = p + h v (3 fmul, 3 fadd); a pinned
// vertex's bit selects p* = p (3 select) and disables its velocity's write.
LoopSpec textbook_predict_loop(std::uint32_t n, const Datapath& dp, std::vector<ArrayUse> arrays);

// The velocity loop closing a step: v = (p* - p) inv_h (3 fsub, 3 fmul), p = p*.
LoopSpec textbook_velocity_loop(std::uint32_t n, std::vector<ArrayUse> arrays);
// The same loop classifying each vertex (textbook_classifying_velocity_body):
// `arrays` and the counts (read and written), the awake list (written) and with
// pins the pin bitmap (read); the list's write pointer carried (an iadd a trip).
LoopSpec textbook_classifying_velocity_loop(std::uint32_t n, const Datapath& dp, std::vector<ArrayUse> arrays);

// The colliders of one vertex after an iteration, as collide(): the sphere (e =
// p - c, |e|^2 against r^2 and 0, k = r / sqrt(|e|^2): fsqrt and fdiv, p = c + e k),
// then the plane on its result (depth = offset - n.p: 3 fmul, 2 fadd, fsub; if
// depth > 0, p += depth n: 3 fmul, 3 fadd), each applied through a select; a
// pinned vertex's write is disabled. With the turnaround as collision_chain's.
Dataflow textbook_collision_body(const Datapath& dp, bool with_turnaround = false);
// A collision loop of its own over the whole mesh (LoopRole::Collision).
LoopSpec textbook_collision_loop(std::uint32_t n, const Datapath& dp, std::vector<ArrayUse> arrays);
// The culling test of the textbook colliders (is any vertex inside the sphere
// or below the plane), one vertex a trip, the answer a one-bit OR.
LoopSpec textbook_bounds_loop(std::uint32_t n, const Datapath& dp, std::vector<std::string> positions);

// One iteration of the streaming design's textbook stage for one vertex:
// Jacobi, as project_jacobi(_xpbd): six constraint units (each a projection
// against the previous stage's positions, w f d with the pin bits selecting
// w), the corrections added into the vertex in order (12 dependent fadds a
// coordinate), scaled by omega / k (k, the vertex's constraint count, fixed by
// the grid: a table of precomputed factors, one fmul) and added (fadd), then
// the colliders (textbook_collision_body). The whole stage's operators.
Dataflow textbook_jacobi_stage(const Datapath& dp);
// The predict and velocity units of one vertex (the loops' bodies).
Dataflow textbook_predict_body(const Datapath& dp);
Dataflow textbook_velocity_body();
// The velocity unit of a design built with sleeping hardware: it also
// classifies the vertex. Each coordinate's move p* - p (the velocity's own
// fsub) against SLEEP_SPEED x h (an fcmp on its magnitude: the sign bit
// dropped, no operator), the three slow bits ANDed (2 select), the vertex's
// 8-bit count of slow steps read, incremented (saturating) or cleared (iadd)
// and written back, compared with SLEEP_STEPS (fcmp's compare unit), with pins
// ANDed with the free bit (select), and the index of an awake vertex written
// to the awake list (store). The list's write pointer is the loop's
// recurrence (textbook_classifying_velocity_loop).
Dataflow textbook_classifying_velocity_body(const Datapath& dp);

// The buffers the textbook datapath adds to a design's: the pin bitmap (one bit
// a vertex, in `banks` banks) with pins, and with multipliers one 32-bit
// multiplier a constraint, `per_word` of them side by side in a word (a design
// that reads a vertex's six together), in `banks` banks, URAM when that takes
// the smaller share.
std::vector<BufferSpec> textbook_buffers(std::uint32_t max_n, const Datapath& dp, unsigned banks = 1,
                                         unsigned per_word = 1);

} // namespace clothsoc::hls::library
