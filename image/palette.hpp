#pragma once
/// @file palette.hpp
/// UAV colours shared by the renderer and the figures: the leader is near
/// black (near white on a dark background); followers take a qualitative
/// palette (Tableau 10) in the order they first appear in trajectory.csv,
/// skipping the leader, so a UAV keeps its colour across views, frames and
/// figures of one run. Whether a background is dark is decided by its WCAG
/// relative luminance.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <vector>


namespace uavform::image {

inline constexpr std::array<std::array<float, 3>, 10> kFollowerPalette{{
    {0.122f, 0.467f, 0.706f}, {1.000f, 0.498f, 0.055f}, {0.173f, 0.627f, 0.173f}, {0.839f, 0.153f, 0.157f},
    {0.580f, 0.404f, 0.741f}, {0.549f, 0.337f, 0.294f}, {0.890f, 0.467f, 0.761f}, {0.498f, 0.498f, 0.498f},
    {0.737f, 0.741f, 0.133f}, {0.090f, 0.745f, 0.812f},
}};
inline constexpr std::array<float, 3> kLeaderColor{0.13f, 0.13f, 0.15f};
inline constexpr std::array<float, 3> kLeaderColorOnDark{0.92f, 0.92f, 0.94f};

/// WCAG 2 relative luminance of an sRGB colour with channels in [0, 1].
inline double RelativeLuminance(const Eigen::Vector3f& srgb) {
  auto lin = [](float v) { return v <= 0.04045f ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); };
  return 0.2126 * lin(srgb.x()) + 0.7152 * lin(srgb.y()) + 0.0722 * lin(srgb.z());
}

/// True when light text contrasts more with the background than dark text:
/// below a relative luminance of 0.179, where black and white give the same
/// WCAG contrast ratio ((L + 0.05) / 0.05 = 1.05 / (L + 0.05)).
inline bool IsDarkBackground(const Eigen::Vector3f& background) { return RelativeLuminance(background) < 0.179; }

/// Colour of follower number k (0-based, leader excluded).
inline Eigen::Vector3f FollowerColor(int k) {
  const auto& c = kFollowerPalette[static_cast<size_t>(k) % kFollowerPalette.size()];
  return {c[0], c[1], c[2]};
}

/// The leader's colour on a background: near black, or near white on a dark one.
inline Eigen::Vector3f LeaderColor(const Eigen::Vector3f& background = Eigen::Vector3f::Ones()) {
  const auto& c = IsDarkBackground(background) ? kLeaderColorOnDark : kLeaderColor;
  return {c[0], c[1], c[2]};
}

/// Colour of every UAV of a run, in the order of the run's UAVs (leader[u]:
/// UAV u leads), on a background (white for the figures).
inline std::vector<Eigen::Vector3f> UavColors(const std::vector<bool>& leader,
                                              const Eigen::Vector3f& background = Eigen::Vector3f::Ones()) {
  std::vector<Eigen::Vector3f> c;
  int k = 0;
  for (const bool l : leader) c.push_back(l ? LeaderColor(background) : FollowerColor(k++));
  return c;
}

}  // namespace uavform::image
