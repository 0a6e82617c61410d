// The initial cloth: a flat square grid, and the rest lengths derived from it.
#pragma once

#include "kernel/scene.hpp"
#include "kernel/state.hpp"
#include "kernel/topology.hpp"

namespace clothsoc::kernel {

// The reference's initial state for the scene's n, size and height: for row r and
// column c, x = (float(r) * size) / float(n - 1) - size/2, y likewise from c,
// z = height, zero velocity (with size 4 and height 2 exactly the spec's grid).
State make_grid(const Scene& scene);

// The reference's rest lengths: c2 = P[N].x - P[0].x of the initial grid,
// 2*c2 for two-apart edges, sqrt(2*c2*c2) (float) for diagonals.
RestLengths rest_lengths(const State& initial);
// rest_lengths(make_grid(scene)) without the grid (scene.n >= 2).
RestLengths rest_lengths(const Scene& scene);

} // namespace clothsoc::kernel
