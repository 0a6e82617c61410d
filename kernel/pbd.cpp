#include "kernel/pbd.hpp"

#include "kernel/skip.hpp"

#include "kernel/grid.hpp"
#include "kernel/rsqrt.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <functional>
#include <numeric>
#include <span>
#include <stdexcept>

namespace clothsoc::kernel {

std::vector<Constraint> grid_constraints(int n, const RestLengths& rest) {
  std::vector<Constraint> cs;
  cs.reserve(constraint_count(n));
  for (const Pass& p : kPasses) {
    for (int r = p.r_lo; r <= n - 1 - p.r_hi; ++r) {
      for (int c = p.c_lo; c <= n - 1 - p.c_hi; ++c) {
        cs.push_back(Constraint{r * n + c, (r + p.dr) * n + (c + p.dc), rest.of(p.family), p.family});
      }
    }
  }
  return cs;
}

std::vector<int> color_constraints(const std::vector<Constraint>& cs, int vertices, int* color_count) {
  // Each vertex remembers the colours of the constraints on it (a grid vertex has
  // at most 12, so 64 bits are plenty; more would be a topology this is not for).
  std::vector<std::uint64_t> used(static_cast<std::size_t>(vertices), 0);
  std::vector<int> color(cs.size());
  int count = 0;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    const std::uint64_t taken = used[static_cast<std::size_t>(cs[k].a)] | used[static_cast<std::size_t>(cs[k].b)];
    if (taken == ~std::uint64_t{0}) {
      throw std::logic_error("color_constraints: more than 64 colours needed");
    }
    const int col = std::countr_one(taken);
    color[k] = col;
    used[static_cast<std::size_t>(cs[k].a)] |= std::uint64_t{1} << col;
    used[static_cast<std::size_t>(cs[k].b)] |= std::uint64_t{1} << col;
    count = std::max(count, col + 1);
  }
  if (color_count != nullptr) {
    *color_count = count;
  }
  return color;
}

std::array<float, kFamilies> compliance_per_step(const Compliance& c, float h) {
  const double h2 = static_cast<double>(h) * static_cast<double>(h);
  std::array<float, kFamilies> a{};
  a[static_cast<std::size_t>(Family::Edge)] = static_cast<float>(static_cast<double>(c.stretch) / h2);
  a[static_cast<std::size_t>(Family::Bend)] = static_cast<float>(static_cast<double>(c.bend) / h2);
  a[static_cast<std::size_t>(Family::Diagonal)] = static_cast<float>(static_cast<double>(c.shear) / h2);
  return a;
}

PbdKernel::PbdKernel(const Scene& scene, const State& initial, Solver solver, PbdPath path, int threads)
    : PbdKernel(scene, rest_lengths(initial), solver, path, threads) {}

