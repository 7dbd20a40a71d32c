// Snapshot tests: small renders of hand-made states against committed goldens
// (tests/render/golden/, tolerance in its README). Label: gl.
#include <gtest/gtest.h>

#include <fstream>
#include <memory>

#include "render/frame_renderer.hpp"
#include "render/gl_context.hpp"
#include "render/mesh.hpp"
#include "run/run_data.hpp"
#include "render_test_util.hpp"

namespace uavform::render {
namespace {

// Leader banked +30 deg (turning toward +y), a follower level and climbing
// 5 deg, a third descending with negative bank.
std::vector<test::HandUav> Uavs() {
  return {{"L", true, 0, {0, 0, 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.52},
          {"f1", false, 1, {-15, 15, 497}, {30, 0, 2.6}, 0.087, 0.0, 0.09, 0.0},
          {"f2", false, 2, {-15, -15, 503}, {30, 0, -1.5}, -0.05, 0.0, 0.09, -0.35}};
}
std::vector<Eigen::Vector3d> Slots() { return {{-10, 12, 0}, {-10, -12, 0}}; }

class Snapshot : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ctx_ = CreateGlContext(Backend::kOsmesa).release();
    dir_ = std::make_unique<test::TempDir>("snapshot");
    test::WriteHandRun(*dir_, Uavs(), Slots());
    run_ = new RunData(LoadRunFolder(*dir_));
    mesh_ = new MeshData(LoadShippedMesh());
    NormalizeMesh(*mesh_, {}, 3.048, 0.37);
  }
  static void TearDownTestSuite() {
    delete mesh_;
    delete run_;
    dir_.reset();
    delete ctx_;
  }
  static RenderOptions Small() {
    RenderOptions o;
    o.width = 320;
    o.height = 180;
    o.trail_s = 1.0;
    o.mesh_scale = 2.0;
    return o;
  }
  static RgbImage Render(View v, const RenderOptions& o, double t = 2.0) {
    FrameRenderer r(*run_, *mesh_, v, o);
    RgbImage img;
    r.Render(t, img);
    return img;
  }
  static GlContext* ctx_;
  static std::unique_ptr<test::TempDir> dir_;
  static RunData* run_;
  static MeshData* mesh_;
};
GlContext* Snapshot::ctx_ = nullptr;
std::unique_ptr<test::TempDir> Snapshot::dir_;
RunData* Snapshot::run_ = nullptr;
MeshData* Snapshot::mesh_ = nullptr;

TEST_F(Snapshot, InertialAutoCamera) { test::ExpectMatchesGolden("inertial_auto", Render(View::kInertial, Small())); }

TEST_F(Snapshot, RelativeWithSlots) { test::ExpectMatchesGolden("relative_slots", Render(View::kRelative, Small())); }

TEST_F(Snapshot, BankedAircraftFromBehind) {
  // One aircraft banked +30 deg, seen from behind: its left (+y) wing, on the
  // left of the image, must be the low one, the lift tilted toward +y.
  const test::TempDir dir("bank");
  test::WriteHandRun(dir, {{"B", true, 0, {0, 0, 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.52}});
  const RunData run = LoadRunFolder(dir);
  RenderOptions o = Small();
  o.camera = CameraPreset::kChase;
  o.mesh_scale = 0;
  o.trail_s = 0.3;
  FrameRenderer r(run, *mesh_, View::kInertial, o);
  RgbImage img;
  r.Render(2.0, img);
  test::ExpectMatchesGolden("bank_from_behind", img);
}

TEST_F(Snapshot, TopCameraMidTrail) {
  RenderOptions o = Small();
  o.camera = CameraPreset::kTop;
  o.overlay = false;
  test::ExpectMatchesGolden("relative_top", Render(View::kRelative, o, 1.3));
}

TEST_F(Snapshot, SameInputGivesBitIdenticalPixels) {
  const RgbImage a = Render(View::kInertial, Small()), b = Render(View::kInertial, Small());
  EXPECT_TRUE(CompareImages(a, b).identical);
}

TEST_F(Snapshot, FramebufferHonoursMaxSamples) {
  GLint max_samples = 0;
  Gl().GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  EXPECT_GE(max_samples, 1);
  RenderOptions o = Small();
  o.msaa_samples = 64;  // clamped, not an error
  EXPECT_NO_THROW(Render(View::kInertial, o));
}

TEST_F(Snapshot, AutomaticScaleKeepsNeighboursApartUnlessTooSmallToSee) {
  // 16 UAVs on a 4 x 4 grid flying 3 km in 2 s, drawn at 1280 x 720 with
  // the cross-track stretched x4 (so that the binding neighbours are those
  // one spacing apart along the track). By hand (docs/rendering.md,
  // "Aircraft scale"): the scene's extent is about 3.7 km, so a fraction
  // 0.045 of it is about x55; two aircraft d apart along the track touch at
  // d / 3.048 m, of which 80 % is allowed; a drawn aircraft must be
  // 0.016 x 1280 = 20.5 px long, about x22 here.
  //  - 300 m apart: 0.8 x 98 = 78 > 55, the fraction sets it;
  //  - 150 m apart: floor(0.8 x 150 / 3.048) = 39;
  //  - 10 m apart: 2 would be 2 px long, so visibility sets it (>= 20 px).
  auto grid = [](double spacing_m) {
    std::vector<test::HandUav> u;
    for (int i = 0; i < 16; ++i) {
      u.push_back({"u" + std::to_string(i), i == 0, i, {-spacing_m * (i % 4), spacing_m * (i / 4), 500}, {1500, 0, 0},
                   0.0, 0.0, 0.09, 0.0});
    }
    return u;
  };
  RenderOptions o;
  o.stretch = 4;
  o.msaa_samples = 1;
  auto scale_of = [&](double spacing_m, float* drawn_px) {
    const test::TempDir dir("grid" + std::to_string(static_cast<int>(spacing_m)));
    test::WriteHandRun(dir, grid(spacing_m));
    const RunData run = LoadRunFolder(dir);
    FrameRenderer r(run, *mesh_, View::kInertial, o);
    if (drawn_px) {
      RgbImage img;
      r.Render(2.0, img);
      *drawn_px = 1e9f;
      for (const PixelRect& b : r.scene_boxes()) *drawn_px = std::min(*drawn_px, std::max(b.x1 - b.x0, b.y1 - b.y0));
    }
    return r.mesh_scale();
  };
  const double sparse = scale_of(300, nullptr), medium = scale_of(150, nullptr);
  float drawn_px = 0;
  const double dense = scale_of(10, &drawn_px);
  RecordProperty("scale_sparse", std::to_string(sparse));
  RecordProperty("scale_dense", std::to_string(dense));
  EXPECT_GE(sparse, 45.0);
  EXPECT_LE(sparse, 78.0);
  EXPECT_EQ(medium, 39.0);
  EXPECT_GT(dense, 2.0);
  EXPECT_GE(drawn_px, 0.9f * 0.016f * 1280) << "the dense grid's aircraft are too small to see";
}

TEST_F(Snapshot, ChaseCameraKeepsEveryUavInView) {
  // Followers 40 m either side of the leader, outside their slots 16 m away
  // (a reconfiguration's start): the chase camera must back off until both
  // are in the picture (framing the slots alone would leave both out). Followers
  // are blue and orange.
  const test::TempDir dir("chase");
  test::WriteHandRun(dir,
                     {{"L", true, 0, {0, 0, 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.0},
                      {"f1", false, 1, {0, 40, 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.0},
                      {"f2", false, 2, {0, -40, 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.0}},
                     Slots());
  const RunData run = LoadRunFolder(dir);
  RenderOptions o = Small();
  o.camera = CameraPreset::kChase;
  o.mesh_scale = 0;
  o.overlay = false;
  o.trail_s = 0.5;
  o.width = 640;
  o.height = 360;
  FrameRenderer r(run, *mesh_, View::kInertial, o);
  RgbImage img;
  r.Render(2.0, img);
  int blue = 0, orange = 0;
  for (size_t i = 0; i < img.rgb.size(); i += 3) {
    const int R = img.rgb[i], G = img.rgb[i + 1], B = img.rgb[i + 2];
    blue += B > R + 50 && B > G + 20;                  // Tableau blue (31, 119, 180), shaded
    orange += R > G + 50 && G > B + 40 && R > 150;     // Tableau orange (255, 127, 14), shaded
  }
  RecordProperty("blue_pixels", std::to_string(blue));
  RecordProperty("orange_pixels", std::to_string(orange));
  EXPECT_GT(blue, 20);
  EXPECT_GT(orange, 20);
}

TEST(GlBackends, OsmesaAndEglRenderTheSameSnapshot) {
  const test::TempDir dir("backends");
  test::WriteHandRun(dir, Uavs(), Slots());
  const RunData run = LoadRunFolder(dir);
  MeshData mesh = LoadShippedMesh();
  NormalizeMesh(mesh, {}, 3.048, 0.37);
  RenderOptions o;
  o.width = 320;
  o.height = 180;
  o.mesh_scale = 2.0;
  RgbImage images[2];
  std::string describe[2];
  const Backend backends[2] = {Backend::kOsmesa, Backend::kEgl};
  for (int i = 0; i < 2; ++i) {
    auto ctx = CreateGlContext(backends[i]);
    describe[i] = ctx->Describe();
    FrameRenderer r(run, mesh, View::kInertial, o);
    r.Render(2.0, images[i]);
  }
  const CompareResult c = CompareImages(images[0], images[1], test::SnapshotTolerance());
  std::printf("osmesa: %s\negl:    %s\nosmesa vs egl: %s\n", describe[0].c_str(), describe[1].c_str(), c.Describe().c_str());
  RecordProperty("bit_identical", c.identical ? "yes" : "no");
  EXPECT_TRUE(c.match) << c.Describe();
}

}  // namespace
}  // namespace uavform::render
