#include "sim/scenario.hpp"

namespace uavform {

Environment Scenario::environment() const { return {IsaDensity_kgpm3(altitude_m), gravity_mps2}; }

GameWeights Scenario::scaled_weights() const {
  GameWeights g = weights;
  g.q_leader *= weight_scale;
  g.q_follower *= weight_scale;
  return g;
}

}  // namespace uavform