PbdKernel::PbdKernel(const Scene& scene, const RestLengths& rest, Solver solver, PbdPath path, int threads)
    : scene_(scene), solver_(solver) {
  if (threads < 1) {
    throw std::invalid_argument("PbdKernel: threads must be >= 1, got " + std::to_string(threads));
  }
  order_ = grid_constraints(scene.n, rest);
  if (path == PbdPath::Fast && solver != Solver::Jacobi) {
    sweep_.emplace(scene.n, solver, rest, threads);
  }
  if (path == PbdPath::Fast && solver == Solver::Jacobi) {
    jacobi_.emplace(scene.n, rest, threads);
  }
  if (solver == Solver::ColoredGaussSeidel) {
    const std::vector<int> color = color_constraints(order_, scene.n * scene.n, &colors_);
    std::vector<std::size_t> idx(order_.size());
    std::iota(idx.begin(), idx.end(), std::size_t{0});
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t l, std::size_t r) { return color[l] < color[r]; });
    std::vector<Constraint> sorted;
    sorted.reserve(order_.size());
    for (std::size_t k : idx) {
      sorted.push_back(order_[k]);
    }
    order_ = std::move(sorted);
  }
  const auto vertices = static_cast<std::size_t>(scene.n) * static_cast<std::size_t>(scene.n);
  inv_mass_.assign(vertices, 1.0f);
  for (int i : pinned_indices(scene)) {
    inv_mass_[static_cast<std::size_t>(i)] = 0.0f;
  }
  const auto count = static_cast<Eigen::Index>(vertices);
  for (Array* a : {&dx_, &dy_, &dz_}) {
    a->setZero(count);
  }
  // The in-place sweeps' predicted positions in rows padded to an odd number of
  // 64-byte lines (at n = 1024 rows 4 KiB apart would share cache sets; see
  // InPlaceSweep::Params::stride), where the step's loops go row by row anyway.
  stride_ = scene.n;
  if (sweep_ && scene.model == Model::Textbook && !scene.sleeps() && !scene.cull_collision && scene.tolerance == 0.0f) {
    stride_ = (scene.n + 15) / 16 * 16;
    stride_ += stride_ / 16 % 2 == 0 ? 16 : 0;
  }
  for (Array* a : {&px_, &py_, &pz_}) {
    a->setZero(static_cast<Eigen::Index>(stride_ * scene.n));
  }
  count_.assign(vertices, 0);
  ones_rows_.assign(static_cast<std::size_t>(std::max(scene.n, 0)), 1);
  for (std::size_t i = 0; i < vertices; ++i) {
    if (inv_mass_[i] != 1.0f) {
      ones_rows_[i / static_cast<std::size_t>(scene.n)] = 0;
    }
  }
  if (stride_ != scene.n) {
    inv_mass_rows_.assign(static_cast<std::size_t>(stride_ * scene.n), 0.0f);
    for (int r = 0; r < scene.n; ++r) {
      std::copy_n(inv_mass_.begin() + static_cast<std::ptrdiff_t>(r) * scene.n, scene.n,
                  inv_mass_rows_.begin() + r * stride_);
    }
  }
  unit_masses_ = std::all_of(inv_mass_.begin(), inv_mass_.end(), [](float w) { return w == 0.0f || w == 1.0f; });
  fused_collide_ = jacobi_.has_value() && scene.model == Model::Textbook && !scene.cull_collision &&
                   (scene.sphere.has_value() || scene.plane.has_value());
  if (scene.model == Model::Textbook && scene.compliance.any()) {
    lambda_.assign(order_.size(), 0.0f);
    if (jacobi_ && jacobi_->threads() > 1) {
      lambda_next_.assign(order_.size(), 0.0f);
    }
  }
  if (scene.sleeps()) {
    still_.assign(vertices, 0);
  }
}

int PbdKernel::threads() const {
  return jacobi_ ? jacobi_->threads() : sweep_ ? sweep_->threads() : 1;
}

void PbdKernel::count_integrated(std::size_t i) {
  if (scene_.sleeps()) {
    ++stats_.integrated_rows[i / static_cast<std::size_t>(scene_.n)];
    if (!stats_.step_rows.empty()) { // the textbook frame: the step under way is the next to report its iterations
      ++stats_.step_rows[stats_.iterations.size() * static_cast<std::size_t>(scene_.n) +
                         i / static_cast<std::size_t>(scene_.n)];
    }
  }
}

void PbdKernel::update_sleep(const Array& x0, const Array& y0, const Array& z0, const Array& x, const Array& y,
                             const Array& z, float h) {
  // Strictly below the threshold, so a NaN move (or a NaN threshold product) wakes.
  const float limit = scene_.sleep_speed * h;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const float moved = std::max({std::abs(x[i] - x0[i]), std::abs(y[i] - y0[i]), std::abs(z[i] - z0[i])});
    std::uint8_t& c = still_[static_cast<std::size_t>(i)];
    c = moved < limit ? static_cast<std::uint8_t>(std::min(c + 1, kMaxSleepSteps)) : std::uint8_t{0};
  }
}

void PbdKernel::frame(State& s) {
  if (s.n != scene_.n) {
    throw std::invalid_argument("PbdKernel: state is " + std::to_string(s.n) + "x" + std::to_string(s.n) +
                                ", kernel built for " + std::to_string(scene_.n));
  }
  stats_.iterations.clear();
  stats_.collided.clear();
  stats_.slept = 0;
  stats_.integrated_rows.assign(scene_.sleeps() ? static_cast<std::size_t>(scene_.n) : 0, 0);
  stats_.step_rows.assign(
      scene_.sleeps() && scene_.model == Model::Textbook ? static_cast<std::size_t>(scene_.n * scene_.substeps) : 0, 0);
  if (scene_.model == Model::Reference) {
    reference_frame(s);
    return;
  }
  const float h = scene_.dt / static_cast<float>(scene_.substeps);
  if (!lambda_.empty()) {
    alpha_ = compliance_per_step(scene_.compliance, h);
  }
  for (int k = 0; k < scene_.substeps; ++k) {
    textbook_step(s, h);
  }
}

