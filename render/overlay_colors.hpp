#pragma once
/// @file overlay_colors.hpp
/// Colours of everything the renderer draws but the UAVs, for a background:
/// text (ink), tick labels and notes (faint), grid lines, axis lines, and
/// the shadows' tint and opacity. On a light background these are dark
/// greys; on a dark one (image::IsDarkBackground) light greys at about the
/// same contrast, and the shadows darker. Text (ink and faint) keeps WCAG
/// AA contrast, at least 4.5:1, on any background: where the greys above
/// would fall short (a mid-grey like #808080), ink goes to the grey of
/// 7:1 or as far as black or white allow, faint to the grey of 4.6:1
/// (a margin for the 8-bit levels drawn), and the conflict red of text to
/// the least darker or lighter red of 4.6:1.

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

#include "image/palette.hpp"

namespace uavform::render {

/// Pairs closer than the conflict distance: a red that reads on light and
/// dark backgrounds.
inline const Eigen::Vector3f kConflictColor{0.86f, 0.10f, 0.12f};

struct OverlayColors {
  Eigen::Vector3f ink, faint, grid, axis, shadow;
  float shadow_alpha = 0.22f;
  Eigen::Vector3f conflict_text = kConflictColor;  ///< the conflict red for text, legible on the background
};

/// WCAG 2 contrast ratio of two sRGB colours: (L1 + 0.05) / (L2 + 0.05), L1 the lighter.
inline double ContrastRatio(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const double la = image::RelativeLuminance(a), lb = image::RelativeLuminance(b);
  return (std::max(la, lb) + 0.05) / (std::min(la, lb) + 0.05);
}

/// `preferred` when it has `ratio` against the background, else the neutral
/// grey on the same side (darker on a light background) with that ratio,
/// or black or white when even they fall short.
inline Eigen::Vector3f TextColorWithContrast(const Eigen::Vector3f& preferred, const Eigen::Vector3f& background,
                                             double ratio) {
  if (ContrastRatio(preferred, background) >= ratio) return preferred;
  const bool dark_text = !image::IsDarkBackground(background);
  const double lb = image::RelativeLuminance(background);
  const double target = dark_text ? (lb + 0.05) / ratio - 0.05 : ratio * (lb + 0.05) - 0.05;  // luminance wanted
  if (dark_text ? target <= 0.0 : target >= 1.0) return Eigen::Vector3f::Constant(dark_text ? 0.0f : 1.0f);
  // The sRGB level of that luminance, rounded away from the background.
  const double v = target <= 0.0031308 ? 12.92 * target : 1.055 * std::pow(target, 1.0 / 2.4) - 0.055;
  const double level = dark_text ? std::floor(v * 255.0) / 255.0 : std::ceil(v * 255.0) / 255.0;
  return Eigen::Vector3f::Constant(static_cast<float>(level));
}

/// `color` when it has `ratio` against the background, else the least mix
/// of it toward black (on a light background) or white (on a dark one)
/// that has: a red stays a red, darker or lighter, where it can.
inline Eigen::Vector3f MixedForContrast(const Eigen::Vector3f& color, const Eigen::Vector3f& background, double ratio) {
  if (ContrastRatio(color, background) >= ratio) return color;
  const Eigen::Vector3f target = Eigen::Vector3f::Constant(image::IsDarkBackground(background) ? 1.0f : 0.0f);
  float lo = 0.0f, hi = 1.0f;  // black or white, at hi, is the most there is (4.58:1 at least)
  for (int i = 0; i < 24; ++i) {
    const float mid = 0.5f * (lo + hi);
    (ContrastRatio(color + mid * (target - color), background) >= ratio ? hi : lo) = mid;
  }
  return color + hi * (target - color);
}

inline OverlayColors OverlayColorsOn(const Eigen::Vector3f& background) {
  OverlayColors c;
  if (!image::IsDarkBackground(background)) {
    c = {{0.12f, 0.12f, 0.14f}, {0.35f, 0.36f, 0.40f}, {0.80f, 0.82f, 0.86f}, {0.35f, 0.36f, 0.40f}, {0.1f, 0.1f, 0.12f}, 0.22f};
  } else {
    const Eigen::Vector3f white = Eigen::Vector3f::Ones();
    c = {{0.94f, 0.94f, 0.96f},
         {0.74f, 0.76f, 0.80f},
         background + 0.25f * (white - background),
         background + 0.55f * (white - background),
         {0.0f, 0.0f, 0.0f},
         0.35f};
  }
  c.ink = TextColorWithContrast(c.ink, background, 7.0);
  c.faint = TextColorWithContrast(c.faint, background, 4.6);
  c.conflict_text = MixedForContrast(kConflictColor, background, 4.6);
  return c;
}

}  // namespace uavform::render
