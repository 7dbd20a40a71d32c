// render/overlay_colors.hpp: the text colours meet WCAG AA (4.5:1) against
// any background, checked over a sweep of greys and colours with the test's
// own WCAG formula on the 8-bit levels drawn.

#include "render/overlay_colors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace uavform::render {
namespace {

// WCAG 2: relative luminance of 8-bit sRGB levels, and the contrast ratio.
double Luminance8(const Eigen::Vector3f& c) {
  double l = 0;
  const double w[3] = {0.2126, 0.7152, 0.0722};
  for (int k = 0; k < 3; ++k) {
    const double v = std::lround(std::clamp(c[k], 0.0f, 1.0f) * 255.0f) / 255.0;
    l += w[k] * (v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
  }
  return l;
}
double Contrast(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const double la = Luminance8(a), lb = Luminance8(b);
  return (std::max(la, lb) + 0.05) / (std::min(la, lb) + 0.05);
}

void ExpectLegibleOn(const Eigen::Vector3f& bg) {
  const OverlayColors c = OverlayColorsOn(bg);
  EXPECT_GE(Contrast(c.ink, bg), 4.5) << "ink on " << bg.transpose() * 255.0f;
  EXPECT_GE(Contrast(c.faint, bg), 4.5) << "tick labels and notes on " << bg.transpose() * 255.0f;
  EXPECT_GE(Contrast(c.conflict_text, bg), 4.5) << "the conflict distances on " << bg.transpose() * 255.0f;
  // Still a red wherever black or white leave room (not near L = 0.18, where only they reach 4.5).
  if (std::max(Contrast(Eigen::Vector3f::Zero(), bg), Contrast(Eigen::Vector3f::Ones(), bg)) >= 6.0) {
    EXPECT_GT(c.conflict_text.x(), c.conflict_text.y() + 0.05f) << "still a red on " << bg.transpose() * 255.0f;
  }
}

TEST(OverlayColors, TextIsLegibleOnEveryGrey) {
  for (int level = 0; level <= 255; ++level) ExpectLegibleOn(Eigen::Vector3f::Constant(level / 255.0f));
}

TEST(OverlayColors, TextIsLegibleOnColours) {
  for (const Eigen::Vector3f bg : {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0, 1, 0), Eigen::Vector3f(0, 0, 1),
                                   Eigen::Vector3f(1, 1, 0), Eigen::Vector3f(0, 1, 1), Eigen::Vector3f(1, 0, 1),
                                   Eigen::Vector3f(0.5f, 0.5f, 0.55f), Eigen::Vector3f(0.2f, 0.45f, 0.7f)}) {
    ExpectLegibleOn(bg);
  }
  std::mt19937 gen(7);
  std::uniform_int_distribution<int> level(0, 255);
  for (int i = 0; i < 2000; ++i) ExpectLegibleOn(Eigen::Vector3f(level(gen), level(gen), level(gen)) / 255.0f);
}

// Where the colours already met the mark they are kept: white and the dark
// backgrounds of the shipped docs look as before.
TEST(OverlayColors, WhiteAndBlackKeepTheirGreys) {
  const OverlayColors w = OverlayColorsOn(Eigen::Vector3f::Ones());
  EXPECT_TRUE(w.ink.isApprox(Eigen::Vector3f(0.12f, 0.12f, 0.14f)));
  EXPECT_TRUE(w.faint.isApprox(Eigen::Vector3f(0.35f, 0.36f, 0.40f)));
  const OverlayColors b = OverlayColorsOn(Eigen::Vector3f::Zero());
  EXPECT_TRUE(b.ink.isApprox(Eigen::Vector3f(0.94f, 0.94f, 0.96f)));
  EXPECT_TRUE(b.faint.isApprox(Eigen::Vector3f(0.74f, 0.76f, 0.80f)));
  EXPECT_TRUE(w.conflict_text.isApprox(kConflictColor)) << "5:1 on white already";
}

}  // namespace
}  // namespace uavform::render