float PbdKernel::largest_change(const Array& x, const Array& y, const Array& z) const {
  float m = 0.0f;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    m = std::max({m, std::abs(x[i] - savex_[i]), std::abs(y[i] - savey_[i]), std::abs(z[i] - savez_[i])});
  }
  return m; // a NaN change never ends the solve: max keeps m
}

bool PbdKernel::collision_needed() const {
  if (!scene_.cull_collision) {
    return true;
  }
  return textbook_collision_needed(scene_, px_.data(), py_.data(), pz_.data(), inv_mass_.data(), px_.size());
}

// The paper's frame with the constraints relaxed in place in this kernel's order
// (Jacobi here would be the reference itself: ReferenceKernel computes that).
void PbdKernel::reference_frame(State& s) {
  const float dt = scene_.dt;
  if (scene_.sleeps()) {
    startx_ = s.x;
    starty_ = s.y;
    startz_ = s.z;
  }
  const bool fast = sweep_.has_value() || jacobi_.has_value();
  if (fast && !scene_.sleeps()) {
    reference_update_vertices(s.x.data(), s.y.data(), s.z.data(), s.vx.data(), s.vy.data(), s.vz.data(), s.x.size(),
                              dt);
  } else {
    for (Eigen::Index i = 0; i < s.x.size(); ++i) {
      if (asleep(static_cast<std::size_t>(i))) {
        ++stats_.slept; // the update rule skipped: position and velocity stay as they are
        continue;
      }
      count_integrated(static_cast<std::size_t>(i));
      if ((s.x[i] * s.x[i] + s.y[i] * s.y[i]) + s.z[i] * s.z[i] > 1.0f) {
        s.vz[i] = s.vz[i] - dt;
      }
      s.x[i] = s.x[i] + dt * s.vx[i];
      s.y[i] = s.y[i] + dt * s.vy[i];
      s.z[i] = s.z[i] + dt * s.vz[i];
    }
  }
  const float bias = scene_.relaxation;
  const bool guard = scene_.zero_length_guard;
  const bool early_exit = scene_.tolerance > 0.0f;
  // Jacobi's sweep projects each row onto the sphere as it finishes it (not culled).
  const bool fused_sphere = jacobi_.has_value() && scene_.sphere.has_value() && !scene_.cull_collision;
  int run = 0;
  for (int it = 0; it < scene_.iterations; ++it) {
    ++run;
    if (early_exit) {
      savex_ = s.x;
      savey_ = s.y;
      savez_ = s.z;
    }
    // Jacobi sums every correction against the iteration-start state, as the
    // reference does; the in-place orders read the positions as they change.
    const bool jacobi = solver_ == Solver::Jacobi;
    if (jacobi && jacobi_) {
      JacobiSweep::Params sp;
      sp.rule = JacobiSweep::Rule::Reference;
      sp.rsqrt = scene_.rsqrt;
      sp.guard = guard;
      sp.scale = bias;
      std::function<void(int)> after_row;
      if (fused_sphere) {
        // The unit sphere of each finished row while it is in cache.
        after_row = [this](int r) {
          const std::ptrdiff_t i0 = static_cast<std::ptrdiff_t>(r) * scene_.n;
          reference_collide_vertices(dx_.data() + i0, dy_.data() + i0, dz_.data() + i0, scene_.n, scene_.rsqrt);
        };
      }
      jacobi_->run(s.x.data(), s.y.data(), s.z.data(), dx_.data(), dy_.data(), dz_.data(), sp, nullptr, after_row);
      s.x.swap(dx_);
      s.y.swap(dy_);
      s.z.swap(dz_);
    }
    Array x0, y0, z0;
    if (jacobi && !jacobi_) {
      x0 = s.x;
      y0 = s.y;
      z0 = s.z;
    }
    const Array& rx = jacobi ? x0 : s.x;
    const Array& ry = jacobi ? y0 : s.y;
    const Array& rz = jacobi ? z0 : s.z;
    if (!jacobi && sweep_) {
      InPlaceSweep::Params sp;
      sp.rule = InPlaceSweep::Rule::Reference;
      sp.rsqrt = scene_.rsqrt;
      sp.guard = guard;
      sp.scale = bias;
      sweep_->run(s.x.data(), s.y.data(), s.z.data(), sp);
    }
    const bool fused = jacobi ? jacobi_.has_value() : sweep_.has_value();
    for (const Constraint& c : fused ? std::span<const Constraint>{} : std::span{order_}) {
      const float ddx = rx[c.a] - rx[c.b];
      const float ddy = ry[c.a] - ry[c.b];
      const float ddz = rz[c.a] - rz[c.b];
      // The zero-length guard: an exact 1/sqrt of |d|^2 = 0 (a coincident pair, or
      // one so close that |d|^2 underflows) is inf, and d * f would be NaN or
      // inf. The paper's Quake rsqrt is finite there (rsqrt(0) ~ 2e19), so the
      // guard never fires with it and the paper's frame stays bit for bit.
      const float n2 = (ddx * ddx + ddy * ddy) + ddz * ddz;
      const float inv = rsqrt(scene_.rsqrt, n2);
      const float f = guard && !(n2 > 0.0f) && std::isinf(inv) ? 0.0f : (1.0f - c.rest * inv) * bias;
      s.x[c.a] = s.x[c.a] - ddx * f;
      s.y[c.a] = s.y[c.a] - ddy * f;
      s.z[c.a] = s.z[c.a] - ddz * f;
      s.x[c.b] = s.x[c.b] + ddx * f;
      s.y[c.b] = s.y[c.b] + ddy * f;
      s.z[c.b] = s.z[c.b] + ddz * f;
    }
    // The unit-sphere projection; culled, it runs only when some vertex would
    // move (its own predicate, so the result is the same).
    bool needed = scene_.sphere.has_value();
    if (needed && scene_.cull_collision) {
      needed = false;
      for (Eigen::Index i = 0; i < s.x.size() && !needed; ++i) {
        needed = !(rsqrt(scene_.rsqrt, (s.x[i] * s.x[i] + s.y[i] * s.y[i]) + s.z[i] * s.z[i]) < 1.0f);
      }
    }
    if (needed && fast) {
      if (!fused_sphere) {
        reference_collide_vertices(s.x.data(), s.y.data(), s.z.data(), s.x.size(), scene_.rsqrt);
      }
    } else if (needed) {
      for (Eigen::Index i = 0; i < s.x.size(); ++i) {
        const float sc = rsqrt(scene_.rsqrt, (s.x[i] * s.x[i] + s.y[i] * s.y[i]) + s.z[i] * s.z[i]);
        if (!(sc < 1.0f)) {
          s.x[i] = s.x[i] * sc;
          s.y[i] = s.y[i] * sc;
          s.z[i] = s.z[i] * sc;
        }
      }
    }
    stats_.collided.push_back(needed ? 1 : 0);
    if (early_exit && largest_change(s.x, s.y, s.z) < scene_.tolerance) {
      break;
    }
  }
  stats_.iterations.push_back(run);
  if (scene_.sleeps()) {
    update_sleep(startx_, starty_, startz_, s.x, s.y, s.z, dt);
  }
}

