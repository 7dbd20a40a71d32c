// render/png_io.hpp: a PNG written reads back pixel for pixel, and a file
// that is not a whole PNG is refused with what is wrong with it, not
// libpng's bare "Read Error".

#include "render/png_io.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace uavform::render {
namespace {

namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("uavform_png_io_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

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

TEST(PngIo, WhatIsWrittenReadsBackPixelForPixel) {
  const fs::path d = Fresh("roundtrip");
  const RgbImage img = Pattern();
  WritePng(d / "a.png", img);
  const RgbImage back = ReadPng(d / "a.png");
  EXPECT_EQ(back.width, img.width);
  EXPECT_EQ(back.height, img.height);
  EXPECT_EQ(back.rgb, img.rgb);
  fs::remove_all(d);
}

TEST(PngIo, ACutShortFileSaysWhereItEndsRegression) {
  const fs::path d = Fresh("cut");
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
  EXPECT_EQ(ErrorOf(d), "ReadPng(" + d.string() + "): cannot read: Is a directory");
  // A FIFO blocked `compare` in fopen, deaf to SIGINT and SIGTERM.
  ASSERT_EQ(::mkfifo((d / "fifo.png").c_str(), 0644), 0);
  EXPECT_EQ(ErrorOf(d / "fifo.png"), "ReadPng(" + (d / "fifo.png").string() + "): cannot read: it is not a regular file (a FIFO, socket or device)");
  EXPECT_EQ(ErrorOf(d / "none.png"), "ReadPng(" + (d / "none.png").string() + "): cannot open: No such file or directory");
  fs::remove_all(d);
}

}  // namespace
}  // namespace uavform::render
