#pragma once
/// @file png_io.hpp
/// PNG files through libpng: 8-bit RGB write (atomic: temporary file, then
/// rename) and 8-bit RGB/RGBA/grey read (converted to RGB).

#include <cstdint>
#include <filesystem>
#include <vector>

namespace uavform::render {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  ///< top-down rows, 3 bytes per pixel
};

struct PngOptions {
  int zlib_level = 1;  ///< 0..9; 1 is several times faster than 6 for 10-20 % more bytes
  bool filter_up = true;  ///< PNG_FILTER_UP only (fast); false lets libpng choose adaptively
};

/// Throws std::runtime_error naming the file and libpng's or the system's reason.
void WritePng(const std::filesystem::path& path, const RgbImage& img, const PngOptions& opt = {});
RgbImage ReadPng(const std::filesystem::path& path);

}  // namespace uavform::render
