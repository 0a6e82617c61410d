#include "kernel/converged.hpp"

#include "kernel/grid.hpp"
#include "kernel/pbd.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace clothsoc::kernel {

namespace {

// (1 - L/|d|) without the 0 * inf of a coincident pair; the caller scales it.
inline double stretch_factor(double n2, double rest) {
  if (!(n2 > 0.0)) {
    return 0.0;
  }
  return 1.0 - rest / std::sqrt(n2);
}

// The paper's relax formula over every link, in order: f = (1 - L/|d|) bias,
// each link reading its ends in (rx, ry, rz) and moving them in (x, y, z). The
// Jacobi order reads a copy of the iteration-start positions, the in-place
// order the positions it moves. (Links: ConvergedKernel's private Link.)
template <class Links>
void relax_reference(const Links& links, double bias, const Eigen::ArrayXd& rx, const Eigen::ArrayXd& ry,
                     const Eigen::ArrayXd& rz, Eigen::ArrayXd& x, Eigen::ArrayXd& y, Eigen::ArrayXd& z) {
  for (const auto& l : links) {
    const double dx = rx[l.a] - rx[l.b];
    const double dy = ry[l.a] - ry[l.b];
    const double dz = rz[l.a] - rz[l.b];
    const double f = stretch_factor(dx * dx + dy * dy + dz * dz, l.rest) * bias;
    x[l.a] -= dx * f;
    y[l.a] -= dy * f;
    z[l.a] -= dz * f;
    x[l.b] += dx * f;
    y[l.b] += dy * f;
    z[l.b] += dz * f;
  }
}

// The textbook projection over every link, in order: f = (1 - L/|d|) / (w_a + w_b),
// with (1 - L/|d|) first scaled by `stiffness` when Scaled, each end moved by
// its inverse mass w times f along d; a link between two pinned ends is
// skipped. Reads the predicted positions (px, py, pz) and moves (x, y, z): in
// place (Scaled) the same arrays; Jacobi (unscaled) the correction
// accumulators, which the caller averages and scales by the relaxation factor.
//
// XPBD (xpbd non-empty): a link of a family whose alpha~ (alpha, indexed by
// Family) is not 0 gets f = (1 - (L - alpha~ lambda) / |d|) / (w_a + w_b + alpha~),
// scaled like the PBD factor, and its multiplier xpbd[k] takes -f |d|.
template <bool Scaled, class Links>
void project_textbook(const Links& links, const std::vector<double>& inv_mass, double stiffness,
                      const std::array<double, kFamilies>& alpha, std::vector<double>& xpbd, const Eigen::ArrayXd& px,
                      const Eigen::ArrayXd& py, const Eigen::ArrayXd& pz, Eigen::ArrayXd& x, Eigen::ArrayXd& y,
                      Eigen::ArrayXd& z) {
  for (std::size_t k = 0; k < links.size(); ++k) {
    const auto& l = links[k];
    const double wa = inv_mass[static_cast<std::size_t>(l.a)];
    const double wb = inv_mass[static_cast<std::size_t>(l.b)];
    const double wsum = wa + wb;
    if (wsum == 0.0) {
      continue;
    }
    const double dx = px[l.a] - px[l.b];
    const double dy = py[l.a] - py[l.b];
    const double dz = pz[l.a] - pz[l.b];
    const double n2 = dx * dx + dy * dy + dz * dz;
    const double at = xpbd.empty() ? 0.0 : alpha[static_cast<std::size_t>(l.family)];
    double f = 0.0;
    if (at == 0.0) {
      f = stretch_factor(n2, l.rest);
      if constexpr (Scaled) {
        f = stiffness * f;
      }
      f = f / wsum;
    } else if (n2 > 0.0) {
      const double length = std::sqrt(n2);
      f = (1.0 - (l.rest - at * xpbd[k]) / length) / (wsum + at);
      if constexpr (Scaled) {
        f = stiffness * f;
      }
      xpbd[k] -= f * length;
    }
    x[l.a] -= wa * f * dx;
    y[l.a] -= wa * f * dy;
    z[l.a] -= wa * f * dz;
    x[l.b] += wb * f * dx;
    y[l.b] += wb * f * dy;
    z[l.b] += wb * f * dz;
  }
}

RestLengths checked_rest_lengths(const State& initial) {
  if (initial.n < 2 || initial.size() != static_cast<std::size_t>(initial.n) * static_cast<std::size_t>(initial.n)) {
    throw std::invalid_argument("ConvergedKernel: the initial state is not an n x n grid with n >= 2");
  }
  return rest_lengths(initial);
}

} // namespace

