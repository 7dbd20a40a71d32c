// The axes' tick labels, the aircraft's scale and the legend of every
// shipped scene, checked geometrically in the frames a user renders: both
// views, the auto, side and top cameras, landscape, portrait and small
// sizes, the start, middle and end of the run (overlay_layout.hpp,
// LayOutAxes; frame_renderer.hpp). Label: gl.
#include <gtest/gtest.h>

#include <charconv>
#include <map>

#include "render/frame_renderer.hpp"
#include "render/gl_context.hpp"
#include "render/mesh.hpp"
#include "run/run_data.hpp"
#include "render_test_util.hpp"
#include "sim/run_output.hpp"
#include "sim/scene_file.hpp"

namespace uavform::render {
namespace {

double TickValue(const std::string& text) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  EXPECT_TRUE(ec == std::errc() && end == text.data() + text.size()) << "tick label \"" << text << "\" is not a number";
  return v;
}

// The pixel where point p (display coordinates) is drawn.
Eigen::Vector2f Pixel(const Camera& cam, const Eigen::Vector3f& p, int W, int H) {
  const Eigen::Vector4f c = cam.view_proj * Eigen::Vector4f(p.x(), p.y(), p.z(), 1.0f);
  return {(c.x() / c.w() * 0.5f + 0.5f) * W, (0.5f - c.y() / c.w() * 0.5f) * H};
}

// One frame's axes: the ticks of each axis form an unbroken run of
// multiples of one step; no tick lies within 1.5 line heights of the
// floor's corner or 1.5 line heights and the widest of its axis' labels of
// the vertical axis' foot when the axes that meet there are drawn (the ticks' points projected here
// with the frame's camera, independently of the layout); no label covers an
// aircraft or a slot ring. Returns the number of ticks of each axis.
std::array<int, 3> CheckAxes(const FrameRenderer& r, int W, int H) {
  const AxesBox& box = r.axes_box();
  const Camera& cam = r.camera();
  std::map<int, std::vector<double>> values;
  std::map<int, std::vector<const OverlayItem*>> ticks;
  for (const OverlayItem& item : r.overlay_items()) {
    if (item.kind != OverlayKind::kTick && item.kind != OverlayKind::kAxisName) continue;
    EXPECT_GE(item.axis, 0) << "\"" << item.text << "\" has no axis";
    for (const PixelRect& s : r.scene_boxes()) {
      EXPECT_FALSE(item.box.Overlaps(s, 0)) << "\"" << item.text << "\" of axis " << item.axis << " covers an aircraft or ring at ["
                                            << s.x0 << ", " << s.x1 << "] x [" << s.y0 << ", " << s.y1 << "]";
    }
    if (item.kind != OverlayKind::kTick) continue;
    values[item.axis].push_back(TickValue(item.text));
    ticks[item.axis].push_back(&item);
  }
  std::array<int, 3> count{0, 0, 0};
  for (auto& [a, v] : values) {
    count[a] = static_cast<int>(v.size());
    std::sort(v.begin(), v.end());
    for (size_t i = 2; i < v.size(); ++i) {
      EXPECT_NEAR(v[i] - v[i - 1], v[1] - v[0], 1e-6 * std::abs(v[1] - v[0]))
          << "axis " << a << ": ticks " << v[i - 2] << ", " << v[i - 1] << ", " << v[i] << " are not evenly spaced";
    }
  }
  // Corners: along-track with cross-track at (lo, lo); cross-track with the
  // vertical at the vertical's foot. An axis is drawn if it has labels.
  const Eigen::Vector2f xy = Pixel(cam, box.AxisEnd(0, 0), W, H), yz = Pixel(cam, box.AxisEnd(2, 0), W, H);
  const double signs[3] = {box.cruise.sign[0], box.cruise.sign[1], 1.0};
  for (const auto& [a, items] : ticks) {
    float widest = 0;
    for (const OverlayItem* t : items) widest = std::max(widest, t->box.x1 - t->box.x0);
    const float lh = items.front()->box.y1 - items.front()->box.y0;
    std::vector<std::pair<Eigen::Vector2f, float>> corners;
    if ((a == 0 && ticks.count(1)) || (a == 1 && ticks.count(0))) corners.emplace_back(xy, 1.4f * lh);
    if ((a == 1 && ticks.count(2)) || (a == 2 && ticks.count(1))) corners.emplace_back(yz, 1.4f * lh + 0.9f * widest);
    for (const OverlayItem* t : items) {
      const Eigen::Vector2f at = Pixel(cam, box.OnAxis(a, TickValue(t->text) / signs[a]), W, H);
      for (const auto& [c, clear] : corners) {
        EXPECT_GE((at - c).norm(), clear) << "axis " << a << ": tick " << t->text << " at a corner shared with another axis";
      }
    }
  }
  // Each axis name stands by its own axis: nearer to it than to any other
  // axis drawn on the image; a floor axis' ticks are on its outer side,
  // away from the box's middle (halfway up above the floor's centre: its
  // inner side is under the flight).
  const float top_z = box.display.DisplayFromTrack(box.hi_track_m).z();
  const Eigen::Vector2f middle = Pixel(cam, Eigen::Vector3f(cam.target.x(), cam.target.y(), 0.5f * (box.floor_z + top_z)), W, H);
  Eigen::Vector2f ends[3][2];
  for (int a = 0; a < 3; ++a) {
    for (int e = 0; e < 2; ++e) ends[a][e] = Pixel(cam, box.AxisEnd(a, e), W, H);
  }
  auto distance = [&](int a, const Eigen::Vector2f& p) {
    const Eigen::Vector2f d = ends[a][1] - ends[a][0];
    const float u = std::clamp((p - ends[a][0]).dot(d) / std::max(d.squaredNorm(), 1e-6f), 0.0f, 1.0f);
    return (ends[a][0] + u * d - p).norm();
  };
  auto side = [&](int a, const Eigen::Vector2f& p) {
    const Eigen::Vector2f d = ends[a][1] - ends[a][0], q = p - ends[a][0];
    return d.x() * q.y() - d.y() * q.x();
  };
  for (const OverlayItem& item : r.overlay_items()) {
    if (item.axis < 0) continue;
    const Eigen::Vector2f c(0.5f * (item.box.x0 + item.box.x1), 0.5f * (item.box.y0 + item.box.y1));
    const float lh = item.box.y1 - item.box.y0;
    if (item.kind == OverlayKind::kAxisName) {
      for (int o = 0; o < 3; ++o) {
        if (o == item.axis || (ends[o][1] - ends[o][0]).norm() < 2 * lh) continue;  // not drawn: seen end-on
        EXPECT_LT(distance(item.axis, c), distance(o, c)) << "\"" << item.text << "\" stands nearer axis " << o;
      }
    }
    if (item.kind == OverlayKind::kTick && item.axis < 2) {
      EXPECT_LT(side(item.axis, c) * side(item.axis, middle), 0.0f)
          << "tick " << item.text << " of axis " << item.axis << " is on the floor's side";
    }
  }
  return count;
}

class ShippedSceneAxes : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedSceneAxes, TicksAreRegularClearOfCornersAircraftAndRings) {
  auto ctx = CreateGlContext(Backend::kOsmesa);
  MeshData mesh = LoadShippedMesh(false);
  const std::string name = GetParam();
  const Scenario s = LoadSceneFile(std::string(UAVFORM_SOURCE_DIR) + "/scenes/" + name + ".toml");
  const test::TempDir dir(name);
  SimulateToFolder(dir, s);
  const RunData run = LoadRunFolder(dir);
  NormalizeMesh(mesh, {}, run.length_m, 0.37);
  const std::pair<int, int> sizes[] = {{1920, 1080}, {640, 360}, {1080, 1920}, {320, 180}, {180, 320}};
  for (View view : {View::kInertial, View::kRelative}) {
    for (CameraPreset camera : {CameraPreset::kAuto, CameraPreset::kSide, CameraPreset::kTop}) {
      for (const auto& [w, h] : sizes) {
        RenderOptions o;
        o.width = w;
        o.height = h;
        o.msaa_samples = 1;
        o.camera = camera;
        FrameRenderer r(run, mesh, view, o);
        RgbImage img;
        for (double t : {run.t_begin_s, 0.5 * (run.t_begin_s + run.t_end_s), run.t_end_s}) {
          SCOPED_TRACE(std::string(ToString(view)) + " camera " + std::to_string(static_cast<int>(camera)) + " " +
                       std::to_string(w) + "x" + std::to_string(h) + " t = " + std::to_string(t));
          r.Render(t, img);
          const std::array<int, 3> n = CheckAxes(r, w, h);
          // Every aircraft is drawn large enough to see (1.6 % of the larger
          // side at the formation's centre; 30 % less allowed for perspective
          // and the aircraft's angle), and the auto camera keeps the flight
          // off the legend.
          const float visible_px = std::max(12.0f, 0.016f * std::max(w, h));
          for (const PixelRect& b : r.scene_boxes()) {
            if (&b - r.scene_boxes().data() >= static_cast<long>(run.uavs.size())) break;  // the rings follow the aircraft
            EXPECT_GE(std::max(b.x1 - b.x0, b.y1 - b.y0), 0.7f * visible_px)
                << "an aircraft too small to see: " << b.x1 - b.x0 << " x " << b.y1 - b.y0 << " px";
            if (camera != CameraPreset::kAuto) continue;
            for (const OverlayItem& item : r.overlay_items()) {
              if (item.kind == OverlayKind::kLegend || item.kind == OverlayKind::kSwatch) {
                EXPECT_FALSE(item.box.Overlaps(b, 0)) << "legend row \"" << item.text << "\" over an aircraft";
              }
            }
          }
          if (camera == CameraPreset::kAuto && w * h >= 1280 * 720 && t == run.t_end_s) {
            // The floor's axes are labelled at the end of every run seen from
            // the auto camera (the cross-track axis is short in the inertial
            // view: one tick may be all that keeps clear of its corners).
            EXPECT_GE(n[0], 2) << "along-track ticks";
            EXPECT_GE(n[1], 1) << "cross-track ticks";
          }
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, ShippedSceneAxes,
                         ::testing::Values("paper_hexagon", "paper_literal", "echelon_climb", "swarm_64", "vee_nine"),
                         [](const ::testing::TestParamInfo<const char*>& i) { return std::string(i.param); });

}  // namespace
}  // namespace uavform::render
