// The pieces designs are composed of: the dataflow of one iteration of the
// published loops and of the better designs' pipelines, whole loops that many
// designs share, and buffer layouts. Each is the structure as the HLS source
// would be written; the cycles and DSP follow from the operator table
// (timing.hpp), never from a count written here.
#pragma once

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

} // namespace clothsoc::hls::library
