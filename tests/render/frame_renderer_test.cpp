// FrameRenderer: the views, cameras, overlay layout and colours, checked on
// the pixels (and on the overlay's boxes) of renders of hand-made runs.
// Label: gl.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "render/frame_renderer.hpp"
#include "render/gl_context.hpp"
#include "render/mesh.hpp"
#include "run/run_data.hpp"
#include "render_test_util.hpp"

namespace uavform::render {
namespace {

namespace fs = std::filesystem;
using test::HandRunExtras;
using test::HandUav;

constexpr double kDeg = M_PI / 180;

HandRunExtras FrameMovingAt(const Eigen::Vector3d& v_mps) {
  HandRunExtras e;
  e.frame_velocity_mps = v_mps;
  return e;
}
// On-screen position of an aircraft against the grid: within a pixel.
constexpr double kPositionTolerancePx = 1.0;
// Drawn attitude against the drawn path, measured as the turn of the mesh's
// principal axis against a level one (pixels and shading: a degree or two).
constexpr double kAttitudeToleranceDeg = 3.0;
// WCAG 2 contrast ratios: 4.5 for text, 3 for graphics.
constexpr double kTextContrast = 4.5;
constexpr double kGraphicsContrast = 3.0;

struct Rgb {
  int r, g, b;
};
Rgb At(const RgbImage& img, int x, int y) {
  const size_t i = 3 * (static_cast<size_t>(y) * img.width + x);
  return {img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]};
}
// WCAG 2 relative luminance and contrast ratio, from the sRGB levels.
double RelativeLuminance(const Rgb& c) {
  auto lin = [](int v) {
    const double s = v / 255.0;
    return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
  };
  return 0.2126 * lin(c.r) + 0.7152 * lin(c.g) + 0.0722 * lin(c.b);
}
double Contrast(const Rgb& a, const Rgb& b) {
  const double la = RelativeLuminance(a), lb = RelativeLuminance(b);
  return (std::max(la, lb) + 0.05) / (std::min(la, lb) + 0.05);
}
bool IsBlue(const Rgb& c) { return c.b > c.r + 50 && c.b > c.g + 20; }  // Tableau blue, shaded

// Leader, a climbing and a descending follower, flying along +x.
std::vector<HandUav> Trio(double speed_mps = 30) {
  return {{"L", true, 0, {0, 0, 500}, {speed_mps, 0, 0}, 0.0, 0.0, 0.09, 0.2},
          {"f1", false, 1, {-15, 15, 497}, {speed_mps, 0, 2.6}, 0.087, 0.0, 0.09, 0.0},
          {"f2", false, 2, {-15, -15, 503}, {speed_mps, 0, -1.5}, -0.05, 0.0, 0.09, -0.35}};
}
std::vector<Eigen::Vector3d> TrioSlots(double turned_rad = 0) {
  const Eigen::AngleAxisd R(turned_rad, Eigen::Vector3d::UnitZ());
  return {R * Eigen::Vector3d(-10, 12, 0), R * Eigen::Vector3d(-10, -12, 0)};
}

// The paper's shape: a leader and six followers on a hexagon of 30 m.
std::vector<HandUav> Hexagon() {
  std::vector<HandUav> u{{"s4", true, 0, {0, 0, 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.0}};
  for (int k = 0; k < 6; ++k) {
    const double a = k * 60 * kDeg;
    u.push_back({"s" + std::to_string(k < 3 ? k + 1 : k + 2), false, k + 1,
                 {30 * std::cos(a), 30 * std::sin(a), 500 + 10.0 * (k % 3 - 1)}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.0});
  }
  return u;
}
std::vector<Eigen::Vector3d> HexagonSlots() {
  std::vector<Eigen::Vector3d> s;
  for (int k = 0; k < 6; ++k) s.emplace_back(28 * std::cos(k * 60 * kDeg), 28 * std::sin(k * 60 * kDeg), 0);
  return s;
}

class FrameRendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ctx_ = CreateGlContext(Backend::kOsmesa).release();
    mesh_ = new MeshData(LoadShippedMesh());
    NormalizeMesh(*mesh_, {}, 3.048, 0.37);
  }
  static void TearDownTestSuite() {
    delete mesh_;
    delete ctx_;
  }
  static RunData MakeRun(const std::string& name, const std::vector<HandUav>& uavs,
                         const std::vector<Eigen::Vector3d>& slots = {}, const HandRunExtras& extras = {}) {
    const test::TempDir dir(name);
    test::WriteHandRun(dir, uavs, slots, extras);
    return LoadRunFolder(dir);
  }
  static RenderOptions Options(int w, int h) {
    RenderOptions o;
    o.width = w;
    o.height = h;
    return o;
  }
  static RgbImage Render(const RunData& run, View v, const RenderOptions& o, double t = 2.0,
                         std::vector<OverlayItem>* items = nullptr, double* stretch = nullptr) {
    FrameRenderer r(run, *mesh_, v, o);
    RgbImage img;
    r.Render(t, img);
    if (items) *items = r.overlay_items();
    if (stretch) *stretch = r.stretch();
    return img;
  }
  static GlContext* ctx_;
  static MeshData* mesh_;
};
GlContext* FrameRendererTest::ctx_ = nullptr;
MeshData* FrameRendererTest::mesh_ = nullptr;

