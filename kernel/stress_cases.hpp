// The perturbed inputs of the numerical-stability stress cases (docs/stress.md):
// coincident vertices and injected NaN / Inf values. Shared by bench/stress and
// tb/tests/kernel/stress_test.cpp, so that the bench measures the cases the test
// asserts. Header-only, pure C++.
#pragma once

#include "kernel/state.hpp"

#include <Eigen/Core>

#include <functional>
#include <initializer_list>
#include <utility>

namespace clothsoc::kernel {

// A change to a run's input state, made before its first frame.
using Perturb = std::function<void(State&)>;

// Two coincident pairs (d = 0) in an n x n state, n >= 2: (0, n/2)-(1, n/2), the
// first constraint on either vertex in every projection order (so it is still
// coincident when projected), and the interior pair (n/2, n/2)-(n/2 + 1, n/2).
// The second vertex of each pair takes the position of the first.
inline void make_coincident(State& st) {
  const int n = st.n;
  for (const auto& [a, b] : {std::pair{n / 2, n + n / 2}, std::pair{(n / 2) * n + n / 2, (n / 2 + 1) * n + n / 2}}) {
    st.x[b] = st.x[a];
    st.y[b] = st.y[a];
    st.z[b] = st.z[a];
  }
}

// One of a vertex's six components.
enum class Component { X, Y, Z, Vx, Vy, Vz };

inline Array& component(State& st, Component c) {
  switch (c) {
  case Component::X:
    return st.x;
  case Component::Y:
    return st.y;
  case Component::Z:
    return st.z;
  case Component::Vx:
    return st.vx;
  case Component::Vy:
    return st.vy;
  case Component::Vz:
    break;
  }
  return st.vz;
}

// Writes `value` (a NaN or an Inf, say) into component c of vertex v.
inline void inject(State& st, Eigen::Index v, Component c, float value) {
  component(st, c)[v] = value;
}

// inject() as a Perturb of a run's input.
inline Perturb injection(Eigen::Index v, Component c, float value) {
  return [v, c, value](State& st) { inject(st, v, c, value); };
}

} // namespace clothsoc::kernel
