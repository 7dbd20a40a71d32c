#include "verify/image_compare.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <tuple>
#include <vector>

namespace uavform::verify {

using image::RgbImage;
namespace {
// A close-up shows the failing pixels with this margin, at least this wide and high.
constexpr int kCloseUpMargin = 16, kCloseUpMinSide = 64;
}  // namespace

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
  PixelBox& box = r.failing_box;
  box = {a.width, a.height, 0, 0};
  for (size_t p = 0; p < pixels; ++p) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(int(a.rgb[3 * p + c]) - int(b.rgb[3 * p + c]));
      worst = std::max(worst, d);
      sum += d;
    }
    r.max_abs_diff = std::max(r.max_abs_diff, worst);
    if (worst <= tol.channel_tolerance) {
      ++pass;
    } else {
      const int x = static_cast<int>(p % a.width), y = static_cast<int>(p / a.width);
      box = {std::min(box.x0, x), std::min(box.y0, y), std::max(box.x1, x + 1), std::max(box.y1, y + 1)};
    }
  }
  if (box.empty()) box = {};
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

PixelBox FailureCloseUp(const RgbImage& a, const RgbImage& b, const CompareTolerance& tol) {
  if (a.width != b.width || a.height != b.height || a.rgb.size() != b.rgb.size() || a.rgb.empty()) return {};
  const int w = a.width, h = a.height;
  // sat(x, y): failing pixels in [0, x) x [0, y), row-major with stride w + 1.
  std::vector<uint32_t> sat(static_cast<size_t>(w + 1) * (h + 1), 0);
  PixelBox f{w, h, 0, 0};
  for (int y = 0; y < h; ++y) {
    uint32_t row = 0;
    for (int x = 0; x < w; ++x) {
      const size_t i = (static_cast<size_t>(y) * w + x) * 3;
      int worst = 0;
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(a.rgb[i + c]) - int(b.rgb[i + c])));
      if (worst > tol.channel_tolerance) {
        ++row;
        f = {std::min(f.x0, x), std::min(f.y0, y), std::max(f.x1, x + 1), std::max(f.y1, y + 1)};
      }
      sat[static_cast<size_t>(y + 1) * (w + 1) + x + 1] = sat[static_cast<size_t>(y) * (w + 1) + x + 1] + row;
    }
  }
  if (f.empty()) return {};
  const int zw = std::min(w, std::max(kCloseUpMinSide, w / 4)), zh = std::min(h, std::max(kCloseUpMinSide, h / 4));
  PixelBox z;
  if (f.width() + 2 * kCloseUpMargin <= zw && f.height() + 2 * kCloseUpMargin <= zh) {
    // Grow each side to at least kCloseUpMinSide around the centre, then shift it back inside.
    auto span = [](int lo, int hi, int size) {
      const int want = std::min(size, std::max(hi - lo + 2 * kCloseUpMargin, kCloseUpMinSide));
      const int start = std::clamp((lo + hi - want) / 2, 0, size - want);
      return std::make_pair(start, start + want);
    };
    std::tie(z.x0, z.x1) = span(f.x0, f.x1, w);
    std::tie(z.y0, z.y1) = span(f.y0, f.y1, h);
  } else {
    auto at = [&](int x, int y) { return sat[static_cast<size_t>(y) * (w + 1) + x]; };
    uint32_t best = 0;
    for (int y = 0; y + zh <= h; ++y) {
      for (int x = 0; x + zw <= w; ++x) {
        const uint32_t n = at(x + zw, y + zh) - at(x, y + zh) - at(x + zw, y) + at(x, y);
        if (n > best) best = n, z = {x, y, x + zw, y + zh};
      }
    }
  }
  if (z.width() >= w && z.height() >= h) return {};
  return z;
}

RgbImage Crop(const RgbImage& img, const PixelBox& box) {
  const int x0 = std::clamp(box.x0, 0, img.width), x1 = std::clamp(box.x1, x0, img.width);
  const int y0 = std::clamp(box.y0, 0, img.height), y1 = std::clamp(box.y1, y0, img.height);
  RgbImage c;
  c.width = x1 - x0;
  c.height = y1 - y0;
  c.rgb.reserve(static_cast<size_t>(c.width) * c.height * 3);
  for (int y = y0; y < y1; ++y) {
    const auto row = img.rgb.begin() + (static_cast<ptrdiff_t>(y) * img.width + x0) * 3;
    c.rgb.insert(c.rgb.end(), row, row + static_cast<ptrdiff_t>(c.width) * 3);
  }
  return c;
}

}  // namespace uavform::verify
