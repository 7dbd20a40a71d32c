#pragma once
/// @file rgb_image.hpp
/// An 8-bit sRGB image in memory, the currency between the renderer (which
/// reads frames back into one), PNG files (png_io.hpp) and image checking
/// (verify/). GL-free.

#include <cstdint>
#include <vector>

namespace uavform::image {

/// width x height pixels, rows top down, 3 bytes (R, G, B) per pixel:
/// pixel (x, y) starts at rgb[(y * width + x) * 3].
struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

}  // namespace uavform::image