// The inertial view is drawn in the frame of the cruise direction, so a
// flight turned by any angle (with its frame velocity) gives the same
// picture and the same stretch: a cruise along y is stretched across its
// track like one along x, not drawn at stretch 1 as a thin line of trails.
TEST_F(FrameRendererTest, InertialViewOfACruiseAlongYIsStretchedAlongTrack) {
  const Eigen::Vector3d v_frame(600, 0, 0);
  RenderOptions o = Options(480, 270);
  o.overlay = false;
  o.trail_s = 0;
  double stretch_east = 0;
  const RgbImage east = Render(MakeRun("east", Trio(600), TrioSlots(), FrameMovingAt(v_frame)), View::kInertial, o, 2.0, nullptr, &stretch_east);
  EXPECT_GE(stretch_east, 4.0);
  for (const double heading_deg : {90.0, 180.0, 270.0, 30.0}) {
    SCOPED_TRACE("heading " + std::to_string(heading_deg) + " deg");
    const double a = heading_deg * kDeg;
    const Eigen::Vector3d v = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) * v_frame;
    double stretch = 0;
    const RgbImage turned = Render(MakeRun("turned", test::Turned(Trio(600), a), TrioSlots(a), FrameMovingAt(v)), View::kInertial, o, 2.0,
                                   nullptr, &stretch);
    EXPECT_EQ(stretch, stretch_east);
    const CompareResult c = CompareImages(turned, east, test::SnapshotTolerance());
    EXPECT_TRUE(c.match) << c.Describe();
  }
}

// The relative view's chase camera looks along the leader's heading, not
// along +x whatever the heading (which would show vee_north from the side,
// vee_west from the front). With the frame at rest the relative view is the
// inertial one, whose chase camera follows the leader's heading; and a
// turned flight gives the same picture.
TEST_F(FrameRendererTest, RelativeChaseCameraLooksAlongTheLeadersHeading) {
  RenderOptions o = Options(480, 270);
  o.overlay = false;
  o.camera = CameraPreset::kChase;
  o.trail_s = 0.5;
  const std::vector<HandUav> north = test::Turned(Trio(), 90 * kDeg);
  const RunData at_rest = MakeRun("rest", north, {}, FrameMovingAt(Eigen::Vector3d::Zero()));
  const CompareResult same = CompareImages(Render(at_rest, View::kRelative, o), Render(at_rest, View::kInertial, o),
                                           test::SnapshotTolerance());
  EXPECT_TRUE(same.match) << "relative against inertial chase view, frame at rest: " << same.Describe();

  const RgbImage east = Render(MakeRun("east", Trio(), TrioSlots()), View::kRelative, o);
  for (const double heading_deg : {90.0, 180.0}) {
    SCOPED_TRACE("heading " + std::to_string(heading_deg) + " deg");
    const double a = heading_deg * kDeg;
    const Eigen::Vector3d v = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(30, 0, 0);
    const RunData turned = MakeRun("turned", test::Turned(Trio(), a), TrioSlots(a), FrameMovingAt(v));
    const CompareResult c = CompareImages(Render(turned, View::kRelative, o), east, test::SnapshotTolerance());
    EXPECT_TRUE(c.match) << c.Describe();
  }
}

