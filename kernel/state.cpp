#include "kernel/state.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

namespace clothsoc::kernel {

void State::resize(int side) {
  n = side;
  const Eigen::Index count = static_cast<Eigen::Index>(side) * side;
  for (Array* a : {&x, &y, &z, &vx, &vy, &vz}) {
    a->setZero(count);
  }
}

bool State::operator==(const State& o) const {
  if (n != o.n || size() != o.size()) {
    return false;
  }
  const auto same = [](const Array& a, const Array& b) {
    return std::memcmp(a.data(), b.data(), sizeof(float) * static_cast<std::size_t>(a.size())) == 0;
  };
  return same(x, o.x) && same(y, o.y) && same(z, o.z) && same(vx, o.vx) && same(vy, o.vy) && same(vz, o.vz);
}

void pack_into(const State& s, PackedVertex* out) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    out[i] = PackedVertex{{s.x[k], s.y[k], s.z[k]}, {s.vx[k], s.vy[k], s.vz[k]}};
  }
}

std::vector<PackedVertex> pack(const State& s) {
  std::vector<PackedVertex> out(s.size());
  pack_into(s, out.data());
  return out;
}

void unpack_into(State& s, int n, const PackedVertex* v, std::size_t count) {
  if (n < 0 || count != static_cast<std::size_t>(n) * static_cast<std::size_t>(n)) {
    throw std::invalid_argument("unpack: " + std::to_string(count) + " vertices do not make a " + std::to_string(n) +
                                "x" + std::to_string(n) + " grid");
  }
  s.n = n;
  for (Array* a : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz}) {
    a->resize(static_cast<Eigen::Index>(count)); // every element is written below
  }
  for (std::size_t i = 0; i < count; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    s.x[k] = v[i].position[0];
    s.y[k] = v[i].position[1];
    s.z[k] = v[i].position[2];
    s.vx[k] = v[i].velocity[0];
    s.vy[k] = v[i].velocity[1];
    s.vz[k] = v[i].velocity[2];
  }
}

State unpack(int n, const PackedVertex* v, std::size_t count) {
  State s;
  unpack_into(s, n, v, count);
  return s;
}

} // namespace clothsoc::kernel
