// render/label_layout.hpp: placed boxes never overlap recorded ones or
// leave the image. Rectangles are checked by hand; TextRect against the
// atlas's own metrics.

#include "render/label_layout.hpp"

#include <gtest/gtest.h>

namespace uavform::render {
namespace {

TEST(LabelLayout, OverlapIsStrictAndCountsThePad) {
  const PixelRect a{0, 0, 10, 10};
  EXPECT_TRUE(a.Overlaps({5, 5, 15, 15}, 0));
  EXPECT_FALSE(a.Overlaps({10, 0, 20, 10}, 0));  // touching edges do not overlap
  EXPECT_TRUE(a.Overlaps({10, 0, 20, 10}, 0.5f));
  EXPECT_FALSE(a.Overlaps({12, 0, 20, 10}, 0.9f));  // 2 px apart, 1.8 px of pad
  EXPECT_TRUE(a.Overlaps({12, 0, 20, 10}, 1.1f));
}

TEST(LabelLayout, OptionalLabelsAvoidReservedOnesAndEachOther) {
  LabelLayout l(100, 50, 2.0f);
  l.Reserve({80, 40, 100, 50});                  // a caption in the corner
  EXPECT_FALSE(l.TryPlace({85, 35, 95, 45}));    // on the caption
  EXPECT_TRUE(l.TryPlace({10, 10, 20, 20}));
  EXPECT_FALSE(l.TryPlace({21, 10, 30, 20}));    // 1 px from the first: closer than the 2 px pad
  EXPECT_TRUE(l.TryPlace({22, 10, 30, 20}));     // exactly the pad apart
  EXPECT_EQ(l.placed().size(), 3u);
}

TEST(LabelLayout, FitsChecksWithoutRecording) {
  LabelLayout l(100, 50, 2.0f);
  l.Reserve({0, 0, 50, 20});
  EXPECT_FALSE(l.Fits({40, 10, 60, 30}));
  EXPECT_TRUE(l.Fits({60, 10, 80, 30}));
  EXPECT_TRUE(l.Fits({60, 10, 80, 30}));  // still free: Fits records nothing
  EXPECT_EQ(l.placed().size(), 1u);
}

TEST(LabelLayout, OptionalLabelsStayInsideTheImage) {
  LabelLayout l(100, 50, 0.0f);
  EXPECT_FALSE(l.TryPlace({-1, 10, 9, 20}));
  EXPECT_FALSE(l.TryPlace({95, 10, 101, 20}));
  EXPECT_FALSE(l.TryPlace({10, 45, 20, 51}));
  EXPECT_TRUE(l.TryPlace({0, 0, 100, 50}));
}

TEST(LabelLayout, TextRectUsesTheAtlasMetricsAndAlignment) {
  const GlyphAtlas atlas = BuildGlyphAtlas(DefaultFontPath(), 16);
  const float w = static_cast<float>(atlas.Measure("1500"));
  ASSERT_GT(w, 0.0f);
  const PixelRect left = TextRect(atlas, "1500", 100, 50, 0.0f);
  EXPECT_FLOAT_EQ(left.x0, 100.0f);
  EXPECT_FLOAT_EQ(left.x1, 100.0f + w);
  EXPECT_FLOAT_EQ(left.y0, 50.0f - atlas.ascender);
  EXPECT_FLOAT_EQ(left.y1, 50.0f - atlas.ascender + atlas.line_height);
  const PixelRect centre = TextRect(atlas, "1500", 100, 50, 0.5f);
  EXPECT_FLOAT_EQ(centre.x0, 100.0f - 0.5f * w);
  const PixelRect right = TextRect(atlas, "1500", 100, 50, 1.0f);
  EXPECT_FLOAT_EQ(right.x1, 100.0f);
}

}  // namespace
}  // namespace uavform::render