// Every overlay element is laid out, not only the tick labels: at every
// size each must lie inside the image, clear of every other (the title
// clear of the time, the converged line of the legend rows, axis names and
// the note not cut off), and cover drawn text.
struct LayoutCase {
  int width, height;
  View view;
  CameraPreset camera;
};
std::string Name(const LayoutCase& c) {
  const char* cams[] = {"auto", "chase", "top", "side"};
  return std::to_string(c.width) + "x" + std::to_string(c.height) + "_" + ToString(c.view) + "_" +
         cams[static_cast<int>(c.camera)];
}
void PrintTo(const LayoutCase& c, std::ostream* os) { *os << Name(c); }
class OverlayLayoutTest : public FrameRendererTest, public ::testing::WithParamInterface<LayoutCase> {};

TEST_P(OverlayLayoutTest, OverlayTextNeverOverlapsOrLeavesTheImage) {
  const LayoutCase& c = GetParam();
  HandRunExtras extras;
  extras.scene = "paper_hexagon";
  extras.w_csv = true;
  extras.t_converged_s = 1.0;
  const RunData run = MakeRun("layout", Hexagon(), HexagonSlots(), extras);
  RenderOptions o = Options(c.width, c.height);
  o.camera = c.camera;
  std::vector<OverlayItem> items;
  const RgbImage img = Render(run, c.view, o, 2.0, &items);
  ASSERT_FALSE(items.empty());
  std::set<OverlayKind> kinds;
  std::set<std::string> names;
  const Rgb bg = At(img, 0, 0);
  for (size_t i = 0; i < items.size(); ++i) {
    const PixelRect& b = items[i].box;
    kinds.insert(items[i].kind);
    if (items[i].kind == OverlayKind::kAxisName) names.insert(items[i].text);
    EXPECT_TRUE(b.x0 >= 0 && b.y0 >= 0 && b.x1 <= c.width && b.y1 <= c.height)
        << "\"" << items[i].text << "\" [" << b.x0 << ", " << b.x1 << "] x [" << b.y0 << ", " << b.y1 << "] leaves the image";
    for (size_t j = 0; j < i; ++j) {
      EXPECT_FALSE(b.Overlaps(items[j].box, 0)) << "\"" << items[i].text << "\" overlaps \"" << items[j].text << "\"";
    }
    if (items[i].kind != OverlayKind::kSwatch && b.x1 <= c.width && b.y1 <= c.height && b.x0 >= 0 && b.y0 >= 0) {
      // The box covers drawn text: some pixel in it contrasts with the background.
      double best = 1;
      for (int y = static_cast<int>(b.y0); y < static_cast<int>(b.y1); ++y) {
        for (int x = static_cast<int>(b.x0); x < static_cast<int>(b.x1); ++x) best = std::max(best, Contrast(At(img, x, y), bg));
      }
      EXPECT_GT(best, 3.0) << "no text in the box of \"" << items[i].text << "\"";
    }
  }
  EXPECT_TRUE(kinds.count(OverlayKind::kTime)) << "the time is always shown";
  if (c.width >= 320 && c.height >= 180) {
    for (OverlayKind k : {OverlayKind::kTitle, OverlayKind::kW, OverlayKind::kNote, OverlayKind::kLegend}) {
      EXPECT_TRUE(kinds.count(k)) << "element " << static_cast<int>(k) << " missing";
    }
  }
  if (c.width >= 500 && c.height >= 500) {
    EXPECT_TRUE(kinds.count(OverlayKind::kConverged));
    const auto legend_rows = std::count_if(items.begin(), items.end(), [](const OverlayItem& i) { return i.kind == OverlayKind::kLegend; });
    EXPECT_EQ(legend_rows, 7) << "every UAV in the legend";
    const std::set<std::string> all{"x (m)", "y (m)", "z (m)"};
    if (c.camera == CameraPreset::kAuto) {
      EXPECT_EQ(names, all);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Sizes, OverlayLayoutTest,
    ::testing::Values(LayoutCase{1280, 720, View::kInertial, CameraPreset::kAuto}, LayoutCase{1280, 720, View::kRelative, CameraPreset::kAuto},
                      LayoutCase{500, 900, View::kInertial, CameraPreset::kAuto}, LayoutCase{500, 900, View::kRelative, CameraPreset::kAuto},
                      LayoutCase{640, 360, View::kRelative, CameraPreset::kTop}, LayoutCase{640, 360, View::kInertial, CameraPreset::kSide},
                      LayoutCase{640, 360, View::kRelative, CameraPreset::kChase}, LayoutCase{320, 180, View::kInertial, CameraPreset::kAuto},
                      LayoutCase{320, 180, View::kRelative, CameraPreset::kAuto}, LayoutCase{160, 120, View::kInertial, CameraPreset::kAuto},
                      LayoutCase{160, 120, View::kRelative, CameraPreset::kAuto}, LayoutCase{3840, 2160, View::kInertial, CameraPreset::kAuto},
                      LayoutCase{3840, 2160, View::kRelative, CameraPreset::kAuto}),
    [](const ::testing::TestParamInfo<LayoutCase>& i) { return Name(i.param); });

// The font size follows both dimensions: following the height alone, a
// 500 x 900 portrait frame would get bigger text than a 1280 x 720 one;
// following the 16:9 height of its width, a 1080 x 1920 one would get the
// text of 1080 x 607, too small for a phone.
TEST_F(FrameRendererTest, OverlayFontFollowsBothDimensions) {
  const RunData run = MakeRun("font", Trio(), TrioSlots());
  auto time_height = [&](int w, int h) {
    std::vector<OverlayItem> items;
    Render(run, View::kInertial, Options(w, h), 2.0, &items);
    for (const auto& i : items) {
      if (i.kind == OverlayKind::kTime) return i.box.y1 - i.box.y0;
    }
    return 0.0f;
  };
  const float landscape = time_height(1280, 720), portrait = time_height(500, 900);
  EXPECT_GT(landscape, 0);
  EXPECT_LE(portrait, landscape);
  // A frame turned on its side keeps its text size.
  EXPECT_EQ(time_height(1080, 1920), time_height(1920, 1080));
}

// --msaa 1 is one sample, which draws hard edges: along a grid line every
// pixel is the line's colour or the background, with no blend of the two.
TEST_F(FrameRendererTest, MsaaOneIsSingleSample) {
  const RunData run = MakeRun("msaa", Trio(), TrioSlots());
  RenderOptions o = Options(320, 180);
  o.overlay = false;
  auto blends = [](const RgbImage& img) {
    // Pixels strictly between white and the grid colour (204, 209, 219).
    int n = 0;
    for (int y = 0; y < img.height; ++y) {
      for (int x = 0; x < img.width; ++x) {
        const Rgb c = At(img, x, y);
        const double s = (255 - c.r) / 51.0;
        if (s < 0.15 || s > 0.85) continue;
        n += std::abs(255 - 46 * s - c.g) <= 2 && std::abs(255 - 36 * s - c.b) <= 2;
      }
    }
    return n;
  };
  o.msaa_samples = 1;
  FrameRenderer one(run, *mesh_, View::kInertial, o);
  o.msaa_samples = 4;
  FrameRenderer four(run, *mesh_, View::kInertial, o);
  RgbImage a, b;
  one.Render(2.0, a);
  four.Render(2.0, b);
  RecordProperty("samples_asked_1", std::to_string(one.msaa_samples()));
  RecordProperty("samples_asked_4", std::to_string(four.msaa_samples()));
  EXPECT_EQ(one.msaa_samples(), 1);
  EXPECT_GT(four.msaa_samples(), 1);
  EXPECT_FALSE(CompareImages(a, b).identical);
  EXPECT_EQ(blends(a), 0);
  EXPECT_GT(blends(b), 50);
}

// A stretched relative view says so on the image.
TEST_F(FrameRendererTest, RelativeViewStretchIsShownOnTheImage) {
  const RunData run = MakeRun("stretch", Trio(), TrioSlots());
  RenderOptions o = Options(640, 360);
  o.stretch = 3;
  std::vector<OverlayItem> items;
  double stretch = 0;
  Render(run, View::kRelative, o, 2.0, &items, &stretch);
  bool said = false;
  for (const auto& i : items) said |= i.kind == OverlayKind::kNote && i.text.find("stretched \xC3\x97" "3") != std::string::npos;
  EXPECT_EQ(stretch, 3.0);
  EXPECT_TRUE(said) << "the note must say that the view is stretched x3";
}

// In a stretched view the aircraft is posed along its drawn, stretched path,
// like its trail: a 20 deg descent drawn x3 plunges at 47.5 deg, and the
// aircraft with it. Seen from the side, the aircraft must be turned against
// a level one by the drawn path's angle, atan(3 tan 20 deg).
TEST_F(FrameRendererTest, StretchedViewPosesTheAircraftAlongItsDrawnPath) {
  const double k = 3;
  // Angle (deg, positive nose down) of the long axis of the aircraft's
  // pixels: the largest connected patch of dark pixels whose eight
  // neighbours are dark too (thin lines such as the axes and the drop line
  // drop out, and the shadow on the floor is a separate patch).
  auto long_axis_deg = [&](double gamma) {
    const RunData run = MakeRun("pose", {{"L", true, 0, {0, 0, 500}, {30 * std::cos(gamma), 0, 30 * std::sin(gamma)}, gamma, 0.0, 0.0, 0.0}});
    RenderOptions o = Options(640, 360);
    o.overlay = false;
    o.camera = CameraPreset::kSide;
    o.stretch = k;
    o.mesh_scale = 6;
    o.trail_s = 0.05;
    const RgbImage img = Render(run, View::kInertial, o, 1.0);
    auto dark = [&](int x, int y) { return RelativeLuminance(At(img, x, y)) < 0.3; };
    const int w = img.width, h = img.height;
    std::vector<char> core(static_cast<size_t>(w) * h, 0);
    for (int y = 1; y + 1 < h; ++y) {
      for (int x = 1; x + 1 < w; ++x) {
        bool all = true;
        for (int dy = -1; dy <= 1 && all; ++dy) {
          for (int dx = -1; dx <= 1 && all; ++dx) all = dark(x + dx, y + dy);
        }
        core[static_cast<size_t>(y) * w + x] = all;
      }
    }
    std::vector<Eigen::Vector2d> pts;
    for (int start = 0; start < w * h; ++start) {
      if (!core[start]) continue;
      std::vector<Eigen::Vector2d> patch;
      std::vector<int> stack{start};
      core[start] = 0;
      while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        patch.emplace_back(i % w, i / w);
        for (const int j : {i - 1, i + 1, i - w, i + w}) {
          if (j >= 0 && j < w * h && core[j]) {
            core[j] = 0;
            stack.push_back(j);
          }
        }
      }
      if (patch.size() > pts.size()) pts = std::move(patch);
    }
    EXPECT_GT(pts.size(), 100u);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    const Eigen::Vector2d axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvectors().col(1);
    return std::atan(axis.y() / axis.x()) / kDeg;  // screen y grows downward
  };
  const double level = long_axis_deg(0), descending = long_axis_deg(-20 * kDeg);
  const double expected_deg = std::atan(k * std::tan(20 * kDeg)) / kDeg;
  RecordProperty("level_deg", std::to_string(level));
  RecordProperty("descending_deg", std::to_string(descending));
  EXPECT_NEAR(descending - level, expected_deg, kAttitudeToleranceDeg);
}

// --camera top is orthographic: a UAV's on-screen position does not depend
// on its altitude and lies on the grid lines through its x and y. (In a
// perspective view, aircraft high above the grid sit outward of their grid
// coordinates.)
TEST_F(FrameRendererTest, TopCameraIsOrthographic) {
  auto run_with = [&](double z_a) {
    // B and C fix the box; A (blue, the first follower) is at x = y = 100 m.
    return MakeRun("top", {{"B", true, 0, {-120, -120, 440}, {0.001, 0, 0}, 0.0, 0.0, 0.0, 0.0},
                           {"A", false, 1, {100, 100, z_a}, {0.001, 0, 0}, 0.0, 0.0, 0.0, 0.0},
                           {"C", false, 2, {120, 120, 510}, {0.001, 0, 0}, 0.0, 0.0, 0.0, 0.0}});
  };
  RenderOptions o = Options(640, 640);
  o.overlay = false;
  o.camera = CameraPreset::kTop;
  o.stretch = 1;
  o.mesh_scale = 4;
  o.trail_s = 0.05;
  struct Found {
    double x = 0, y = 0;
  };
  auto centre_of_a = [&](const RgbImage& img) {
    // Nose along +x (to the right); the mesh runs from 0.63 L behind the CG
    // to 0.37 L ahead of it and is symmetric about its x-z plane.
    int x0 = img.width, x1 = -1, y0 = img.height, y1 = -1;
    for (int y = 0; y < img.height; ++y) {
      for (int x = 0; x < img.width; ++x) {
        if (!IsBlue(At(img, x, y))) continue;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
    }
    return Found{x0 + 0.63 * (x1 + 1 - x0), 0.5 * (y0 + y1 + 1)};
  };
  auto nearest_grid_line = [&](const RgbImage& img, double at, bool column) {
    // Grid lines (204, 209, 219) cross the floor: columns or rows with many such pixels.
    const int n = column ? img.width : img.height, len = column ? img.height : img.width;
    double best = 1e9;
    for (int i = 0; i < n; ++i) {
      int hits = 0;
      for (int j = 0; j < len; ++j) {
        const Rgb c = column ? At(img, i, j) : At(img, j, i);
        hits += std::abs(c.r - 204) < 14 && std::abs(c.g - 209) < 14 && std::abs(c.b - 219) < 14;
      }
      if (hits > len / 4 && std::abs(i + 0.5 - at) < std::abs(best - at)) best = i + 0.5;
    }
    return best;
  };
  const RgbImage high = Render(run_with(505), View::kInertial, o, 0.0), low = Render(run_with(445), View::kInertial, o, 0.0);
  const Found h = centre_of_a(high), l = centre_of_a(low);
  RecordProperty("high_px", std::to_string(h.x) + "," + std::to_string(h.y));
  RecordProperty("low_px", std::to_string(l.x) + "," + std::to_string(l.y));
  EXPECT_NEAR(h.x, l.x, kPositionTolerancePx);
  EXPECT_NEAR(h.y, l.y, kPositionTolerancePx);
  EXPECT_NEAR(h.x, nearest_grid_line(high, h.x, true), kPositionTolerancePx);
  EXPECT_NEAR(h.y, nearest_grid_line(high, h.y, false), kPositionTolerancePx);
}

// The legend, which has room for 24 UAVs, lists the leader first: in the
// order of trajectory.csv, swarm_64's leader u62 would not be among them.
TEST_F(FrameRendererTest, LegendListsTheLeaderFirst) {
  std::vector<HandUav> u;
  for (int i = 0; i < 30; ++i) {
    u.push_back({"u" + std::to_string(i), i == 29, i == 29 ? 0 : i + 1, {-20.0 * (i % 6), 20.0 * (i / 6), 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.0});
  }
  const RunData run = MakeRun("legend", u);
  std::vector<OverlayItem> items;
  const RgbImage img = Render(run, View::kInertial, Options(1280, 720), 2.0, &items);
  const OverlayItem* first_row = nullptr;
  const OverlayItem* first_swatch = nullptr;
  for (const auto& i : items) {
    if (!first_row && i.kind == OverlayKind::kLegend) first_row = &i;
    if (!first_swatch && i.kind == OverlayKind::kSwatch) first_swatch = &i;
  }
  ASSERT_TRUE(first_row && first_swatch);
  EXPECT_EQ(first_row->text.rfind("u29", 0), 0u) << "first legend row: " << first_row->text;
  // The swatch is the leader's colour, and it is drawn.
  const Rgb c = At(img, static_cast<int>(0.5f * (first_swatch->box.x0 + first_swatch->box.x1)),
                   static_cast<int>(0.5f * (first_swatch->box.y0 + first_swatch->box.y1)));
  EXPECT_LT(RelativeLuminance(c), 0.05) << "swatch " << c.r << "," << c.g << "," << c.b << " is not the near-black leader";
}

// On a dark --background the overlay and the leader stay readable: text
// must keep WCAG AA contrast (4.5:1) with the background and the leader's
// swatch 3:1 (dark text and a near-black leader would vanish).
TEST_F(FrameRendererTest, DarkBackgroundKeepsOverlayAndLeaderReadable) {
  HandRunExtras extras;
  extras.w_csv = true;
  extras.t_converged_s = 1.0;
  const RunData run = MakeRun("dark", Trio(), TrioSlots(), extras);
  for (View view : {View::kInertial, View::kRelative}) {
    SCOPED_TRACE(ToString(view));
    RenderOptions o = Options(640, 360);
    o.background = {0x20 / 255.0f, 0x30 / 255.0f, 0x40 / 255.0f};
    std::vector<OverlayItem> items;
    const RgbImage img = Render(run, view, o, 2.0, &items);
    const Rgb bg{0x20, 0x30, 0x40};
    ASSERT_FALSE(items.empty());
    bool leader_swatch = true;  // the first swatch is the leader's (Trio's first UAV)
    for (const auto& i : items) {
      if (i.kind == OverlayKind::kSwatch && !leader_swatch) continue;  // followers keep their palette
      if (i.kind == OverlayKind::kSwatch) leader_swatch = false;
      double best = 1;
      for (int y = std::max(0, static_cast<int>(i.box.y0)); y < std::min(img.height, static_cast<int>(i.box.y1)); ++y) {
        for (int x = std::max(0, static_cast<int>(i.box.x0)); x < std::min(img.width, static_cast<int>(i.box.x1)); ++x) {
          best = std::max(best, Contrast(At(img, x, y), bg));
        }
      }
      EXPECT_GE(best, i.kind == OverlayKind::kSwatch ? kGraphicsContrast : kTextContrast)
          << "\"" << i.text << "\" (kind " << static_cast<int>(i.kind) << ")";
    }
  }
}

}  // namespace
}  // namespace uavform::render

namespace uavform::render {
namespace {

// Two UAVs 3 m apart (closer than the default conflict distance, 7 m) and
// a third far off: a red segment joins the pair, its distance is written
// beside it, and the closest-pair line turns red.
TEST_F(FrameRendererTest, APairCloserThanTheConflictDistanceIsMarked) {
  const std::vector<HandUav> u = {{"L", true, 0, {0, 0, 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.0},
                                  {"f1", false, 1, {0, 3, 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.0},
                                  {"f2", false, 2, {-40, -40, 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.0}};
  const RunData run = MakeRun("conflict", u, TrioSlots());
  for (View v : {View::kInertial, View::kRelative}) {
    std::vector<OverlayItem> items;
    const RgbImage img = Render(run, v, Options(640, 360), 1.0, &items);
    const OverlayItem *label = nullptr, *closest = nullptr;
    for (const auto& i : items) {
      if (i.kind == OverlayKind::kConflict) label = &i;
      if (i.kind == OverlayKind::kSeparation) closest = &i;
    }
    ASSERT_TRUE(label) << ToString(v);
    EXPECT_EQ(label->text, "3.00 m");  // rounded as the closest-pair line is
    ASSERT_TRUE(closest) << ToString(v);
    EXPECT_EQ(closest->text, "closest pair 3.00 m (L, f1)");
    // The segment's red (kConflictColor, 0.86 0.10 0.12), which no UAV wears.
    int red = 0;
    for (int y = 0; y < img.height; ++y) {
      for (int x = 0; x < img.width; ++x) {
        const Rgb c = At(img, x, y);
        red += c.r > 180 && c.g < 60 && c.b < 60;
      }
    }
    EXPECT_GT(red, 15) << ToString(v);
  }
  // Far apart: no mark.
  const std::vector<HandUav> far = {{"L", true, 0, {0, 0, 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.0},
                                    {"f1", false, 1, {0, 30, 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.0}};
  std::vector<OverlayItem> items;
  Render(MakeRun("no_conflict", far, TrioSlots()), View::kInertial, Options(640, 360), 1.0, &items);
  for (const auto& i : items) EXPECT_NE(i.kind, OverlayKind::kConflict);
}

// Wind in the run: its speed in the overlay; none without.
TEST_F(FrameRendererTest, TheWindIsShownWhenThereIsAny) {
  HandRunExtras windy;
  windy.wind_mps = Eigen::Vector3d(0, 5, 0);
  for (View v : {View::kInertial, View::kRelative}) {
    std::vector<OverlayItem> items;
    Render(MakeRun("windy", Trio(), TrioSlots(), windy), v, Options(640, 360), 1.0, &items);
    const auto it = std::find_if(items.begin(), items.end(), [](const OverlayItem& i) { return i.kind == OverlayKind::kWind; });
    ASSERT_NE(it, items.end()) << ToString(v);
    EXPECT_EQ(it->text, "wind 5.0 m/s");
  }
  std::vector<OverlayItem> items;
  Render(MakeRun("calm", Trio(), TrioSlots()), View::kInertial, Options(640, 360), 1.0, &items);
  for (const auto& i : items) EXPECT_NE(i.kind, OverlayKind::kWind);
}

}  // namespace
}  // namespace uavform::render
