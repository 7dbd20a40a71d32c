#pragma once
/// @file image_compare.hpp
/// Tolerant image comparison for snapshot tests and `uavform compare`.
/// A pixel passes when every channel differs by at most channel_tolerance;
/// the images match when at least min_pass_fraction of the pixels pass and
/// the mean absolute channel difference is at most max_mean_abs_diff.
/// Defaults: 3 levels, 99.9 %, 0.5 (llvmpipe differs by a few levels at
/// edges between CPUs; pygfx uses atol 3, three.js fails above 1 % of pixels).

#include <string>

#include "render/png_io.hpp"

namespace uavform::render {

struct CompareTolerance {
  int channel_tolerance = 3;
  double min_pass_fraction = 0.999;
  double max_mean_abs_diff = 0.5;
};

struct CompareResult {
  bool same_size = false;
  bool match = false;
  bool identical = false;
  double pass_fraction = 0;
  double mean_abs_diff = 0;
  int max_abs_diff = 0;
  /// "match: 99.9500 % of pixels within tolerance, mean |diff| 0.100, max |diff| 255"
  /// (MISMATCH when not a match; " (bit-identical)" appended when identical).
  std::string Describe() const;
  /// The figures alone: "99.9500 % of pixels within tolerance, mean |diff| 0.100, max |diff| 255".
  std::string Figures() const;
};

/// "a pixel passes within 3 levels per channel; an image matches with at
/// least 99.9 % passing pixels and a mean |diff| of at most 0.5".
std::string DescribeTolerance(const CompareTolerance& tol);

CompareResult CompareImages(const RgbImage& a, const RgbImage& b, const CompareTolerance& tol = {});

/// |a - b| per channel, amplified x10 and clipped; failing pixels are red on grey.
RgbImage DiffImage(const RgbImage& a, const RgbImage& b, const CompareTolerance& tol = {});

}  // namespace uavform::render
