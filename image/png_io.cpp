#include "image/png_io.hpp"

#include "io/atomic_write.hpp"
#include "io/read_file.hpp"

#include <png.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

namespace uavform::image {
namespace {

// Bounds of ReadPng (see there).
constexpr unsigned long long kDeflateMaxRatio = 1032;
constexpr unsigned long long kRawSlackBytes = 64ULL << 10;
constexpr unsigned long long kMaxRgbBytes = 1ULL << 30;

struct FileCloser {
  void operator()(FILE* f) const { std::fclose(f); }
};

// libpng reports errors through a callback that must not return; throwing a
// C++ exception through libpng's C frames is what its documentation allows
// for C++ callers, and the owners below release everything on unwinding.
[[noreturn]] void PngError(png_structp png, png_const_charp msg) {
  const auto* where = static_cast<const std::string*>(png_get_error_ptr(png));
  throw std::runtime_error(*where + ": libpng: " + msg);
}
// The same for reading, where libpng's complaint is about the file.
[[noreturn]] void PngReadError(png_structp png, png_const_charp msg) {
  const auto* where = static_cast<const std::string*>(png_get_error_ptr(png));
  throw ImageReadError(*where + ": libpng: " + msg);
}
void PngWarning(png_structp, png_const_charp) {}

// Where WritePng's bytes go: libpng's own writer says only "Write Error"
// when fwrite fails, so this one keeps the system's reason (a full disk).
struct PngSink {
  FILE* file;
  const std::string* where;
  const std::filesystem::path* path;
};
void PngWrite(png_structp png, png_bytep data, png_size_t n) {
  const auto* sink = static_cast<const PngSink*>(png_get_io_ptr(png));
  if (std::fwrite(data, 1, n, sink->file) != n) {
    throw std::runtime_error(*sink->where + ": cannot write " + sink->path->string() + ": " + std::strerror(errno));
  }
}
void PngFlush(png_structp) {}

// Where ReadPng's bytes come from: libpng's own reader says only "Read
// Error" for a short read, so this one says how far the file went, or the
// system's reason.
struct PngSource {
  FILE* file;
  const std::string* where;
  size_t read = 0;
};
void PngRead(png_structp png, png_bytep data, png_size_t n) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  const size_t got = std::fread(data, 1, n, src->file);
  src->read += got;
  if (got == n) return;
  if (std::ferror(src->file)) throw ImageReadError(*src->where + ": cannot read: " + std::strerror(errno));
  throw ImageReadError(*src->where + ": the file ends after " + std::to_string(src->read) +
                           " bytes, before the PNG does (cut short, or not a PNG file)");
}

// The bytes of image data (the IDAT chunks) in a PNG, from its chunk headers
// alone: what the image can decompress from. A file padded after IEND, or a
// sparse one, is large without holding more image. Reads on from the
// signature through the stdio buffer (skipping small chunks by reading,
// large ones by seeking) and stops at IEND, at the first chunk after the
// IDAT run (the IDATs are consecutive), at a type that is not four letters
// or at the file's end (libpng then says what is wrong). An IDAT cut short
// counts only the bytes the file has. The file is left at its start.
unsigned long long IdatBytes(FILE* f, unsigned long long file_bytes) {
  unsigned long long idat = 0;
  unsigned long long at = 8;  // after the signature
  bool in_idat_run = false;
  unsigned char header[8];
  char scratch[4096];
  auto letter = [](unsigned char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); };
  if (std::fseek(f, 8, SEEK_SET) != 0) return 0;
  while (at + 12 <= file_bytes && std::fread(header, 1, sizeof header, f) == sizeof header) {
    const unsigned long long length = (static_cast<unsigned long long>(header[0]) << 24) | (header[1] << 16) |
                                      (header[2] << 8) | header[3];
    if (length > 0x7fffffffULL || !letter(header[4]) || !letter(header[5]) || !letter(header[6]) || !letter(header[7])) break;
    const bool is_idat = std::memcmp(header + 4, "IDAT", 4) == 0;
    if (is_idat) {
      idat += std::min(length, file_bytes - at - 8);
    } else if (in_idat_run || std::memcmp(header + 4, "IEND", 4) == 0) {
      break;
    }
    in_idat_run = is_idat;
    at += 12 + length;
    unsigned long long skip = length + 4;  // the data and the CRC
    if (skip > sizeof scratch) {
      if (at > file_bytes || std::fseek(f, static_cast<long>(at), SEEK_SET) != 0) break;
    } else if (std::fread(scratch, 1, skip, f) != skip) {
      break;
    }
  }
  std::rewind(f);
  return idat;
}


}  // namespace

