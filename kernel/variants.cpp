#include "kernel/variants.hpp"

#include "kernel/grid.hpp"
#include "kernel/pbd.hpp"
#include "kernel/reference.hpp"

#include <stdexcept>

namespace clothsoc::kernel {

namespace {

class ReferenceVariant final : public ClothKernel {
public:
  ReferenceVariant(const Scene& scene, const RestLengths& rest, int threads) : kernel_(threads) {
    params_.dt = scene.dt;
    params_.iterations = scene.iterations;
    params_.bias = scene.relaxation;
    params_.rest = rest;
    params_.collide = scene.sphere.has_value();
    params_.cull = scene.cull_collision;
  }
  const std::string& name() const override { return name_; }
  void frame(State& s) override {
    kernel_.frame(s, params_);
    stats_.iterations = {params_.iterations};
    stats_.collided = kernel_.collided();
  }
  const FrameStats& last_stats() const override { return stats_; }

private:
  std::string name_ = "reference";
  ReferenceKernel kernel_;
  ReferenceParams params_;
  FrameStats stats_;
};

class PbdVariant final : public ClothKernel {
public:
  PbdVariant(std::string name, const Scene& scene, const RestLengths& rest, Solver solver, int threads)
      : name_(std::move(name)), kernel_(scene, rest, solver, PbdPath::Fast, threads) {}
  const std::string& name() const override { return name_; }
  void frame(State& s) override { kernel_.frame(s); }
  const FrameStats& last_stats() const override { return kernel_.last_stats(); }

private:
  std::string name_;
  PbdKernel kernel_;
};

// The fused reference kernel implements exactly the paper's frame: the update
// rule, the Quake rsqrt and a unit sphere at the origin.
bool is_paper_frame(const Scene& s) {
  const bool unit_sphere = !s.sphere || (s.sphere->radius == 1.0f && s.sphere->center == std::array{0.0f, 0.0f, 0.0f});
  return s.model == Model::Reference && s.rsqrt == Rsqrt::Quake1 && unit_sphere;
}

} // namespace

std::uint64_t FrameStats::collisions_skipped() const {
  std::uint64_t k = 0;
  for (std::uint8_t c : collided) {
    k += c == 0 ? 1 : 0;
  }
  return k;
}

const std::vector<KernelInfo>& kernel_list() {
  static const std::vector<KernelInfo> list{
      {"reference", "the paper's Jacobi order; bit-exact with the spec, vectorised and threaded (reference model)"},
      {"jacobi", "every constraint reads the step-start state; summed (reference) or averaged with relaxation"},
      {"gauss-seidel", "in place, in the fixed order of the six constraint passes"},
      {"colored-gs", "in place, in graph-coloured order (a colour's constraints share no vertex)"},
  };
  return list;
}

std::string default_kernel(const Scene& scene) {
  return scene.model == Model::Reference ? "reference" : to_string(scene.solver);
}

std::unique_ptr<ClothKernel> make_kernel(const std::string& name, const Scene& scene, const State& initial,
                                         int threads) {
  return make_kernel(name, scene, rest_lengths(initial), threads);
}

std::unique_ptr<ClothKernel> make_kernel(const std::string& name, const Scene& scene, const RestLengths& rest,
                                         int threads) {
  if (name == "reference") {
    // The fused kernel runs every iteration and integrates every vertex; an
    // early exit or sleeping takes the same Jacobi arithmetic one iteration at
    // a time (bit-identical, tested).
    if (is_paper_frame(scene) && scene.tolerance == 0.0f && !scene.sleeps()) {
      return std::make_unique<ReferenceVariant>(scene, rest, threads);
    }
    return std::make_unique<PbdVariant>(name, scene, rest, Solver::Jacobi, threads);
  }
  if (name == "jacobi") {
    return std::make_unique<PbdVariant>(name, scene, rest, Solver::Jacobi, threads);
  }
  if (name == "gauss-seidel") {
    return std::make_unique<PbdVariant>(name, scene, rest, Solver::GaussSeidel, threads);
  }
  if (name == "colored-gs") {
    return std::make_unique<PbdVariant>(name, scene, rest, Solver::ColoredGaussSeidel, threads);
  }
  check_kernel_name(name);
  throw std::logic_error("make_kernel: kernel '" + name + "' is listed but not built");
}

void check_kernel_name(const std::string& name) {
  std::string known;
  for (const KernelInfo& k : kernel_list()) {
    if (k.name == name) {
      return;
    }
    known += (known.empty() ? "" : ", ") + k.name;
  }
  throw std::invalid_argument("unknown kernel '" + name + "' (known: " + known + ")");
}

} // namespace clothsoc::kernel
