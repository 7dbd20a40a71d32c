#include "sim/scenario.hpp"

namespace uavform {

const char* ToString(IntegratorKind k) {
  switch (k) {
    case IntegratorKind::kArkode: return "arkode";
    case IntegratorKind::kCvode: return "cvode";
  }
  return "unknown";
}

const char* ToString(Chi0Start c) {
  switch (c) {
    case Chi0Start::kFixed: return "fixed";
    case Chi0Start::kPrevious: return "previous";
  }
  return "unknown";
}

Environment Scenario::environment() const { return {IsaDensity_kgpm3(altitude_m), gravity_mps2}; }

GameWeights Scenario::scaled_weights() const {
  GameWeights g = weights;
  g.q_leader *= weight_scale;
  g.q_follower *= weight_scale;
  return g;
}

}  // namespace uavform