ConvergedKernel::ConvergedKernel(const Scene& scene, const State& initial, const ConvergedBudget& budget)
    : ConvergedKernel(scene, checked_rest_lengths(initial), budget) {}

ConvergedKernel::ConvergedKernel(const Scene& scene, const RestLengths& rest, const ConvergedBudget& budget)
    : scene_(scene), budget_(budget) {
  if (budget.substeps < 1) {
    throw std::invalid_argument("ConvergedKernel: substeps must be >= 1, got " + std::to_string(budget.substeps));
  }
  if (scene.model == Model::Reference && budget.substeps != 1) {
    throw std::invalid_argument("ConvergedKernel: the reference model has exactly one step per frame, got " +
                                std::to_string(budget.substeps) + " substeps");
  }
  if (budget.iterations < 0) {
    throw std::invalid_argument("ConvergedKernel: iterations must be >= 0, got " + std::to_string(budget.iterations));
  }
  if (scene.n < 2) {
    throw std::invalid_argument("ConvergedKernel: the grid needs n >= 2, got " + std::to_string(scene.n));
  }
  // The float rest lengths, promoted: the metrics measure stretch against
  // exactly these, so a converged run reads as unstretched.
  std::vector<Constraint> order = grid_constraints(scene.n, rest);
  if (budget.solver == Solver::ColoredGaussSeidel) {
    const std::vector<int> color = color_constraints(order, scene.n * scene.n);
    std::vector<std::size_t> idx(order.size());
    std::iota(idx.begin(), idx.end(), std::size_t{0});
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t l, std::size_t r) { return color[l] < color[r]; });
    std::vector<Constraint> sorted;
    sorted.reserve(order.size());
    for (std::size_t k : idx) {
      sorted.push_back(order[k]);
    }
    order = std::move(sorted);
  }
  links_.reserve(order.size());
  for (const Constraint& c : order) {
    links_.push_back(Link{c.a, c.b, static_cast<double>(c.rest), c.family});
  }
  const auto vertices = static_cast<std::size_t>(scene.n) * static_cast<std::size_t>(scene.n);
  inv_mass_.assign(vertices, 1.0);
  if (scene.model == Model::Textbook) {
    for (int i : pinned_indices(scene)) {
      inv_mass_[static_cast<std::size_t>(i)] = 0.0;
    }
  }
  if (scene.model == Model::Textbook && scene.compliance.any()) {
    lambda_.assign(links_.size(), 0.0);
  }
  touches_.assign(vertices, 0);
  for (const Link& l : links_) {
    ++touches_[static_cast<std::size_t>(l.a)];
    ++touches_[static_cast<std::size_t>(l.b)];
  }
}

void ConvergedKernel::load(const State& s) {
  const auto promote = [](const Array& a) -> Eigen::ArrayXd { return a.cast<double>(); };
  x_ = promote(s.x);
  y_ = promote(s.y);
  z_ = promote(s.z);
  vx_ = promote(s.vx);
  vy_ = promote(s.vy);
  vz_ = promote(s.vz);
  const Eigen::Index count = x_.size();
  for (Eigen::ArrayXd* a : {&px_, &py_, &pz_, &ax_, &ay_, &az_}) {
    a->setZero(count);
  }
}

void ConvergedKernel::store(State& s) const {
  s.x = x_.cast<float>();
  s.y = y_.cast<float>();
  s.z = z_.cast<float>();
  s.vx = vx_.cast<float>();
  s.vy = vy_.cast<float>();
  s.vz = vz_.cast<float>();
}

