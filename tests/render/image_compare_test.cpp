#include "render/image_compare.hpp"

#include <gtest/gtest.h>

namespace uavform::render {
namespace {

RgbImage Flat(int w, int h, uint8_t v) {
  RgbImage i;
  i.width = w;
  i.height = h;
  i.rgb.assign(static_cast<size_t>(w) * h * 3, v);
  return i;
}

TEST(ImageCompare, IdenticalSmallAndLargeDifferences) {
  const RgbImage a = Flat(100, 100, 100);
  RgbImage b = a;
  EXPECT_TRUE(CompareImages(a, b).identical);
  // 3 levels everywhere: every pixel passes but the mean (3) exceeds 0.5.
  b = Flat(100, 100, 103);
  CompareResult r = CompareImages(a, b);
  EXPECT_DOUBLE_EQ(r.pass_fraction, 1.0);
  EXPECT_FALSE(r.match);
  // 5 pixels of 10000 far off: 99.95 % pass, mean 5*3*200/30000 = 0.1.
  b = a;
  for (int p = 0; p < 5; ++p) b.rgb[3 * p] = b.rgb[3 * p + 1] = b.rgb[3 * p + 2] = 255 - 0 * p;
  r = CompareImages(a, b);
  EXPECT_NEAR(r.pass_fraction, 0.9995, 1e-12);
  EXPECT_TRUE(r.match);
  // 20 such pixels: 99.8 % < 99.9 %.
  for (int p = 0; p < 20; ++p) b.rgb[3 * p] = 255;
  EXPECT_FALSE(CompareImages(a, b).match);
  EXPECT_FALSE(CompareImages(a, Flat(50, 100, 100)).same_size);
}

TEST(ImageCompare, DiffImageMarksFailingPixelsRed) {
  const RgbImage a = Flat(4, 4, 10);
  RgbImage b = a;
  b.rgb[0] = 200;
  const RgbImage d = DiffImage(a, b);
  EXPECT_EQ(d.rgb[0], 255);
  EXPECT_EQ(d.rgb[1], 0);
  EXPECT_EQ(d.rgb[3], 40);  // untouched pixel: grey floor
}

}  // namespace
}  // namespace uavform::render
