#include "hls/datapath.hpp"

namespace clothsoc::hls {

Datapath Datapath::of(const kernel::Scene& s) {
  if (s.model == kernel::Model::Reference) {
    // The paper's frame: its collision hardware is there whether or not a frame
    // uses it (no collider is a run-time flag), its order its own; the scene's
    // checks refuse pins, planes, damping and compliance for this model.
    Datapath d = paper();
    d.rsqrt = s.rsqrt;
    return d;
  }
  Datapath d;
  d.textbook = true;
  d.rsqrt = s.rsqrt;
  d.sphere = s.sphere.has_value();
  d.order = s.solver;
  d.plane = s.plane.has_value();
  d.pins = !s.pinned.empty();
  d.damping = kernel::step_damping(s) != 0.0;
  d.compliance = s.compliance.any();
  d.multipliers = d.compliance && s.iterations > 1;
  d.substeps = static_cast<std::uint32_t>(s.substeps);
  return d;
}

Datapath Datapath::paper() {
  Datapath d;
  d.sphere = true;
  return d;
}

std::string Datapath::describe() const {
  if (!textbook) {
    return std::string("paper (the reference model, ") + kernel::to_string(rsqrt) + " rsqrt" +
           (sphere ? ", unit sphere)" : ", no collider)");
  }
  std::string s = "textbook: " + kernel::to_string(order) + ", " + kernel::to_string(rsqrt) + " rsqrt";
  s += sphere ? ", sphere" : "";
  s += plane ? ", plane" : "";
  s += pins ? ", pins" : "";
  s += damping ? ", damping" : "";
  s += compliance ? (multipliers ? ", XPBD (multipliers kept)" : ", XPBD") : "";
  s += ", " + std::to_string(substeps) + (substeps == 1 ? " substep" : " substeps");
  return s;
}

} // namespace clothsoc::hls
