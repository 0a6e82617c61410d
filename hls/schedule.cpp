#include "hls/schedule.hpp"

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
  }
  return "?";
}

} // namespace clothsoc::hls