void PbdKernel::textbook_step(State& s, float h) {
  const float keep = static_cast<float>(1.0 - step_damping(scene_));
  const auto& g = scene_.gravity;
  const bool fast = sweep_.has_value() || jacobi_.has_value();
  const bool colliders = scene_.sphere.has_value() || scene_.plane.has_value();
  // The integration and the step's end inside the Jacobi sweeps (see FusedStep).
  const bool fuse =
      jacobi_ && jacobi_->threads() == 1 && !scene_.sleeps() && scene_.tolerance == 0.0f && scene_.iterations >= 1;
  fused_ = FusedStep{};
  if (fuse) {
    fused_.s = &s;
    fused_.h = h;
    fused_.inv_h = 1.0f / h;
    fused_.keep = keep;
    fused_.hg = {h * g[0], h * g[1], h * g[2]};
    fused_.integrate = true;
  }
  const bool fuse_finish = fuse && (!colliders || fused_collide_);
  if (fuse) {
    // integrated row by row in the first sweep
  } else if (padded()) {
    const std::ptrdiff_t n = scene_.n;
    for (std::ptrdiff_t r = 0; r < n; ++r) {
      integrate_vertices(s.x.data() + r * n, s.y.data() + r * n, s.z.data() + r * n, s.vx.data() + r * n,
                         s.vy.data() + r * n, s.vz.data() + r * n, px_.data() + r * stride_, py_.data() + r * stride_,
                         pz_.data() + r * stride_, masses(static_cast<int>(r), static_cast<int>(r) + 1), n,
                         {h * g[0], h * g[1], h * g[2]}, h, keep);
    }
  } else if (fast && !scene_.sleeps()) {
    integrate_vertices(s.x.data(), s.y.data(), s.z.data(), s.vx.data(), s.vy.data(), s.vz.data(), px_.data(),
                       py_.data(), pz_.data(), masses(0, scene_.n), s.x.size(), {h * g[0], h * g[1], h * g[2]}, h,
                       keep);
  } else {
    for (Eigen::Index i = 0; i < s.x.size(); ++i) {
      const bool pinned = inv_mass_[static_cast<std::size_t>(i)] == 0.0f;
      if (pinned || asleep(static_cast<std::size_t>(i))) {
        // Not integrated: the predicted position is the current one (the
        // velocity is recomputed from the positions at the step's end).
        stats_.slept += pinned ? 0 : 1;
        px_[i] = s.x[i];
        py_[i] = s.y[i];
        pz_[i] = s.z[i];
        continue;
      }
      count_integrated(static_cast<std::size_t>(i));
      s.vx[i] = (s.vx[i] + h * g[0]) * keep;
      s.vy[i] = (s.vy[i] + h * g[1]) * keep;
      s.vz[i] = (s.vz[i] + h * g[2]) * keep;
      px_[i] = s.x[i] + h * s.vx[i];
      py_[i] = s.y[i] + h * s.vy[i];
      pz_[i] = s.z[i] + h * s.vz[i];
    }
  }
  const bool early_exit = scene_.tolerance > 0.0f;
  const bool xpbd = !lambda_.empty();
  if (xpbd) {
    std::fill(lambda_.begin(), lambda_.end(), 0.0f); // a step's multipliers start from 0
    std::fill(lambda_next_.begin(), lambda_next_.end(), 0.0f);
  }
  int run = 0;
  bool collide_at_end = false;
  for (int it = 0; it < scene_.iterations; ++it) {
    ++run;
    if (early_exit) {
      savex_ = px_;
      savey_ = py_;
      savez_ = pz_;
    }
    if (solver_ == Solver::Jacobi) {
      fused_.finish = fuse_finish && it == scene_.iterations - 1;
      project_jacobi(scene_.relaxation, xpbd);
      fused_.integrate = false;
    } else {
      project_in_place(scene_.relaxation, xpbd);
    }
    const bool needed = colliders && collision_needed();
    // The last iteration's collision and the step's end in one pass (fast path,
    // no sleeping: its count reads the collided positions before the end).
    // An early exit after the last iteration changes nothing.
    if (needed && !fused_collide_ && fast && !scene_.sleeps() && !fuse_finish && it == scene_.iterations - 1) {
      collide_at_end = true;
    } else if (needed && !fused_collide_) {
      collide();
    }
    stats_.collided.push_back(needed ? 1 : 0);
    if (early_exit && !collide_at_end && largest_change(px_, py_, pz_) < scene_.tolerance) {
      break;
    }
  }
  stats_.iterations.push_back(run);
  if (scene_.sleeps()) {
    update_sleep(s.x, s.y, s.z, px_, py_, pz_, h);
  }
  const float inv_h = 1.0f / h;
  if (fuse_finish) {
    fused_ = FusedStep{};
    return; // the last sweep ended the step row by row
  }
  fused_ = FusedStep{};
  if (padded()) {
    // Row by row from the padded rows of p into the state.
    const std::ptrdiff_t n = scene_.n;
    for (std::ptrdiff_t r = 0; r < n; ++r) {
      float* p[3] = {px_.data() + r * stride_, py_.data() + r * stride_, pz_.data() + r * stride_};
      float* x[3] = {s.x.data() + r * n, s.y.data() + r * n, s.z.data() + r * n};
      float* v[3] = {s.vx.data() + r * n, s.vy.data() + r * n, s.vz.data() + r * n};
      if (collide_at_end) {
        const StepEnd end{x[0], x[1], x[2], v[0], v[1], v[2], inv_h};
        collide_vertices(p[0], p[1], p[2], masses(static_cast<int>(r), static_cast<int>(r) + 1), n,
                         scene_.sphere ? &*scene_.sphere : nullptr, scene_.plane ? &*scene_.plane : nullptr, &end);
      } else {
        finish_vertices(x[0], x[1], x[2], v[0], v[1], v[2], p[0], p[1], p[2], n, inv_h);
      }
    }
    return;
  }
  if (collide_at_end) {
    const StepEnd end{s.x.data(), s.y.data(), s.z.data(), s.vx.data(), s.vy.data(), s.vz.data(), inv_h};
    collide_vertices(px_.data(), py_.data(), pz_.data(), masses(0, scene_.n), px_.size(),
                     scene_.sphere ? &*scene_.sphere : nullptr, scene_.plane ? &*scene_.plane : nullptr, &end);
    return;
  }
  if (fast) {
    finish_vertices(s.x.data(), s.y.data(), s.z.data(), s.vx.data(), s.vy.data(), s.vz.data(), px_.data(), py_.data(),
                    pz_.data(), s.x.size(), inv_h);
    return;
  }
  for (Eigen::Index i = 0; i < s.x.size(); ++i) {
    s.vx[i] = (px_[i] - s.x[i]) * inv_h;
    s.vy[i] = (py_[i] - s.y[i]) * inv_h;
    s.vz[i] = (pz_[i] - s.z[i]) * inv_h;
    s.x[i] = px_[i];
    s.y[i] = py_[i];
    s.z[i] = pz_[i];
  }
}