void WritePng(const std::filesystem::path& path, const RgbImage& img, const PngOptions& opt) {
  const std::string where = "WritePng(" + path.string() + ")";
  io::WriteAtomically(path, where, [&](const std::filesystem::path& tmp) {
    std::unique_ptr<FILE, FileCloser> f(std::fopen(tmp.c_str(), "wb"));
    if (!f) throw std::runtime_error(where + ": cannot open " + tmp.string() + ": " + std::strerror(errno));
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, const_cast<std::string*>(&where), PngError, PngWarning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    struct Guard {
      png_structp* p;
      png_infop* i;
      ~Guard() { png_destroy_write_struct(p, i); }
    } guard{&png, &info};
    if (!png || !info) throw std::runtime_error(where + ": out of memory");
    PngSink sink{f.get(), &where, &path};
    png_set_write_fn(png, &sink, PngWrite, PngFlush);
    png_set_compression_level(png, opt.zlib_level);
    png_set_filter(png, 0, opt.filter == PngFilter::kNone ? PNG_FILTER_NONE
                           : opt.filter == PngFilter::kUp ? PNG_FILTER_UP
                                                          : PNG_ALL_FILTERS);
    png_set_IHDR(png, info, img.width, img.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < img.height; ++y) {
      png_write_row(png, img.rgb.data() + static_cast<size_t>(y) * img.width * 3);
    }
    png_write_end(png, nullptr);
    if (std::fflush(f.get()) != 0 || std::ferror(f.get())) {
      throw std::runtime_error(where + ": cannot write " + path.string() + ": " + std::strerror(errno));
    }
  });
}

namespace {

// libpng's read and info structures, with one owner.
class PngReader {
 public:
  explicit PngReader(const std::string& where)
      : png_(png_create_read_struct(PNG_LIBPNG_VER_STRING, const_cast<std::string*>(&where), PngReadError, PngWarning)),
        info_(png_ ? png_create_info_struct(png_) : nullptr) {
    if (!png_ || !info_) throw ImageReadError(where + ": out of memory");
  }
  ~PngReader() { png_destroy_read_struct(&png_, &info_, nullptr); }
  PngReader(const PngReader&) = delete;
  PngReader& operator=(const PngReader&) = delete;
  png_structp png() const { return png_; }
  png_infop info() const { return info_; }

