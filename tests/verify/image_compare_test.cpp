#include "verify/image_compare.hpp"

#include <gtest/gtest.h>

#include <array>
#include <vector>

namespace uavform::verify {
using ::uavform::image::RgbImage;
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

TEST(ImageCompare, FailingBoxHoldsExactlyThePixelsOutsideTheTolerance) {
  const RgbImage a = Flat(50, 40, 100);
  RgbImage b = a;
  EXPECT_TRUE(CompareImages(a, b).failing_box.empty());
  b.rgb[(7 * 50 + 3) * 3] = 200;   // (3, 7)
  b.rgb[(20 * 50 + 9) * 3 + 2] = 0;  // (9, 20)
  b.rgb[(30 * 50 + 40) * 3] = 102;   // (40, 30): within 3 levels, outside no box
  const PixelBox box = CompareImages(a, b).failing_box;
  EXPECT_EQ(box.x0, 3);
  EXPECT_EQ(box.y0, 7);
  EXPECT_EQ(box.x1, 10);
  EXPECT_EQ(box.y1, 21);
  const RgbImage c = Crop(b, box);
  EXPECT_EQ(c.width, 7);
  EXPECT_EQ(c.height, 14);
  EXPECT_EQ(c.rgb[0], 200);                         // (3, 7) is the crop's first pixel
  EXPECT_EQ(c.rgb[(13 * 7 + 6) * 3 + 2], 0);        // (9, 20) its last
  EXPECT_EQ(Crop(b, {45, 35, 60, 60}).width, 5);    // clipped to the image
}

// The close-up of a against a copy with the w x h rectangles changed.
std::vector<int> CloseUp(int width, int height, const std::vector<std::array<int, 4>>& changes) {
  const RgbImage a = Flat(width, height, 100);
  RgbImage b = a;
  for (const auto& [x, y, w, h] : changes) {
    for (int j = y; j < y + h; ++j) {
      for (int i = x; i < x + w; ++i) b.rgb[(static_cast<size_t>(j) * width + i) * 3] = 200;
    }
  }
  const PixelBox z = FailureCloseUp(a, b);
  return z.empty() ? std::vector<int>{} : std::vector<int>{z.x0, z.y0, z.x1, z.y1};
}

TEST(ImageCompare, CloseUpFramesTheFailingPixelsOrTheirDensestQuarter) {
  // 400 x 300: a quarter is 100 x 75.
  // 10 x 10 at (100, 100) with 16 px around: 42 px, grown to 64 around its centre 105.
  EXPECT_EQ(CloseUp(400, 300, {{100, 100, 10, 10}}), (std::vector<int>{73, 73, 137, 137}));
  // In the corner: shifted back inside the image.
  EXPECT_EQ(CloseUp(400, 300, {{0, 0, 10, 10}}), (std::vector<int>{0, 0, 64, 64}));
  // 100 x 50 at (200, 100): 132 px with the margins, wider than 100, so the
  // 100 x 75 window with the most failing pixels: x = 200, and y = 75 is the
  // first of the windows that hold all 50 rows.
  EXPECT_EQ(CloseUp(400, 300, {{200, 100, 100, 50}}), (std::vector<int>{200, 75, 300, 150}));
  // A big change and a speck: the first window over all of the big one
  // (x from 10 to 50, y from 185 to 200).
  EXPECT_EQ(CloseUp(400, 300, {{380, 10, 1, 1}, {50, 200, 60, 60}}), (std::vector<int>{10, 185, 110, 260}));
  // Scattered pixels: the first window holding the most of them.
  EXPECT_EQ(CloseUp(400, 300, {{0, 0, 1, 1}, {399, 299, 1, 1}}), (std::vector<int>{0, 0, 100, 75}));
  // A 40 x 30 image: the close-up would be the whole image.
  EXPECT_EQ(CloseUp(40, 30, {{5, 5, 2, 2}}), std::vector<int>{});
  // Nothing failing (within 3 levels), other sizes: none.
  EXPECT_EQ(CloseUp(400, 300, {}), std::vector<int>{});
  EXPECT_TRUE(FailureCloseUp(Flat(10, 10, 0), Flat(20, 10, 0)).empty());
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
}  // namespace uavform::verify
