#include "render/image_compare.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace uavform::render {

std::string CompareResult::Figures() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.4f %% of pixels within tolerance, mean |diff| %.3f, max |diff| %d",
                100.0 * pass_fraction, mean_abs_diff, max_abs_diff);
  return buf;
}

std::string CompareResult::Describe() const {
  if (!same_size) return "images differ in size";
  return std::string(match ? "match" : "MISMATCH") + ": " + Figures() + (identical ? " (bit-identical)" : "");
}

std::string DescribeTolerance(const CompareTolerance& tol) {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "a pixel passes within %d levels per channel; an image matches with at least %g %% passing pixels "
                "and a mean |diff| of at most %g",
                tol.channel_tolerance, 100.0 * tol.min_pass_fraction, tol.max_mean_abs_diff);
  return buf;
}

CompareResult CompareImages(const RgbImage& a, const RgbImage& b, const CompareTolerance& tol) {
  CompareResult r;
  r.same_size = a.width == b.width && a.height == b.height && a.rgb.size() == b.rgb.size();
  if (!r.same_size || a.rgb.empty()) return r;
  const size_t pixels = a.rgb.size() / 3;
  size_t pass = 0;
  double sum = 0;
  for (size_t p = 0; p < pixels; ++p) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(int(a.rgb[3 * p + c]) - int(b.rgb[3 * p + c]));
      worst = std::max(worst, d);
      sum += d;
    }
    r.max_abs_diff = std::max(r.max_abs_diff, worst);
    pass += worst <= tol.channel_tolerance;
  }
  r.pass_fraction = static_cast<double>(pass) / pixels;
  r.mean_abs_diff = sum / (3.0 * pixels);
  r.identical = r.max_abs_diff == 0;
  r.match = r.pass_fraction >= tol.min_pass_fraction && r.mean_abs_diff <= tol.max_mean_abs_diff;
  return r;
}

RgbImage DiffImage(const RgbImage& a, const RgbImage& b, const CompareTolerance& tol) {
  RgbImage d;
  d.width = std::min(a.width, b.width);
  d.height = std::min(a.height, b.height);
  d.rgb.assign(static_cast<size_t>(d.width) * d.height * 3, 0);
  for (int y = 0; y < d.height; ++y) {
    for (int x = 0; x < d.width; ++x) {
      const size_t ia = (static_cast<size_t>(y) * a.width + x) * 3, ib = (static_cast<size_t>(y) * b.width + x) * 3;
      const size_t id = (static_cast<size_t>(y) * d.width + x) * 3;
      int worst = 0;
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(a.rgb[ia + c]) - int(b.rgb[ib + c])));
      const uint8_t grey = static_cast<uint8_t>(std::min(255, 40 + worst * 10));
      if (worst > tol.channel_tolerance) {
        d.rgb[id] = 255, d.rgb[id + 1] = 0, d.rgb[id + 2] = 0;
      } else {
        d.rgb[id] = d.rgb[id + 1] = d.rgb[id + 2] = grey;
      }
    }
  }
  return d;
}

}  // namespace uavform::render
