#pragma once
// Flat test images for folder comparison and report tests.

#include <cstdint>
#include <filesystem>

#include "image/png_io.hpp"

namespace uavform::verify::test {
using ::uavform::image::RgbImage;
using ::uavform::image::WritePng;

struct Rgb {
  uint8_t r, g, b;
};

inline RgbImage FlatImage(int w, int h, Rgb c) {
  RgbImage img;
  img.width = w;
  img.height = h;
  img.rgb.resize(static_cast<size_t>(w) * h * 3);
  for (size_t p = 0; p < img.rgb.size(); p += 3) img.rgb[p] = c.r, img.rgb[p + 1] = c.g, img.rgb[p + 2] = c.b;
  return img;
}

/// Sets the w x h rectangle at (x, y) to c.
inline void FillRect(RgbImage& img, int x, int y, int w, int h, Rgb c) {
  for (int j = y; j < y + h; ++j) {
    for (int i = x; i < x + w; ++i) {
      uint8_t* p = &img.rgb[(static_cast<size_t>(j) * img.width + i) * 3];
      p[0] = c.r, p[1] = c.g, p[2] = c.b;
    }
  }
}

/// WritePng, creating the folders first.
inline void Put(const std::filesystem::path& path, const RgbImage& img) {
  std::filesystem::create_directories(path.parent_path());
  WritePng(path, img);
}

}  // namespace uavform::verify::test