namespace {

// The distance constraint's correction factor (1 - L/|d|) / (w_a + w_b); 0 for
// a coincident pair when the guard is on (with an exact 1/sqrt it would be
// 0 * inf = NaN), and 0 when both ends are pinned.
inline float correction(Rsqrt kind, bool guard, float n2, float rest, float wsum) {
  if (wsum == 0.0f || (guard && !(n2 > 0.0f))) {
    return 0.0f;
  }
  return (1.0f - rest * rsqrt(kind, n2)) / wsum;
}

// XPBD's correction factor for a constraint of compliance alpha~ = at > 0 and
// multiplier lambda: dlambda = -(C + at lambda) / (w_a + w_b + at) with
// C = |d| - L, applied as f d with f = -dlambda / |d|, that is
// f = (1 - (L - at lambda) / |d|) / (w_a + w_b + at); the caller adds -f |d|
// to lambda. 0 where correction() gives 0.
inline float correction_xpbd(Rsqrt kind, bool guard, float n2, float rest, float wsum, float at, float lambda,
                             float& length) {
  if (wsum == 0.0f || (guard && !(n2 > 0.0f))) {
    length = 0.0f;
    return 0.0f;
  }
  const float inv = rsqrt(kind, n2);
  length = n2 * inv;
  return (1.0f - (rest - at * lambda) * inv) / (wsum + at);
}

} // namespace

