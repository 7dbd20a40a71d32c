// render/view_frames.hpp and render/overlay_layout.hpp, without a GL
// context: the cruise frame's snapping and rotation against hand values, and
// the overlay plan against label_layout's rule (every text and swatch inside
// the image and the clearance apart) and its order of importance.

#include "render/overlay_layout.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "render_test_util.hpp"
#include "render/view_frames.hpp"

namespace uavform::render {
namespace {

std::vector<test::HandUav> Three() {
  return {{"lead", true, 0, {0, 0, 500}, {30, 0, 0}, 0, 0, 0.09, 0},
          {"f1", false, 1, {-20, 15, 505}, {31, 0, 0}, 0, 0, 0.09, 0},
          {"f2", false, 2, {-25, -18, 495}, {29, 0, 0}, 0, 0, 0.09, 0}};
}

run::RunData HandRun(const std::string& name, const test::HandRunExtras& extras, const std::vector<test::HandUav>& uavs = Three()) {
  const test::TempDir dir(name);
  test::WriteHandRun(dir, uavs, {{-10, 10, 0}, {-10, -10, 0}}, extras);
  return run::LoadRunFolder(dir);
}

TEST(ViewFrames, AHeadingNearAQuarterTurnIsThatTurnAndNamesTheWorldAxes) {
  test::HandRunExtras e;
  e.frame_velocity_mps = {30 * std::cos(1.6), 30 * std::sin(1.6), 0};  // 91.7 deg: within 5 deg of +y
  const CruiseFrame f = MakeCruiseFrame(HandRun("snap", e));
  EXPECT_TRUE(f.aligned);
  EXPECT_DOUBLE_EQ(f.heading_rad, M_PI / 2);
  EXPECT_EQ(f.name[0], "y");
  EXPECT_EQ(f.name[1], "x");
  // s = y and n = -x: a point 10 m along +y is 10 m along-track; 10 m along +x is 10 m to the right (n = -10).
  EXPECT_NEAR((f.TrackFromView({0, 10, 3}) - Eigen::Vector3d(10, 0, 3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((f.TrackFromView({10, 0, 0}) - Eigen::Vector3d(0, -10, 0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(f.sign[0] * 10, 10);   // track s = 10 is world y = 10
  EXPECT_EQ(f.sign[1] * -10, 10);  // track n = -10 is world x = 10
}

TEST(ViewFrames, AnObliqueHeadingIsAlongAndCrossTrack) {
  test::HandRunExtras e;
  e.frame_velocity_mps = {30 * std::cos(0.5), 30 * std::sin(0.5), 0};
  const CruiseFrame f = MakeCruiseFrame(HandRun("oblique", e));
  EXPECT_FALSE(f.aligned);
  EXPECT_NEAR(f.heading_rad, 0.5, 1e-5);  // summary.json holds the velocity to 6 digits
  EXPECT_EQ(f.name[0], "along-track");
  // The velocity's own direction is pure along-track.
  const Eigen::Vector3d t = f.TrackFromView({std::cos(f.heading_rad), std::sin(f.heading_rad), 0});
  EXPECT_NEAR(t.x(), 1.0, 1e-12);
  EXPECT_NEAR(t.y(), 0.0, 1e-12);
  DisplayMapping d{{100, 0, 500}, 4};
  EXPECT_TRUE(d.DisplayFromTrack({110, 2, 501}).isApprox(Eigen::Vector3f(10, 8, 4)));
}

TEST(ViewFrames, ProjectionMapsClipSpaceToPixelsYDown) {
  const Eigen::Matrix4f id = Eigen::Matrix4f::Identity();
  Eigen::Vector2f px;
  ASSERT_TRUE(ProjectToPixels(id, {0, 0, 0}, 200, 100, px));
  EXPECT_FLOAT_EQ(px.x(), 100);
  EXPECT_FLOAT_EQ(px.y(), 50);
  ASSERT_TRUE(ProjectToPixels(id, {1, 1, 0}, 200, 100, px));  // clip (1, 1): top right
  EXPECT_FLOAT_EQ(px.x(), 200);
  EXPECT_FLOAT_EQ(px.y(), 0);
  EXPECT_FALSE(ProjectToPixels(id, {3, 0, 0}, 200, 100, px));  // 200 px off the image
}

struct Fonts {
  GlyphAtlas small = BuildGlyphAtlas(DefaultFontPath(), 14), large = BuildGlyphAtlas(DefaultFontPath(), 21);
  OverlayStyle Style(float margin) const {
    OverlayStyle s;
    s.small_font = &small;
    s.large_font = &large;
    s.margin_px = margin;
    return s;
  }
};

// Every text of the plan (fixed and slotted, at their widest) and swatch,
// and whether it belongs to the legend (whose rows are one block at a fixed
// pitch, not the pad apart from each other).
struct Box {
  PixelRect r;
  bool legend;
};
std::vector<Box> Boxes(const OverlayPlan& p, const OverlayStyle& style, const run::RunData& run) {
  std::vector<Box> boxes;
  for (const PixelRect& s : p.legend_swatches) boxes.push_back({s, true});
  for (const OverlayLabel& l : p.labels) {
    boxes.push_back({TextRect(style.Font(l.large), l.text, l.x, l.y, l.align), l.kind == OverlayKind::kLegend});
  }
  if (p.time.shown) boxes.push_back({TextRect(style.Font(p.time.large), TimeText(run.t_end_s), p.time.x, p.time.y, 1.0f), false});
  if (p.converged.shown) {
    boxes.push_back({TextRect(style.Font(false), p.converged_text, p.converged.x, p.converged.y, 1.0f), false});
  }
  return boxes;
}

// A run with every readout: w, convergence at 1.5 s, a 5 m/s wind.
test::HandRunExtras EveryReadout() {
  test::HandRunExtras e;
  e.t_converged_s = 1.5;
  e.w_csv = true;
  e.wind_mps = Eigen::Vector3d(0, 5, 0);
  return e;
}

TEST(OverlayLayout, EveryTextAndSwatchIsInsideAndThePadApart) {
  const run::RunData run = HandRun("plan", EveryReadout());
  const Fonts fonts;
  for (const auto& [w, h] : {std::pair{1280, 720}, {640, 360}, {320, 180}}) {
    const OverlayStyle style = fonts.Style(0.02f * h);
    OverlayScene scene;
    scene.stretch = 4;
    scene.uav_colors.assign(3, Eigen::Vector3f(0.5f, 0.5f, 0.5f));
    const OverlayPlan p = LayOutOverlay(run, scene, style, w, h);
    const std::vector<Box> boxes = Boxes(p, style, run);
    EXPECT_GE(boxes.size(), 3u) << w << "x" << h;
    for (size_t i = 0; i < boxes.size(); ++i) {
      const PixelRect& a = boxes[i].r;
      EXPECT_TRUE(a.x0 >= 0 && a.y0 >= 0 && a.x1 <= w && a.y1 <= h) << w << "x" << h << " box " << i;
      for (size_t j = i + 1; j < boxes.size(); ++j) {
        if (boxes[i].legend && boxes[j].legend) continue;
        EXPECT_FALSE(a.Overlaps(boxes[j].r, 0.5f * style.Pad() - 0.01f)) << w << "x" << h << " boxes " << i << " and " << j;
      }
    }
  }
}

TEST(OverlayLayout, TheLargeFrameShowsEverythingAndTheLeaderHeadsTheLegend) {
  const run::RunData run = HandRun("all", EveryReadout());
  const Fonts fonts;
  OverlayScene scene;
  scene.uav_colors = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}};
  const OverlayPlan p = LayOutOverlay(run, scene, fonts.Style(14), 1280, 720);
  EXPECT_TRUE(p.time.shown && p.w.shown && p.separation.shown && p.converged.shown && p.wind.shown);
  // The right-aligned rows go down in order: time, w, closest pair, converged.
  EXPECT_LT(p.time.y, p.w.y);
  EXPECT_LT(p.w.y, p.separation.y);
  EXPECT_LT(p.separation.y, p.converged.y);
  EXPECT_EQ(p.converged_text, "converged (max w <= 1 m\xC2\xB2) at t = 1.50 s");
  std::vector<std::string> legend;
  for (const OverlayLabel& l : p.labels) {
    if (l.kind == OverlayKind::kLegend) legend.push_back(l.text);
  }
  EXPECT_EQ(legend, (std::vector<std::string>{"lead  leader", "f1  slot 1", "f2  slot 2"}));
  // One swatch per row, in the row's UAV's colour, after the note's backing.
  ASSERT_EQ(p.legend_swatches.size(), 3u);
  ASSERT_GE(p.quads.size(), 3u);
  EXPECT_EQ(p.quads[p.quads.size() - 2].color, Eigen::Vector4f(1, 0, 0, 1));
}

TEST(OverlayLayout, ASmallFrameKeepsTheTimeAndDropsLessImportantText) {
  test::HandRunExtras e;
  e.t_converged_s = 1.5;
  e.w_csv = true;
  const run::RunData run = HandRun("small", e);
  const Fonts fonts;
  OverlayScene scene;
  scene.uav_colors.assign(3, Eigen::Vector3f::Zero());
  const OverlayPlan big = LayOutOverlay(run, scene, fonts.Style(14), 1280, 720);
  const OverlayPlan tiny = LayOutOverlay(run, scene, fonts.Style(2), 120, 90);
  EXPECT_TRUE(tiny.time.shown);
  const auto shown = [](const OverlayPlan& p) {
    return p.labels.size() + p.w.shown + p.separation.shown + p.converged.shown;
  };
  EXPECT_LT(shown(tiny), shown(big));
}

TEST(OverlayLayout, ReadoutTextsHaveFixedFormats) {
  EXPECT_EQ(TimeText(3.14159), "t =   3.14 s");
  EXPECT_EQ(WText({1, 2.345, 300}), "w = [1.00, 2.35, 300.00] m\xC2\xB2");
  EXPECT_EQ(WindText(4.96), "wind 5.0 m/s");
  std::vector<run::TrackSample> s(3);
  s[0].position_m = {0, 0, 0};
  s[1].position_m = {3, 4, 0};
  s[2].position_m = {0, 0, 12};
  EXPECT_DOUBLE_EQ(ClosestPairDistance(s), 5.0);
  const ClosestPair p = ClosestPairOf(s);
  EXPECT_EQ(p.a, 0);
  EXPECT_EQ(p.b, 1);
  test::HandRunExtras e;
  const run::RunData run = HandRun("ids", e);
  EXPECT_EQ(SeparationText(run, {1, 2, 5.126}), "closest pair 5.13 m (f1, f2)");
  EXPECT_TRUE(std::isinf(ClosestPairDistance({s[0]})));
}

}  // namespace
}  // namespace uavform::render
