#include "hls/schedule.hpp"

#include <stdexcept>

namespace clothsoc::hls {

const char* phase_name(Phase p) {
  switch (p) {
  case Phase::Idle:
    return "idle";
  case Phase::Load:
    return "load";
  case Phase::Update:
    return "update";
  case Phase::Validate:
    return "validate";
  case Phase::Collision:
    return "collision";
  case Phase::Store:
    return "store";
  case Phase::Done:
    return "done";
  case Phase::Predict:
    return "predict";
  case Phase::Velocity:
    return "velocity";
  }
  return "?";
}

std::string build_refusal(const Schedule& s, bool sleep, bool approximately_timed) {
  if (sleep && !s.can_sleep()) {
    if (s.datapath().textbook) {
      return "variant " + s.name() +
             " has no sleeping hardware for the textbook frame: its predict and velocity are stages of the streamed "
             "pass, so skipping a vertex would save nothing: run the scene on a design that keeps the mesh on chip, "
             "without sleep_speed, or with --native";
    }
    return "variant " + s.name() +
           " has no sleeping hardware: its update is a stage of the streamed pass, so skipping it would save nothing";
  }
  if (s.streams() && approximately_timed) {
    return "the streaming variants are modelled loosely timed only: their read and write streams share one AXI "
           "master port here, which an approximately timed transfer holds for its whole duration";
  }
  return {};
}

std::string Schedule::datapath_refusal(const Datapath& d) const {
  if (!d.textbook) {
    return d.rsqrt == kernel::Rsqrt::Quake1 ? "" : "the paper's datapath computes the Quake rsqrt only";
  }
  return "the textbook datapath is not modelled for it";
}

void Schedule::set_datapath(const Datapath& d) {
  const std::string why = datapath_refusal(d);
  if (!why.empty()) {
    throw std::invalid_argument("design '" + name() + "' cannot run " + d.describe() + ": " + why);
  }
  datapath_ = d;
}

} // namespace clothsoc::hls