InPlaceSweep::Params PbdKernel::sweep_params(float scale, bool xpbd) {
  InPlaceSweep::Params sp;
  sp.rule = InPlaceSweep::Rule::Pbd;
  sp.rsqrt = scene_.rsqrt;
  sp.guard = scene_.zero_length_guard;
  sp.scale = scale;
  sp.w = inv_mass_.data();
  sp.unit_masses = unit_masses_;
  if (xpbd) {
    sp.alpha = alpha_.data();
    sp.lambda = lambda_.data();
  }
  return sp;
}

void PbdKernel::jacobi_sweep(float omega, bool xpbd) {
  JacobiSweep::Params sp = sweep_params(omega, xpbd);
  float* lambda_out = nullptr;
  if (xpbd) {
    lambda_out = lambda_next_.empty() ? lambda_.data() : lambda_next_.data();
  }
  const std::ptrdiff_t n = scene_.n;
  std::function<void(int)> after_row, before_row;
  if (fused_collide_ || fused_.finish) {
    // Each finished row while it is in cache: the collision (collide()'s loop),
    // then the step's end (textbook_step's last loop).
    after_row = [this, n](int r) {
      if (fused_collide_) {
        collide_rows(dx_.data(), dy_.data(), dz_.data(), r, r + 1);
      }
      if (fused_.finish) {
        const std::ptrdiff_t i0 = r * n;
        State& st = *fused_.s;
        finish_vertices(st.x.data() + i0, st.y.data() + i0, st.z.data() + i0, st.vx.data() + i0, st.vy.data() + i0,
                        st.vz.data() + i0, dx_.data() + i0, dy_.data() + i0, dz_.data() + i0, n, fused_.inv_h);
      }
    };
  }
  if (fused_.integrate) {
    // textbook_step's integration of the rows this sweep is about to read.
    before_row = [this, n](int r) {
      const int upto = std::min(scene_.n, r + 3);
      if (fused_.next_row >= upto) {
        return;
      }
      const std::ptrdiff_t i0 = fused_.next_row * n;
      State& st = *fused_.s;
      integrate_vertices(st.x.data() + i0, st.y.data() + i0, st.z.data() + i0, st.vx.data() + i0, st.vy.data() + i0,
                         st.vz.data() + i0, px_.data() + i0, py_.data() + i0, pz_.data() + i0, inv_mass_.data() + i0,
                         (upto - fused_.next_row) * n, fused_.hg, fused_.h, fused_.keep);
      fused_.next_row = upto;
    };
  }
  jacobi_->run(px_.data(), py_.data(), pz_.data(), dx_.data(), dy_.data(), dz_.data(), sp, lambda_out, after_row,
               before_row);
  px_.swap(dx_);
  py_.swap(dy_);
  pz_.swap(dz_);
  if (xpbd && !lambda_next_.empty()) {
    lambda_.swap(lambda_next_);
  }
}