void ConvergedKernel::frame(State& s) {
  const auto vertices = static_cast<std::size_t>(scene_.n) * static_cast<std::size_t>(scene_.n);
  if (s.n != scene_.n || s.size() != vertices || s.y.size() != s.x.size() || s.z.size() != s.x.size() ||
      s.vx.size() != s.x.size() || s.vy.size() != s.x.size() || s.vz.size() != s.x.size()) {
    throw std::invalid_argument("ConvergedKernel: state is " + std::to_string(s.n) + "x" + std::to_string(s.n) +
                                ", kernel built for " + std::to_string(scene_.n));
  }
  // A State someone else changed (or a first frame) restarts the run from its
  // floats; our own last output continues from the doubles behind it.
  if (!synced_ || !(s == written_)) {
    load(s);
  }
  if (scene_.model == Model::Reference) {
    reference_frame();
  } else {
    const double h = static_cast<double>(scene_.dt) / static_cast<double>(budget_.substeps);
    // alpha~ = alpha / h^2 in double (the float kernels round it to float).
    const auto& c = scene_.compliance;
    alpha_[static_cast<std::size_t>(Family::Edge)] = static_cast<double>(c.stretch) / (h * h);
    alpha_[static_cast<std::size_t>(Family::Bend)] = static_cast<double>(c.bend) / (h * h);
    alpha_[static_cast<std::size_t>(Family::Diagonal)] = static_cast<double>(c.shear) / (h * h);
    for (int k = 0; k < budget_.substeps; ++k) {
      textbook_step(h);
    }
  }
  store(s);
  written_ = s;
  synced_ = true;
}

// ---------------------------------------------------------------- reference model

void ConvergedKernel::reference_frame() {
  const double dt = static_cast<double>(scene_.dt);
  for (Eigen::Index i = 0; i < x_.size(); ++i) {
    if (x_[i] * x_[i] + y_[i] * y_[i] + z_[i] * z_[i] > 1.0) {
      vz_[i] -= dt;
    }
    x_[i] += dt * vx_[i];
    y_[i] += dt * vy_[i];
    z_[i] += dt * vz_[i];
  }
  for (int it = 0; it < budget_.iterations; ++it) {
    if (budget_.solver == Solver::Jacobi) {
      project_reference_jacobi();
    } else {
      project_reference_in_place();
    }
    if (scene_.sphere) {
      collide_unit_sphere();
    }
  }
}

// The paper's order: every constraint reads P, the corrections go into B = P.
void ConvergedKernel::project_reference_jacobi() {
  ax_ = x_;
  ay_ = y_;
  az_ = z_;
  relax_reference(links_, static_cast<double>(scene_.relaxation), ax_, ay_, az_, x_, y_, z_);
}

void ConvergedKernel::project_reference_in_place() {
  relax_reference(links_, static_cast<double>(scene_.relaxation), x_, y_, z_, x_, y_, z_);
}

// The reference projects a vertex on or inside the unit sphere onto it
// (`!(s < 1)` with s = 1/|p|, so a NaN is projected too and stays NaN). The
// centre itself has no direction to project along: it is left where it is.
void ConvergedKernel::collide_unit_sphere() {
  for (Eigen::Index i = 0; i < x_.size(); ++i) {
    const double n2 = x_[i] * x_[i] + y_[i] * y_[i] + z_[i] * z_[i];
    if (n2 == 0.0) {
      continue;
    }
    const double sc = 1.0 / std::sqrt(n2);
    if (!(sc < 1.0)) {
      x_[i] *= sc;
      y_[i] *= sc;
      z_[i] *= sc;
    }
  }
}

// ---------------------------------------------------------------- textbook model

