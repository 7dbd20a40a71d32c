#pragma once
/// @file overlay_colors.hpp
/// Colours of everything the renderer draws but the UAVs, for a background:
/// text (ink), tick labels and notes (faint), grid lines, axis lines, and
/// the shadows' tint and opacity. On a light background these are dark
/// greys; on a dark one (image::IsDarkBackground) light greys at about the
/// same contrast, and the shadows darker.

#include <Eigen/Core>

#include "image/palette.hpp"

namespace uavform::render {

/// Pairs closer than the conflict distance: a red that reads on light and
/// dark backgrounds.
inline const Eigen::Vector3f kConflictColor{0.86f, 0.10f, 0.12f};

struct OverlayColors {
  Eigen::Vector3f ink, faint, grid, axis, shadow;
  float shadow_alpha = 0.22f;
};

inline OverlayColors OverlayColorsOn(const Eigen::Vector3f& background) {
  if (!image::IsDarkBackground(background)) {
    return {{0.12f, 0.12f, 0.14f}, {0.35f, 0.36f, 0.40f}, {0.80f, 0.82f, 0.86f}, {0.35f, 0.36f, 0.40f}, {0.1f, 0.1f, 0.12f}, 0.22f};
  }
  const Eigen::Vector3f white = Eigen::Vector3f::Ones();
  return {{0.94f, 0.94f, 0.96f},
          {0.74f, 0.76f, 0.80f},
          background + 0.25f * (white - background),
          background + 0.55f * (white - background),
          {0.0f, 0.0f, 0.0f},
          0.35f};
}

}  // namespace uavform::render
