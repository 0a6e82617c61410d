// P processing elements like pipelined's, each owning a strip of N/P rows (its
// own five banks per coordinate). Within a colour the constraints are
// independent, so the PEs project the constraints inside their strips in
// parallel (the colour's strip loop lasts as long as the fullest strip), then
// PE 0 projects the constraints that cross a strip boundary (the seam loop),
// which touch two strips' memories. The order inside a colour does not change
// the result, so the functional kernel is colored-gs's.
#include "hls/library.hpp"
#include "hls/variants/pipelined.hpp"

#include "kernel/pbd.hpp"

#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <utility>

namespace clothsoc::hls {

namespace {

class MultiPeVariant final : public PipelinedVariant {
public:
  MultiPeVariant(unsigned pes, const OperatorTable& ops) : PipelinedVariant(ops), pes_(pes) {}

  std::vector<BufferSpec> buffers(std::uint32_t max_n) const override {
    return library::coordinate_buffers(max_n, 5 * pes_);
  }

protected:
  unsigned elements() const override { return pes_; }
  LoopSpec update(std::uint32_t n) const override {
    LoopSpec l = PipelinedVariant::update(n);
    l.trips = (l.trips + pes_ - 1) / pes_; // each PE updates its strip
    l.copies = pes_;
    return l;
  }
  std::uint64_t awake_trips(std::uint32_t n, const FrameWork& work) const override {
    return fullest(n, [&](std::uint32_t r) { return work.integrated(n, r, r + 1); });
  }
  std::uint64_t textbook_awake_trips(std::uint32_t n, const FrameWork& work, std::uint32_t step) const override {
    return fullest(n, [&](std::uint32_t r) { return work.integrated_in_step(step, n, r, r + 1); });
  }
  std::vector<LoopSpec> iteration(std::uint32_t n) const override {
    const auto& [strips, seams] = counts(n);
    std::vector<LoopSpec> loops;
    const LoopSpec pe = relax_loop();
    for (std::size_t c = 0; c < strips.size(); ++c) {
      LoopSpec l = pe;
      l.name = "validate.relax" + std::to_string(c + 1);
      l.trips = strips[c];
      l.copies = pes_;
      loops.push_back(l);
      LoopSpec m = pe; // on PE 0: the same hardware
      m.name = "validate.seam" + std::to_string(c + 1);
      m.role = LoopRole::Seam;
      m.trips = seams[c];
      m.copies = pes_;
      loops.push_back(m);
    }
    return loops;
  }

private:
  // Each PE walks its own strip's list; the loop lasts as long as the fullest
  // (`awake`: a row's awake vertices; the strips of counts()).
  template <typename Awake> std::uint64_t fullest(std::uint32_t n, Awake awake) const {
    std::vector<std::uint64_t> per(pes_, 0);
    for (std::uint32_t r = 0; r < n; ++r) {
      per[std::uint64_t{r} * pes_ / n] += awake(r);
    }
    return *std::max_element(per.begin(), per.end());
  }

  using Counts = std::pair<std::vector<std::uint64_t>, std::vector<std::uint64_t>>;
  // Per colour: the most constraints inside one strip, and the constraints across strips.
  const Counts& counts(std::uint32_t n) const {
    auto it = counts_.find(n);
    if (it == counts_.end()) {
      const auto cs = clothsoc::kernel::grid_constraints(static_cast<int>(n), clothsoc::kernel::RestLengths{1, 2, 1});
      int colors = 0;
      const auto color = clothsoc::kernel::color_constraints(cs, static_cast<int>(n * n), &colors);
      std::vector<std::vector<std::uint64_t>> per(static_cast<std::size_t>(colors),
                                                  std::vector<std::uint64_t>(pes_, 0));
      std::vector<std::uint64_t> seams(static_cast<std::size_t>(colors), 0);
      const auto strip = [&](std::int32_t v) {
        return static_cast<std::uint64_t>(v / static_cast<std::int32_t>(n)) * pes_ / n;
      };
      for (std::size_t k = 0; k < cs.size(); ++k) {
        const auto c = static_cast<std::size_t>(color[k]);
        const std::uint64_t sa = strip(cs[k].a);
        if (sa == strip(cs[k].b)) {
          ++per[c][sa];
        } else {
          ++seams[c];
        }
      }
      std::vector<std::uint64_t> most;
      for (const auto& p : per) {
        most.push_back(*std::max_element(p.begin(), p.end()));
      }
      it = counts_.emplace(n, Counts{std::move(most), std::move(seams)}).first;
    }
    return it->second;
  }

  unsigned pes_;
  mutable std::map<std::uint32_t, Counts> counts_;
};

} // namespace

std::unique_ptr<TimedVariant> make_multi_pe(unsigned pes, const OperatorTable& ops) {
  return std::make_unique<MultiPeVariant>(pes, ops);
}

} // namespace clothsoc::hls