 private:
  png_structp png_;
  png_infop info_;
};

// Refuses, before anything is allocated, an image its image data cannot
// hold (deflate packs at most 1032 bytes into one) or that is larger than
// any image uavform compares. Returns its size in words, for messages.
std::string CheckDeclaredSize(const PngReader& r, unsigned long long idat_bytes, const std::string& where) {
  const png_uint_32 w = png_get_image_width(r.png(), r.info()), h = png_get_image_height(r.png(), r.info());
  const unsigned long long raw_bytes = (static_cast<unsigned long long>(png_get_rowbytes(r.png(), r.info())) + 1) * h;
  const unsigned long long rgb_bytes = 3ULL * w * h;
  const std::string size_text = std::to_string(w) + " x " + std::to_string(h) + " pixels";
  if (raw_bytes > kDeflateMaxRatio * idat_bytes + kRawSlackBytes) {
    throw ImageReadError(where + ": declares " + size_text + ", more than its " + std::to_string(idat_bytes) +
                         " bytes of image data can hold (cut short, or not a PNG file)");
  }
  if (rgb_bytes > kMaxRgbBytes) {
    throw ImageReadError(where + ": declares " + size_text + ", larger than the " + std::to_string(kMaxRgbBytes >> 30) +
                         " GiB of RGB uavform reads (" + std::to_string(rgb_bytes) + " bytes)");
  }
  return size_text + " (" + std::to_string(rgb_bytes) + " bytes of RGB)";
}

// The rows, converted to 8-bit RGB, into img.
void ReadRows(const PngReader& r, RgbImage& img, const std::string& where, const std::string& size_text) {
  png_set_strip_16(r.png());
  png_set_palette_to_rgb(r.png());
  png_set_expand_gray_1_2_4_to_8(r.png());
  png_set_gray_to_rgb(r.png());
  png_set_strip_alpha(r.png());
  const int passes = png_set_interlace_handling(r.png());
  png_read_update_info(r.png(), r.info());
  img.width = static_cast<int>(png_get_image_width(r.png(), r.info()));
  img.height = static_cast<int>(png_get_image_height(r.png(), r.info()));
  const size_t row_bytes = static_cast<size_t>(img.width) * 3;
  if (png_get_rowbytes(r.png(), r.info()) != row_bytes) throw ImageReadError(where + ": unsupported PNG layout");
  try {
    if (passes > 1) {
      // Every pass of an interlaced image writes into every row.
      img.rgb.resize(row_bytes * img.height);
      std::vector<png_bytep> rows(img.height);
      for (int y = 0; y < img.height; ++y) rows[y] = img.rgb.data() + static_cast<size_t>(y) * row_bytes;
      png_read_image(r.png(), rows.data());
    } else {
      // Address space for the whole image, memory only for the rows that
      // decode: a file whose data stops early costs what it holds.
      img.rgb.reserve(row_bytes * img.height);
      for (int y = 0; y < img.height; ++y) {
        img.rgb.resize(row_bytes * (y + 1));
        png_read_row(r.png(), img.rgb.data() + static_cast<size_t>(y) * row_bytes, nullptr);
      }
    }
  } catch (const std::bad_alloc&) {
    throw ImageReadError(where + ": out of memory for its " + size_text);
  }
}

}  // namespace

RgbImage ReadPng(const std::filesystem::path& path) {
  const std::string where = "ReadPng(" + path.string() + ")";
  if (const std::string why = io::WhyNotAFile(path); !why.empty()) throw ImageReadError(where + ": cannot read: " + why);
  std::unique_ptr<FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) throw ImageReadError(where + ": cannot open: " + std::strerror(errno));
  struct stat file_stat {};
  if (::fstat(::fileno(f.get()), &file_stat) != 0) throw ImageReadError(where + ": cannot read: " + std::strerror(errno));
  const PngReader reader(where);
  PngSource source{f.get(), &where};
  png_set_read_fn(reader.png(), &source, PngRead);
  // Every ancillary chunk but tRNS is skipped unread: none changes the RGB
  // pixels read here (no gamma or background is applied). libpng allocates
  // a chunk it reads at its declared length before reading it, and zTXt
  // inflates up to 8 MB each; a skipped chunk costs neither. The rest are
  // bounded: PLTE and tRNS by their format, IDAT read in pieces, rows by
  // CheckDeclaredSize.
  png_set_keep_unknown_chunks(reader.png(), PNG_HANDLE_CHUNK_NEVER, nullptr, -1);
  const unsigned long long idat_bytes = IdatBytes(f.get(), static_cast<unsigned long long>(file_stat.st_size));
  png_read_info(reader.png(), reader.info());
  const std::string size_text = CheckDeclaredSize(reader, idat_bytes, where);
  RgbImage img;
  ReadRows(reader, img, where, size_text);
  // The chunks after the image: a missing IEND, or a critical chunk with a
  // wrong CRC, is a damaged file.
  png_read_end(reader.png(), nullptr);
  return img;
}

}  // namespace uavform::image
