#pragma once
// Helpers shared by the simulator tests.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sim/scene_file.hpp"

namespace uavform::test {

inline std::string SourcePath(const std::string& rel) { return std::string(UAVFORM_SOURCE_DIR) + "/" + rel; }

inline Scenario PaperScene() { return LoadSceneFile(SourcePath("scenes/paper_hexagon.toml")); }

/// The paper's initial positions (Section 5, signs per paper-notes section 1).
inline std::vector<Eigen::Vector3d> PaperPositions() {
  return {{38.38, 21.82, 512.38}, {25.56, 17.20, 493.64}, {29.06, 7.90, 484.28}, {4.22, 19.70, 509.82},
          {-16.00, 4.92, 486.92}, {-5.12, 38.98, 532.92}, {-4.04, -10.42, 528.44}};
}
inline std::vector<Eigen::Vector3d> PaperSlots() {
  return {{30, 0, 0}, {20, 20, 0}, {-20, -20, 0}, {-30, 0, 0}, {-20, 20, 0}, {20, -20, 0}};
}

}  // namespace uavform::test
