#pragma once
/// @file image_compare.hpp
/// Tolerant image comparison for snapshot tests and `uavform compare`.
/// A pixel passes when every channel differs by at most channel_tolerance;
/// the images match when at least min_pass_fraction of the pixels pass and
/// the mean absolute channel difference is at most max_mean_abs_diff.
/// Defaults: 3 levels, 99.9 %, 0.5 (llvmpipe differs by a few levels at
/// edges between CPUs; pygfx uses atol 3, three.js fails above 1 % of pixels).

#include <string>

#include "image/rgb_image.hpp"

namespace uavform::verify {

struct CompareTolerance {
  int channel_tolerance = 3;
  double min_pass_fraction = 0.999;
  double max_mean_abs_diff = 0.5;
};

/// A rectangle of pixels, half-open: x0 <= x < x1, y0 <= y < y1.
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
};

struct CompareResult {
  bool same_size = false;
  bool match = false;
  bool identical = false;
  double pass_fraction = 0;
  double mean_abs_diff = 0;
  int max_abs_diff = 0;
  PixelBox failing_box;  ///< the smallest box holding every pixel outside the tolerance (empty if none)
  /// "match: 99.9500 % of pixels within tolerance, mean |diff| 0.100, max |diff| 255"
  /// (MISMATCH when not a match; " (bit-identical)" appended when identical).
  std::string Describe() const;
  /// The figures alone: "99.9500 % of pixels within tolerance, mean |diff| 0.100, max |diff| 255".
  std::string Figures() const;
};

/// "a pixel passes within 3 levels per channel; an image matches with at
/// least 99.9 % passing pixels and a mean |diff| of at most 0.5".
std::string DescribeTolerance(const CompareTolerance& tol);

CompareResult CompareImages(const image::RgbImage& a, const image::RgbImage& b, const CompareTolerance& tol = {});

/// |a - b| per channel, amplified x10 and clipped; failing pixels are red on grey.
image::RgbImage DiffImage(const image::RgbImage& a, const image::RgbImage& b, const CompareTolerance& tol = {});

/// The pixels of img inside box (clipped to the image).
image::RgbImage Crop(const image::RgbImage& img, const PixelBox& box);

/// Where a report should look closer at two images of the same size: the
/// pixels outside the tolerance with 16 px around them (at least 64 x 64)
/// when that fits in a quarter of the image's width and height (at least
/// 64 px), else the window of that quarter size holding the most failing
/// pixels (the first, scanning rows top down, among equals). Empty when no
/// pixel fails, the sizes differ, or the region would be the whole image.
PixelBox FailureCloseUp(const image::RgbImage& a, const image::RgbImage& b, const CompareTolerance& tol = {});

}  // namespace uavform::verify
