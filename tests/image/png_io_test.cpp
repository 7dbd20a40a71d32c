// image/png_io.hpp: a PNG written reads back pixel for pixel, and a file
// that is not a whole PNG is refused with what is wrong with it, not
// libpng's bare "Read Error".

#include "image/png_io.hpp"
#include "../test_files.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace uavform::image {
namespace {

namespace fs = std::filesystem;
using ::uavform::test::Slurp;
using ::uavform::test::TempDir;

// A 7 x 5 image whose every byte is a function of its place.
RgbImage Pattern() {
  RgbImage img;
  img.width = 7;
  img.height = 5;
  img.rgb.resize(7 * 5 * 3);
  for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = static_cast<uint8_t>(i * 37 + 11);
  return img;
}

std::string ErrorOf(const fs::path& p) {
  try {
    ReadPng(p);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

// One PNG chunk, built by hand: length, name, data and the CRC of name and
// data (zlib's crc32 is the CRC of the PNG specification).
std::string Chunk(const std::string& name, const std::string& data, uint32_t declared_length) {
  auto be32 = [](uint32_t v) {
    return std::string{static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
                       static_cast<char>(v)};
  };
  const std::string body = name + data;
  const uLong crc = crc32(0, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()));
  return be32(declared_length) + body + be32(static_cast<uint32_t>(crc));
}
std::string Chunk(const std::string& name, const std::string& data) {
  return Chunk(name, data, static_cast<uint32_t>(data.size()));
}
std::string Ihdr(uint32_t width, uint32_t height, int bit_depth, int colour_type, int interlace = 0) {
  const std::string data{static_cast<char>(width >> 24), static_cast<char>(width >> 16), static_cast<char>(width >> 8),
                         static_cast<char>(width), static_cast<char>(height >> 24), static_cast<char>(height >> 16),
                         static_cast<char>(height >> 8), static_cast<char>(height), static_cast<char>(bit_depth),
                         static_cast<char>(colour_type), 0, 0, static_cast<char>(interlace)};
  return Chunk("IHDR", data);
}
const std::string kSignature = "\x89PNG\r\n\x1a\n";

// In a child process whose address space is capped at `as_bytes` (0: not
// capped): an allocation the file cannot justify fails there (std::bad_alloc,
// or libpng's "insufficient memory") instead of passing unnoticed on a large
// machine. Exits 0 if the message is `expected` and the peak resident memory
// stayed under `max_rss_bytes`, else prints what came.
[[noreturn]] void ReadInChildAndExit(const fs::path& p, const std::string& expected, unsigned long long as_bytes,
                                     unsigned long long max_rss_bytes) {
  if (as_bytes > 0) {
    const rlimit cap{as_bytes, as_bytes};
    ::setrlimit(RLIMIT_AS, &cap);
  }
  std::string got;
  try {
    ReadPng(p);
    got = "(no error)";
  } catch (const std::runtime_error& e) {
    got = e.what();
  } catch (const std::exception& e) {
    got = std::string("not a runtime_error: ") + e.what();
  }
  rusage use{};
  ::getrusage(RUSAGE_SELF, &use);
  const auto rss_bytes = static_cast<unsigned long long>(use.ru_maxrss) * 1024;
  std::fprintf(stderr, "%s (peak RSS %llu MB)\n", got.c_str(), rss_bytes >> 20);
  std::_Exit(got == expected && rss_bytes <= max_rss_bytes ? 0 : 1);
}
void ReadWithOneGiB(const fs::path& p, const std::string& expected) {
  EXPECT_EXIT(ReadInChildAndExit(p, expected, 1ULL << 30, ~0ULL), ::testing::ExitedWithCode(0), "") << "expected: " << expected;
}
void ReadWithin(const fs::path& p, const std::string& expected, unsigned long long max_rss_bytes) {
  EXPECT_EXIT(ReadInChildAndExit(p, expected, 0, max_rss_bytes), ::testing::ExitedWithCode(0), "")
      << "expected: " << expected << ", in at most " << (max_rss_bytes >> 20) << " MB";
}

// zlib's deflate of `bytes` (level 9).
std::string Deflate(const std::string& bytes) {
  uLongf packed_size = compressBound(static_cast<uLong>(bytes.size()));
  std::string packed(packed_size, '\0');
  const int rc = compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size, reinterpret_cast<const Bytef*>(bytes.data()),
                           static_cast<uLong>(bytes.size()), 9);
  if (rc != Z_OK) throw std::runtime_error("compress2 failed");
  packed.resize(packed_size);
  return packed;
}

TEST(PngIo, WhatIsWrittenReadsBackPixelForPixel) {
  const TempDir d("roundtrip");
  const RgbImage img = Pattern();
  WritePng(d / "a.png", img);
  const RgbImage back = ReadPng(d / "a.png");
  EXPECT_EQ(back.width, img.width);
  EXPECT_EQ(back.height, img.height);
  EXPECT_EQ(back.rgb, img.rgb);
}

TEST(PngIo, ACutShortFileSaysWhereItEnds) {
  const TempDir d("cut");
  WritePng(d / "a.png", Pattern());
  const std::string whole = Slurp(d / "a.png");
  const size_t keep = whole.size() - 20;  // inside the image data or the end chunk
  std::ofstream(d / "cut.png", std::ios::binary) << whole.substr(0, keep);
  EXPECT_EQ(ErrorOf(d / "cut.png"), "ReadPng(" + (d / "cut.png").string() + "): the file ends after " +
                                        std::to_string(keep) + " bytes, before the PNG does (cut short, or not a PNG file)");
  std::ofstream(d / "short.png", std::ios::binary) << "PNG";
  EXPECT_EQ(ErrorOf(d / "short.png"), "ReadPng(" + (d / "short.png").string() +
                                          "): the file ends after 3 bytes, before the PNG does (cut short, or not a PNG file)");
  std::ofstream(d / "text.png", std::ios::binary) << "this is a text file, not an image\n";
  EXPECT_EQ(ErrorOf(d / "text.png"), "ReadPng(" + (d / "text.png").string() + "): libpng: Not a PNG file");
  EXPECT_EQ(ErrorOf(d), "ReadPng(" + d.string() + "): cannot read: it is a folder, not a file");
  // A FIFO is refused unread: opened, it would block `compare` in fopen,
  // deaf to SIGINT and SIGTERM.
  ASSERT_EQ(::mkfifo((d / "fifo.png").c_str(), 0644), 0);
  EXPECT_EQ(ErrorOf(d / "fifo.png"), "ReadPng(" + (d / "fifo.png").string() + "): cannot read: it is not a regular file (a FIFO, socket or device)");
  EXPECT_EQ(ErrorOf(d / "none.png"), "ReadPng(" + (d / "none.png").string() + "): cannot open: No such file or directory");
}

// A file gets no more memory than it can describe: a chunk declaring more
// bytes than the file has (87 bytes can declare 1.9 GB, which libpng would
// allocate before reading, past the fuzzer's 2 GB limit) is skipped unread,
// and the image is at most what the file can decompress to.
TEST(PngIo, AFileIsNotTrustedForMoreMemoryThanItCanDescribe) {
  const TempDir d("limits");
  // A text chunk declaring 2^31 - 1 bytes, in a file of 52 bytes.
  std::ofstream(d / "chunk.png", std::ios::binary)
      << kSignature + Ihdr(16, 16, 8, 2) + Chunk("tEXt", "Comment", 0x7fffffffu);
  // It is skipped unread (no ancillary chunk but tRNS is kept), so the read
  // stops where the file does. (The address-space cap cannot tell this from
  // a reader whose 2 GB malloc fails there; the fuzz stage's replay under
  // its 2 GB malloc limit can.)
  ReadWithOneGiB(d / "chunk.png", "ReadPng(" + (d / "chunk.png").string() +
                                     "): the file ends after 52 bytes, before the PNG does (cut short, or not a PNG file)");

  // 60000 x 60000 RGB pixels (10.8 GB) declared by 60 bytes.
  std::ofstream(d / "huge.png", std::ios::binary)
      << kSignature + Ihdr(60000, 60000, 8, 2) + Chunk("IDAT", "x") + Chunk("IEND", "");
  ReadWithOneGiB(d / "huge.png", "ReadPng(" + (d / "huge.png").string() +
                                     "): declares 60000 x 60000 pixels, more than its 1 bytes of image data can hold (cut short, "
                                     "or not a PNG file)");

  // 19000 x 19000 one-bit grey pixels: 45 MB of rows, which deflate packs
  // into about 44 kB, and 1.08 GB as RGB, past the 1 GiB ReadPng reads.
  const uint32_t side = 19000;
  std::ofstream(d / "big.png", std::ios::binary)
      << kSignature + Ihdr(side, side, 1, 0) +
             Chunk("IDAT", Deflate(std::string(static_cast<size_t>(side / 8 + 1) * side, '\0'))) + Chunk("IEND", "");
  ReadWithOneGiB(d / "big.png", "ReadPng(" + (d / "big.png").string() +
                                    "): declares 19000 x 19000 pixels, larger than the 1 GiB of RGB uavform reads (1083000000 bytes)");

  // Within the limits, the same reader still reads a small image.
  WritePng(d / "a.png", Pattern());
  ReadWithOneGiB(d / "a.png", "(no error)");
}

// Memory follows the rows that decode: a file declaring 18000 x 18000 RGB
// pixels with data for 10 rows, padded to 1 MB so that its size allows the
// image, is "Not enough image data" within 200 MB, not after 972 MB of
// zero-filled image. Padding after IEND does not count.
TEST(PngIo, MemoryFollowsTheRowsThatDecode) {
  const TempDir d("rows_decode");
  const uint32_t side = 18000;
  std::string ten_rows;
  for (int y = 0; y < 10; ++y) ten_rows += '\0' + std::string(side * 3, '\x7f');  // filter 0, then grey pixels
  // The padding inside the IDAT chunk, after the deflate stream's end.
  const std::string padded_idat = Deflate(ten_rows) + std::string(1 << 20, '\0');
  std::ofstream(d / "short.png", std::ios::binary)
      << kSignature + Ihdr(side, side, 8, 2) + Chunk("IDAT", padded_idat) + Chunk("IEND", "");
  ReadWithin(d / "short.png", "ReadPng(" + (d / "short.png").string() + "): libpng: Not enough image data", 200ULL << 20);
  // Interlaced, every pass writes into every row, so the image is allocated
  // whole: the bound is what its IDAT chunks hold, not the padded file's size
  // (which would allow the 972 MB image).
  std::string interlaced = kSignature + Ihdr(side, side, 8, 2, 1) + Chunk("IDAT", Deflate(ten_rows)) + Chunk("IEND", "");
  const std::string idat_bytes = std::to_string(Deflate(ten_rows).size());
  interlaced.resize(1 << 20, '\0');
  std::ofstream(d / "interlaced.png", std::ios::binary) << interlaced;
  ReadWithin(d / "interlaced.png", "ReadPng(" + (d / "interlaced.png").string() + "): declares 18000 x 18000 pixels, more than its " +
                                       idat_bytes + " bytes of image data can hold (cut short, or not a PNG file)",
             200ULL << 20);
  // An IDAT cut short counts the bytes the file has, not the ones it
  // declares: 58 bytes whose last IDAT declares 2^31 - 1 bytes would
  // otherwise allow 1 GiB as an interlaced 18918 x 18918 image.
  std::string lying = kSignature + Ihdr(18918, 18918, 8, 2, 1);
  lying += std::string{0x7f, '\xff', '\xff', '\xff'} + "IDAT" + std::string(17, 'x');
  std::ofstream(d / "lying.png", std::ios::binary) << lying;
  ReadWithin(d / "lying.png", "ReadPng(" + (d / "lying.png").string() +
                                  "): declares 18918 x 18918 pixels, more than its 17 bytes of image data can hold (cut "
                                  "short, or not a PNG file)",
             200ULL << 20);
}

// Text chunks are skipped unread: 40 zTXt chunks of 8 MB of text each
// (320 MB, compressed into a small file) are read within 100 MB, and a 70 MB
// tEXt chunk before the image is no "invalid chunk type".
TEST(PngIo, TextChunksAreSkippedUnread) {
  const TempDir d("text");
  WritePng(d / "a.png", Pattern());
  const std::string whole = Slurp(d / "a.png");
  const size_t after_ihdr = 8 + 25;
  const std::string ztxt = Chunk("zTXt", std::string("Comment\0\0", 9) + Deflate(std::string(8'000'000, 'a')));
  std::string many = whole.substr(0, after_ihdr);
  for (int i = 0; i < 40; ++i) many += ztxt;
  many += whole.substr(after_ihdr);
  std::ofstream(d / "ztxt.png", std::ios::binary) << many;
  ReadWithin(d / "ztxt.png", "(no error)", 100ULL << 20);  // 320 MB of text
  const std::string big_text = Chunk("tEXt", "Comment" + std::string(1, '\0') + std::string(70'000'000, 't'));
  std::ofstream(d / "text.png", std::ios::binary) << whole.substr(0, after_ihdr) + big_text + whole.substr(after_ihdr);
  EXPECT_EQ(ReadPng(d / "text.png").rgb, Pattern().rgb);
}

// ReadPng reads on after the last row: a wrong IEND CRC, or a file cut just
// before IEND, is refused, not compared as a good image.
TEST(PngIo, TheChunksAfterTheImageAreChecked) {
  const TempDir d("after_image");
  WritePng(d / "a.png", Pattern());
  std::string whole = Slurp(d / "a.png");
  whole.back() = static_cast<char>(whole.back() ^ 0x55);
  std::ofstream(d / "crc.png", std::ios::binary) << whole;
  EXPECT_EQ(ErrorOf(d / "crc.png"), "ReadPng(" + (d / "crc.png").string() + "): libpng: IEND: CRC error");
  const size_t keep = whole.size() - 12;  // without the IEND chunk
  std::ofstream(d / "no_iend.png", std::ios::binary) << whole.substr(0, keep);
  EXPECT_EQ(ErrorOf(d / "no_iend.png"), "ReadPng(" + (d / "no_iend.png").string() + "): the file ends after " +
                                            std::to_string(keep) + " bytes, before the PNG does (cut short, or not a PNG file)");
}

}  // namespace
}  // namespace uavform::image