float PbdKernel::factor(std::size_t k, const Constraint& c, float n2, float wsum, bool xpbd, float scale) {
  const float at = xpbd ? alpha_[static_cast<std::size_t>(c.family)] : 0.0f;
  if (at == 0.0f) {
    return scale * correction(scene_.rsqrt, scene_.zero_length_guard, n2, c.rest, wsum);
  }
  float length = 0.0f;
  const float f =
      scale * correction_xpbd(scene_.rsqrt, scene_.zero_length_guard, n2, c.rest, wsum, at, lambda_[k], length);
  lambda_[k] -= f * length;
  return f;
}

void PbdKernel::project_jacobi(float omega, bool xpbd) {
  if (jacobi_) {
    jacobi_sweep(omega, xpbd);
    return;
  }
  dx_.setZero();
  dy_.setZero();
  dz_.setZero();
  std::fill(count_.begin(), count_.end(), 0);
  // Each constraint's multiplier takes its whole dlambda; its ends move by the
  // averaged, relaxed corrections (Jacobi with averaging).
  for (std::size_t k = 0; k < order_.size(); ++k) {
    const Constraint& c = order_[k];
    const float wa = inv_mass_[static_cast<std::size_t>(c.a)];
    const float wb = inv_mass_[static_cast<std::size_t>(c.b)];
    const float ddx = px_[c.a] - px_[c.b];
    const float ddy = py_[c.a] - py_[c.b];
    const float ddz = pz_[c.a] - pz_[c.b];
    const float f = factor(k, c, (ddx * ddx + ddy * ddy) + ddz * ddz, wa + wb, xpbd, 1.0f);
    dx_[c.a] -= wa * f * ddx;
    dy_[c.a] -= wa * f * ddy;
    dz_[c.a] -= wa * f * ddz;
    dx_[c.b] += wb * f * ddx;
    dy_[c.b] += wb * f * ddy;
    dz_[c.b] += wb * f * ddz;
    ++count_[static_cast<std::size_t>(c.a)];
    ++count_[static_cast<std::size_t>(c.b)];
  }
  for (Eigen::Index i = 0; i < px_.size(); ++i) {
    const int k = count_[static_cast<std::size_t>(i)];
    if (k > 0) {
      const float scale = omega / static_cast<float>(k);
      px_[i] += scale * dx_[i];
      py_[i] += scale * dy_[i];
      pz_[i] += scale * dz_[i];
    }
  }
}

