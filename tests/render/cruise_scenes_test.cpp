// Scenes whose cruise is not along +x (tests/render/scenes/:
// vee_nine flying west and north), simulated and rendered at 1280 x 720 as
// a user would see them. Label: gl.
#include <gtest/gtest.h>

#include <set>

#include "render/frame_renderer.hpp"
#include "render/gl_context.hpp"
#include "render/mesh.hpp"
#include "run/run_data.hpp"
#include "render_test_util.hpp"
#include "sim/closed_loop.hpp"
#include "sim/run_output.hpp"
#include "sim/scene_file.hpp"

namespace uavform::render {
namespace {

// Frame 900 at 30 fps (t = 30 s) of each scene: its inertial view must be
// stretched across its track (at stretch 1, vee_north's nine trails are one
// thin line), and in both views the three axis names must be drawn inside
// the image, clear of every other text.
TEST(CruiseScenes, VeeWestAndNorthAreFramedAlongTrackWithTheirAxesNamed) {
  auto ctx = CreateGlContext(Backend::kOsmesa);
  MeshData mesh = LoadShippedMesh(true);
  NormalizeMesh(mesh, {}, 3.048, 0.37);
  for (const char* name : {"vee_west", "vee_north"}) {
    SCOPED_TRACE(name);
    const Scenario s = LoadSceneFile(std::string(UAVFORM_SOURCE_DIR) + "/tests/render/scenes/" + name + ".toml");
    const test::TempDir dir(name);
    SimulateToFolder(dir, s);
    const RunData run = LoadRunFolder(dir);
    for (View view : {View::kInertial, View::kRelative}) {
      SCOPED_TRACE(ToString(view));
      RenderOptions o;
      FrameRenderer r(run, mesh, view, o);
      RgbImage img;
      r.Render(30.0, img);
      if (view == View::kInertial) {
        EXPECT_GE(r.stretch(), 3.0);
      }
      std::set<std::string> names;
      const auto& items = r.overlay_items();
      for (size_t i = 0; i < items.size(); ++i) {
        const PixelRect& b = items[i].box;
        if (items[i].kind == OverlayKind::kAxisName) names.insert(items[i].text);
        EXPECT_TRUE(b.x0 >= 0 && b.y0 >= 0 && b.x1 <= o.width && b.y1 <= o.height) << "\"" << items[i].text << "\" leaves the image";
        for (size_t j = 0; j < i; ++j) {
          EXPECT_FALSE(b.Overlaps(items[j].box, 0)) << "\"" << items[i].text << "\" overlaps \"" << items[j].text << "\"";
        }
      }
      EXPECT_EQ(names, (std::set<std::string>{"x (m)", "y (m)", "z (m)"}));
    }
  }
}

}  // namespace
}  // namespace uavform::render
