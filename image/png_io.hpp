#pragma once
/// @file png_io.hpp
/// PNG files through libpng: 8-bit RGB write (atomic: temporary file, then
/// rename) and 8-bit RGB/RGBA/grey read (converted to RGB).

#include <filesystem>

#include "image/rgb_image.hpp"
#include "io/bad_input.hpp"

namespace uavform::image {

/// An image (or a folder of images) that cannot be read: bad input, exit 2.
/// what() names the file and the reason.
class ImageReadError : public BadInput {
 public:
  using BadInput::BadInput;
};

/// The PNG row filter. Rendered frames (flat colours, thin lines, text)
/// compress best unfiltered: at zlib level 1 a 1280 x 720 paper frame is
/// 81.5 kB in 4.4 ms unfiltered, 96.8 kB in 5.8 ms with the up filter and
/// 94.5 kB in 8.7 ms with Paeth (bench BM_EncodePng).
enum class PngFilter { kNone, kUp, kAdaptive };

struct PngOptions {
  int zlib_level = 1;                   ///< 0..9; 1 is several times faster than 6 for 10-20 % more bytes
  PngFilter filter = PngFilter::kNone;  ///< kAdaptive lets libpng choose per row (slow; used for stills)
};

/// Throws std::runtime_error naming the file and libpng's or the system's reason.
void WritePng(const std::filesystem::path& path, const RgbImage& img, const PngOptions& opt = {});
/// Reads any PNG as 8-bit RGB (grey, palette, 16-bit and alpha converted).
/// Throws ImageReadError naming the file and the reason, and allocates
/// no more than the file can describe: the image at most 1032 decoded bytes
/// per byte of its IDAT chunks (deflate's largest ratio) and 1 GiB of RGB
/// (358 million pixels), held only as its rows decode (an interlaced image
/// needs all of it at once). Ancillary chunks other than tRNS are skipped
/// unread, so no chunk is allocated at its declared length. The chunks after the image are read too: a
/// file without IEND, or with a critical chunk's CRC wrong, is refused.
RgbImage ReadPng(const std::filesystem::path& path);

}  // namespace uavform::image