void ConvergedKernel::textbook_step(double h) {
  const double keep = 1.0 - step_damping(scene_);
  const double gx = static_cast<double>(scene_.gravity[0]);
  const double gy = static_cast<double>(scene_.gravity[1]);
  const double gz = static_cast<double>(scene_.gravity[2]);
  for (Eigen::Index i = 0; i < x_.size(); ++i) {
    if (inv_mass_[static_cast<std::size_t>(i)] == 0.0) {
      px_[i] = x_[i];
      py_[i] = y_[i];
      pz_[i] = z_[i];
      continue;
    }
    vx_[i] = (vx_[i] + h * gx) * keep;
    vy_[i] = (vy_[i] + h * gy) * keep;
    vz_[i] = (vz_[i] + h * gz) * keep;
    px_[i] = x_[i] + h * vx_[i];
    py_[i] = y_[i] + h * vy_[i];
    pz_[i] = z_[i] + h * vz_[i];
  }
  std::fill(lambda_.begin(), lambda_.end(), 0.0); // XPBD: a step's multipliers start from 0
  for (int it = 0; it < budget_.iterations; ++it) {
    if (budget_.solver == Solver::Jacobi) {
      project_textbook_jacobi();
    } else {
      project_textbook_in_place();
    }
    collide_textbook();
  }
  const double inv_h = 1.0 / h;
  for (Eigen::Index i = 0; i < x_.size(); ++i) {
    vx_[i] = (px_[i] - x_[i]) * inv_h;
    vy_[i] = (py_[i] - y_[i]) * inv_h;
    vz_[i] = (pz_[i] - z_[i]) * inv_h;
    x_[i] = px_[i];
    y_[i] = py_[i];
    z_[i] = pz_[i];
  }
}

void ConvergedKernel::project_textbook_in_place() {
  project_textbook<true>(links_, inv_mass_, static_cast<double>(scene_.relaxation), alpha_, lambda_, px_, py_, pz_, px_,
                         py_, pz_);
}

// Jacobi with averaging: each vertex moves by the mean of its corrections
// times the relaxation factor, the float kernel's rule (the mean counts every
// constraint on the vertex, pinned partners included).
void ConvergedKernel::project_textbook_jacobi() {
  const double omega = static_cast<double>(scene_.relaxation);
  ax_.setZero();
  ay_.setZero();
  az_.setZero();
  project_textbook<false>(links_, inv_mass_, 0.0, alpha_, lambda_, px_, py_, pz_, ax_, ay_, az_);
  for (Eigen::Index i = 0; i < px_.size(); ++i) {
    const int k = touches_[static_cast<std::size_t>(i)];
    if (k > 0) {
      const double scale = omega / static_cast<double>(k);
      px_[i] += scale * ax_[i];
      py_[i] += scale * ay_[i];
      pz_[i] += scale * az_[i];
    }
  }
}

void ConvergedKernel::collide_textbook() {
  for (Eigen::Index i = 0; i < px_.size(); ++i) {
    if (inv_mass_[static_cast<std::size_t>(i)] == 0.0) {
      continue;
    }
    if (scene_.sphere) {
      const auto& sp = *scene_.sphere;
      const double cx = static_cast<double>(sp.center[0]);
      const double cy = static_cast<double>(sp.center[1]);
      const double cz = static_cast<double>(sp.center[2]);
      const double r = static_cast<double>(sp.radius);
      const double ex = px_[i] - cx;
      const double ey = py_[i] - cy;
      const double ez = pz_[i] - cz;
      const double d2 = ex * ex + ey * ey + ez * ez;
      if (d2 < r * r && d2 > 0.0) {
        const double k = r / std::sqrt(d2);
        px_[i] = cx + ex * k;
        py_[i] = cy + ey * k;
        pz_[i] = cz + ez * k;
      }
    }
    if (scene_.plane) {
      const auto& pl = *scene_.plane;
      const double nx = static_cast<double>(pl.normal[0]);
      const double ny = static_cast<double>(pl.normal[1]);
      const double nz = static_cast<double>(pl.normal[2]);
      const double depth = static_cast<double>(pl.offset) - (nx * px_[i] + ny * py_[i] + nz * pz_[i]);
      if (depth > 0.0) {
        px_[i] += depth * nx;
        py_[i] += depth * ny;
        pz_[i] += depth * nz;
      }
    }
  }
}

} // namespace clothsoc::kernel
