// Fuzz harness: PNG files as `uavform compare` reads them (image::ReadPng,
// libpng with expansion of grey, palette, 16-bit and alpha to 8-bit RGB),
// then compared with themselves and made into a difference image.
//
// Promised: ReadPng throws image::ImageReadError (bad input) naming the file and libpng's
// reason (compare exits 2) and nothing else, whatever the bytes; an image
// it returns has width x height x 3 bytes.

#include <fcntl.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "fuzz_util.hpp"
#include "verify/image_compare.hpp"
#include "image/png_io.hpp"

namespace {

namespace fs = std::filesystem;

// This process's input file, under the fastest temporary directory there is,
// removed at exit. The path is never destroyed: the exit handler is
// registered while it is being made, so a static path would be destroyed
// before the handler runs, which then would remove nothing.
const fs::path& File() {
  static const fs::path& file = *new fs::path([] {
    std::error_code ec;
    const fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
    const fs::path f = base / ("uavform_fuzz_png_" + std::to_string(::getpid()) + ".png");
    std::atexit([] {
      std::error_code ignored;
      fs::remove(File(), ignored);
    });
    return f;
  }());
  return file;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fs::path& f = File();
  const int fd = ::open(f.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0 || ::write(fd, data, size) != static_cast<ssize_t>(size)) uavform::fuzz::Finding("cannot write " + f.string());
  ::close(fd);
  uavform::image::RgbImage img;
  try {
    img = uavform::image::ReadPng(f);
  } catch (const uavform::image::ImageReadError&) {
    return 0;  // the promised rejection: bad input, exit 2
  } catch (...) {
    uavform::fuzz::Finding("ReadPng threw something other than ImageReadError: " + uavform::fuzz::CurrentExceptionText());
  }
  if (img.width <= 0 || img.height <= 0 || img.rgb.size() != static_cast<size_t>(img.width) * img.height * 3) {
    uavform::fuzz::Finding("ReadPng returned " + std::to_string(img.width) + " x " + std::to_string(img.height) +
                           " with " + std::to_string(img.rgb.size()) + " bytes");
  }
  const uavform::verify::CompareResult r = uavform::verify::CompareImages(img, img);
  if (!r.match) uavform::fuzz::Finding("an image does not match itself: " + r.Describe());
  uavform::verify::DiffImage(img, img);
  return 0;
}
