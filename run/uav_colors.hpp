#pragma once
/// @file uav_colors.hpp
/// UAV colours shared by the renderer and the figures: the leader is near
/// black; followers take a qualitative palette (Tableau 10) in the order they
/// first appear in trajectory.csv, skipping the leader, so a UAV keeps its
/// colour across views, frames and figures of one run.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "run/run_data.hpp"

namespace uavform::run {

inline constexpr std::array<std::array<float, 3>, 10> kFollowerPalette{{
    {0.122f, 0.467f, 0.706f}, {1.000f, 0.498f, 0.055f}, {0.173f, 0.627f, 0.173f}, {0.839f, 0.153f, 0.157f},
    {0.580f, 0.404f, 0.741f}, {0.549f, 0.337f, 0.294f}, {0.890f, 0.467f, 0.761f}, {0.498f, 0.498f, 0.498f},
    {0.737f, 0.741f, 0.133f}, {0.090f, 0.745f, 0.812f},
}};
inline constexpr std::array<float, 3> kLeaderColor{0.13f, 0.13f, 0.15f};

/// Colour of follower number k (0-based, leader excluded).
inline Eigen::Vector3f FollowerColor(int k) {
  const auto& c = kFollowerPalette[static_cast<size_t>(k) % kFollowerPalette.size()];
  return {c[0], c[1], c[2]};
}

/// Colour of every UAV of a run, in run.uavs order.
inline std::vector<Eigen::Vector3f> UavColors(const RunData& run) {
  std::vector<Eigen::Vector3f> c;
  int k = 0;
  for (const auto& u : run.uavs) {
    c.push_back(u.leader ? Eigen::Vector3f(kLeaderColor[0], kLeaderColor[1], kLeaderColor[2]) : FollowerColor(k++));
  }
  return c;
}

}  // namespace uavform::run
