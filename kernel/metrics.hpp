// Per-frame error metrics of a cloth state (fast-and-accurate.md, "Error
// metrics"): stretch per constraint family, collider penetration, energy,
// non-finite vertices, and the distance between two states; RunMetrics
// aggregates frames over a run. Everything is computed in double from the
// state's floats, so the metrics add no rounding of their own at fp32 scale.
#pragma once

#include "kernel/scene.hpp"
#include "kernel/state.hpp"
#include "kernel/topology.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace clothsoc::kernel {

// Relative stretch |l - l0| / l0 over the constraints of one family.
// Constraints whose current length is not finite are left out (the frame's
// non_finite count reports the vertices behind them); all zero when none is left.
struct StretchStats {
  std::size_t count = 0; // constraints measured
  double mean = 0.0;
  double p99 = 0.0; // nearest rank: the ceil(0.99 * count)-th smallest value
  double max = 0.0;
};

struct Energy {
  double kinetic = 0.0;   // sum of 0.5 * |v|^2 (unit mass per vertex)
  double potential = 0.0; // Reference: sum of z (gravity (0,0,-1)); Textbook: sum of -dot(gravity, p)
  double total = 0.0;     // kinetic + potential
};

struct FrameMetrics {
  std::array<StretchStats, kFamilies> stretch{}; // indexed by Family
  // Depth of the deepest vertex below a collider's surface (scene.sphere:
  // radius - distance to the centre; scene.plane: offset - dot(normal, p));
  // 0 and vertex -1 when no vertex is inside any collider.
  double penetration = 0.0;
  std::int64_t penetration_vertex = -1;
  Energy energy;
  // Vertices with a NaN or Inf in any of their six components, and the index of
  // the first one (-1 when there is none).
  std::size_t non_finite = 0;
  std::int64_t first_non_finite = -1;

  const StretchStats& of(Family f) const { return stretch[static_cast<std::size_t>(f)]; }
  double max_stretch() const; // the largest max over the three families
};

// Metrics of `state` against the scene's rest lengths (rest_lengths(make_grid(scene)))
// and colliders. Throws std::invalid_argument unless state is scene.n x scene.n.
FrameMetrics compute_metrics(const Scene& scene, const State& state);

class VertexTerms; // kernel/metrics.cpp: the per-vertex part of FrameMeter

// compute_metrics for the frames of one run, with the same results bit for bit:
// the rest lengths are computed once and the stretch buffers kept between
// frames, the p99 found from a sampled threshold and the values above it (the
// whole nth_element only when the sample misses), the families summed together.
// Why: a frame's metrics otherwise cost 20 times the reference kernel's frame at 1024x1024.
class FrameMeter {
public:
  explicit FrameMeter(const Scene& scene);
  FrameMetrics operator()(const State& state); // throws like compute_metrics

private:
  void stretch(const State& state, FrameMetrics& m, VertexTerms& vertices, double& kinetic, double& potential);

  Scene scene_;
  RestLengths rest_{};
  std::array<std::vector<double>, kFamilies> chunks_; // the stretch values being summed, per family
  std::array<std::vector<double>, kFamilies> tails_;  // the values at or above a sampled threshold
  std::array<std::vector<double>, kFamilies> values_; // every value, when the threshold missed the p99
  std::vector<double> sample_;
};

// The first vertex with a NaN or Inf in any of its six components, -1 when
// none: what compute_metrics reports as first_non_finite, read with a
// vectorised scan (about the cost of reading the state once) and no metric.
std::int64_t first_non_finite(const State& state);

// Signed distance of the state's nearest vertex from the colliders' surfaces
// (scene.sphere: |p - center| - radius; scene.plane: dot(normal, p) - offset),
// negative inside; a vertex with a NaN coordinate is passed over; +inf without
// a collider or a vertex. Unlike compute_metrics it checks no sizes: it reads
// x, y and z over the length of x.
// Why: penetration is clamped at 0, so only this tells how near a cloth came without touching.
double clearance(const Scene& scene, const State& state);

// Vertex position distance |p_a - p_b| over all vertices: the largest, and the
// root mean square (both NaN if a position is NaN; 0 for empty states).
struct Distance {
  double max = 0.0;
  double rms = 0.0;
};

// Throws std::invalid_argument when a and b differ in n or in size.
Distance distance(const State& a, const State& b);

// Aggregates the frames of a run, in order.
class RunMetrics {
public:
  void add(const FrameMetrics& frame);

  std::size_t frames() const { return frames_; }
  // Per family (index by Family) over the frames added so far; 0 before any frame.
  double max_stretch(Family f) const { return max_stretch_[idx(f)]; }                 // max of the frames' max
  double mean_max_stretch(Family f) const { return avg(sum_max_stretch_[idx(f)]); }   // time average of the max
  double mean_mean_stretch(Family f) const { return avg(sum_mean_stretch_[idx(f)]); } // average of the means
  double max_stretch() const; // the largest max_stretch(f) over the families
  // Over every constraint of every family: the time average of a frame's mean
  // stretch, and of a frame's largest stretch.
  double mean_stretch() const { return avg(sum_pooled_mean_); }
  double mean_max_stretch() const { return avg(sum_frame_max_); }
  double max_penetration() const { return max_penetration_; }
  // The largest relative growth of the total energy between consecutive frames,
  //   (E_k - E_{k-1}) / max(|E_{k-1}|, |E_ref|),
  // clamped at 0 (a run whose energy never grows, or of fewer than two frames,
  // gives 0). E_ref is the energy of the first frame added (the initial state),
  // or, when that one is not finite, of the first frame with a finite energy.
  // Why not |E_{k-1}| alone: the potential is measured from z = 0, an arbitrary
  // datum, so the total energy of a cloth hanging or draped around z = 0 passes
  // near 0 while nothing gains energy, and any change there is a huge ratio
  // (hundreds of % a frame); |E_ref| keeps the scale of the run's own energy.
  // Pairs with a non-finite energy are skipped (non_finite reports them); a
  // growth from a zero scale (E_{k-1} = E_ref = 0) to E_k > 0 counts as +Inf.
  double max_energy_growth() const { return max_energy_growth_; }
  // Sum of the frames' non-finite vertex counts; the first frame (0-based, in
  // add() order) with one and that frame's first such vertex, -1 when none.
  std::size_t non_finite_total() const { return non_finite_total_; }
  std::int64_t first_non_finite_frame() const { return first_non_finite_frame_; }
  std::int64_t first_non_finite_vertex() const { return first_non_finite_vertex_; }

private:
  static std::size_t idx(Family f) { return static_cast<std::size_t>(f); }
  double avg(double sum) const { return frames_ == 0 ? 0.0 : sum / static_cast<double>(frames_); }

  std::size_t frames_ = 0;
  std::array<double, kFamilies> max_stretch_{};
  std::array<double, kFamilies> sum_max_stretch_{};
  std::array<double, kFamilies> sum_mean_stretch_{};
  double sum_pooled_mean_ = 0.0, sum_frame_max_ = 0.0;
  double max_penetration_ = 0.0;
  double max_energy_growth_ = 0.0;
  double last_energy_ = 0.0;
  double reference_energy_ = 0.0; // E_ref of max_energy_growth()
  bool has_reference_energy_ = false;
  std::size_t non_finite_total_ = 0;
  std::int64_t first_non_finite_frame_ = -1;
  std::int64_t first_non_finite_vertex_ = -1;
};

} // namespace clothsoc::kernel