void PbdKernel::project_in_place(float stiffness, bool xpbd) {
  if (sweep_) {
    InPlaceSweep::Params sp = sweep_params(stiffness, xpbd);
    sp.ones = ones_rows_.data();
    if (padded()) {
      sp.stride = stride_;
      sp.w = inv_mass_rows_.data();
    }
    sweep_->run(px_.data(), py_.data(), pz_.data(), sp);
    return;
  }
  for (std::size_t k = 0; k < order_.size(); ++k) {
    const Constraint& c = order_[k];
    const float wa = inv_mass_[static_cast<std::size_t>(c.a)];
    const float wb = inv_mass_[static_cast<std::size_t>(c.b)];
    const float ddx = px_[c.a] - px_[c.b];
    const float ddy = py_[c.a] - py_[c.b];
    const float ddz = pz_[c.a] - pz_[c.b];
    const float f = factor(k, c, (ddx * ddx + ddy * ddy) + ddz * ddz, wa + wb, xpbd, stiffness);
    px_[c.a] -= wa * f * ddx;
    py_[c.a] -= wa * f * ddy;
    pz_[c.a] -= wa * f * ddz;
    px_[c.b] += wb * f * ddx;
    py_[c.b] += wb * f * ddy;
    pz_[c.b] += wb * f * ddz;
  }
}

const float* PbdKernel::masses(int r0, int r1) const {
  for (int r = r0; r < r1; ++r) {
    if (ones_rows_[static_cast<std::size_t>(r)] == 0) {
      return inv_mass_.data() + static_cast<std::ptrdiff_t>(r0) * scene_.n;
    }
  }
  return nullptr;
}

void PbdKernel::collide_rows(float* x, float* y, float* z, int r0, int r1) const {
  const std::ptrdiff_t i0 = static_cast<std::ptrdiff_t>(r0) * scene_.n;
  collide_vertices(x + i0, y + i0, z + i0, masses(r0, r1), static_cast<std::ptrdiff_t>(r1 - r0) * scene_.n,
                   scene_.sphere ? &*scene_.sphere : nullptr, scene_.plane ? &*scene_.plane : nullptr);
}

void PbdKernel::collide() {
  if (padded()) {
    for (int r = 0; r < scene_.n; ++r) {
      const std::ptrdiff_t i0 = static_cast<std::ptrdiff_t>(r) * stride_;
      collide_vertices(px_.data() + i0, py_.data() + i0, pz_.data() + i0, masses(r, r + 1), scene_.n,
                       scene_.sphere ? &*scene_.sphere : nullptr, scene_.plane ? &*scene_.plane : nullptr);
    }
    return;
  }
  if (sweep_ || jacobi_) {
    collide_rows(px_.data(), py_.data(), pz_.data(), 0, scene_.n);
    return;
  }
  for (Eigen::Index i = 0; i < px_.size(); ++i) {
    if (inv_mass_[static_cast<std::size_t>(i)] == 0.0f) {
      continue;
    }
    if (scene_.sphere) {
      const auto& sp = *scene_.sphere;
      const SphereContact c = sphere_contact(sp, px_[i], py_[i], pz_[i]);
      if (c.inside) {
        const float k = sp.radius / std::sqrt(c.d2);
        px_[i] = sp.center[0] + c.ex * k;
        py_[i] = sp.center[1] + c.ey * k;
        pz_[i] = sp.center[2] + c.ez * k;
      }
    }
    if (scene_.plane) {
      const auto& pl = *scene_.plane;
      const float depth = plane_depth(pl, px_[i], py_[i], pz_[i]);
      if (depth > 0.0f) {
        px_[i] += depth * pl.normal[0];
        py_[i] += depth * pl.normal[1];
        pz_[i] += depth * pl.normal[2];
      }
    }
  }
}

} // namespace clothsoc::kernel
