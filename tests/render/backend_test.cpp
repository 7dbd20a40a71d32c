// The OpenGL backends as loaded at run time: auto prefers OSMesa, falls back
// to EGL when libOSMesa is hidden, a missing backend is one line naming the
// library and its Debian package, and commands that draw nothing never map
// Mesa or LLVM (checked on the real executable). Label: gl.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "render/frame_renderer.hpp"
#include "render/gl_context.hpp"
#include "render/mesh.hpp"
#include "run/run_data.hpp"
#include "render_test_util.hpp"
#include "../test_files.hpp"

namespace uavform::render {
namespace {

namespace fs = std::filesystem;
using ::uavform::test::Slurp;

// A library name that exists nowhere, to hide a backend.
constexpr const char* kHidden = "libOSMesa-hidden-by-uavform-test.so.8";

// Sets an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (old_) {
      setenv(name_, old_->c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

test::ExecResult ExecUavform(std::vector<std::string> args, const std::vector<std::string>& env_extra, const fs::path& dir) {
  args.insert(args.begin(), UAVFORM_EXE);
  return test::Exec(args, env_extra, dir);
}

RgbImage RenderSnapshot(Backend backend, Backend* used) {
  const test::TempDir dir("backend_snapshot");
  test::WriteHandRun(dir, {{"L", true, 0, {0, 0, 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.52},
                           {"f", false, 1, {-15, 15, 497}, {30, 0, 2.6}, 0.087, 0.0, 0.09, 0.0}},
                     {{-10, 12, 0}});
  const RunData run = LoadRunFolder(dir);
  MeshData mesh = LoadShippedMesh();
  NormalizeMesh(mesh, {}, 3.048, 0.37);
  RenderOptions o;
  o.width = 320;
  o.height = 180;
  o.mesh_scale = 2.0;
  auto ctx = CreateGlContext(backend);
  *used = ctx->backend();
  RgbImage img;
  FrameRenderer(run, mesh, View::kRelative, o).Render(1.5, img);
  return img;
}

TEST(GlBackends, AutoPrefersOsmesa) {
  EXPECT_EQ(CreateGlContext(Backend::kAuto)->backend(), Backend::kOsmesa);
}

TEST(GlBackends, EglRendersTheSameImageAsOsmesa) {
  Backend a_used = Backend::kAuto, b_used = Backend::kAuto;
  const RgbImage a = RenderSnapshot(Backend::kOsmesa, &a_used);
  const RgbImage b = RenderSnapshot(Backend::kEgl, &b_used);
  EXPECT_EQ(a_used, Backend::kOsmesa);
  EXPECT_EQ(b_used, Backend::kEgl);
  // Something was drawn: the aircraft and text are not the background.
  int dark = 0;
  for (size_t i = 0; i < b.rgb.size(); i += 3) dark += b.rgb[i] < 128 && b.rgb[i + 1] < 128 && b.rgb[i + 2] < 128;
  EXPECT_GT(dark, 50);
  const CompareResult c = CompareImages(a, b, test::SnapshotTolerance());
  EXPECT_TRUE(c.match) << c.Describe();
}

TEST(GlBackends, AutoFallsBackToEglWhenOsmesaIsHiddenWithTheSamePixels) {
  Backend with_osmesa = Backend::kAuto, without = Backend::kAuto;
  const RgbImage a = RenderSnapshot(Backend::kAuto, &with_osmesa);
  RgbImage b;
  {
    const ScopedEnv hide("UAVFORM_OSMESA_LIBRARY", kHidden);
    EXPECT_THROW(CreateGlContext(Backend::kOsmesa), std::runtime_error);
    b = RenderSnapshot(Backend::kAuto, &without);
  }
  EXPECT_EQ(with_osmesa, Backend::kOsmesa);
  EXPECT_EQ(without, Backend::kEgl);
  const CompareResult c = CompareImages(a, b, test::SnapshotTolerance());
  EXPECT_TRUE(c.identical) << c.Describe();
}

TEST(GlBackends, MissingBackendIsOneLineNamingTheLibraryAndThePackageWithExit1) {
  const test::TempDir dir("missing_backend");
  test::WriteHandRun(dir, {{"L", true, 0, {0, 0, 500}, {30, 0, 0}, 0.0, 0.0, 0.09, 0.0}});
  const std::vector<std::string> render{"render", dir.string(), "--out", (dir / "out").string(), "--no-stills",
                                        "--size", "64x64"};
  const std::string no_file = ": cannot open shared object file: No such file or directory";
  const std::string osmesa = "OSMesa backend: cannot load " + std::string(kHidden) + no_file + " (Debian package libosmesa6)";
  const std::string egl = "EGL backend: cannot load libEGL-hidden.so.1" + no_file + " (Debian packages libegl1 and libegl-mesa0)";
  const std::string hide_osmesa = std::string("UAVFORM_OSMESA_LIBRARY=") + kHidden;
  const std::string hide_egl = "UAVFORM_EGL_LIBRARY=libEGL-hidden.so.1";

  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = render;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  test::ExecResult r = ExecUavform(with({"--backend", "osmesa"}), {hide_osmesa}, dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "uavform: error: " + osmesa + "\n");
  r = ExecUavform(with({"--backend", "egl"}), {hide_egl}, dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "uavform: error: " + egl + "\n");
  r = ExecUavform(render, {hide_osmesa, hide_egl}, dir);  // --backend auto
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.err, "uavform: error: no OpenGL backend starts: " + osmesa + "; " + egl + "\n");
  EXPECT_FALSE(fs::exists(dir / "out")) << "nothing is written when no backend starts";
  // A scene target (render, run, snapshot): the backend is started before the
  // scene is simulated into the output folder, so nothing is written.
  const fs::path scene = fs::path(UAVFORM_SOURCE_DIR) / "scenes" / "paper_hexagon.toml";
  for (const std::vector<std::string>& cmd :
       {std::vector<std::string>{"render", scene.string(), "--out", (dir / "scene_out").string(), "--size", "64x64"},
        std::vector<std::string>{"run", scene.string(), "--out", (dir / "scene_out").string(), "--size", "64x64"},
        std::vector<std::string>{"snapshot", scene.string(), "--out", (dir / "scene_out").string(), "--baseline",
                                 (dir / "baseline").string(), "--update", "--size", "64x64"}}) {
    r = ExecUavform(cmd, {hide_osmesa, hide_egl}, dir);
    EXPECT_EQ(r.status, 1) << cmd[0] << ": " << r.err;
    EXPECT_EQ(r.err, "uavform: error: no OpenGL backend starts: " + osmesa + "; " + egl + "\n") << cmd[0];
    EXPECT_FALSE(fs::exists(dir / "scene_out")) << cmd[0] << " simulated before finding no backend";
  }
  // Auto with OSMesa hidden still renders, through EGL.
  r = ExecUavform(with({"--frames", "0:1"}), {hide_osmesa}, dir);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find(" via egl;"), std::string::npos) << r.out;
}

// The shared objects a run of uavform loaded (LD_DEBUG=files: the loader
// logs each one it maps, at start-up and through dlopen).
std::string LoadedObjects(const std::vector<std::string>& args, const fs::path& dir, int* status) {
  const fs::path log = dir / "ld";
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().rfind("ld.", 0) == 0) fs::remove(e.path());
  }
  const test::ExecResult r = ExecUavform(args, {"LD_DEBUG=files", "LD_DEBUG_OUTPUT=" + log.string()}, dir);
  *status = r.status;
  std::string all;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().rfind("ld.", 0) == 0) all += Slurp(e.path());  // ld.<pid>
  }
  return all;
}

TEST(Startup, CommandsThatDrawNothingDoNotMapMesaOrLlvm) {
  const test::TempDir dir("startup");
  const std::string golden = std::string(UAVFORM_SOURCE_DIR) + "/tests/render/golden/inertial_auto.png";
  const fs::path run = dir / "run";
  // A study of two variants of a 2 s paper scene.
  {
    std::ifstream in(std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_hexagon.toml");
    std::stringstream scene;
    scene << in.rdbuf();
    std::string text = scene.str();
    const std::string end = "t_end_s = 60.0";
    ASSERT_NE(text.find(end), std::string::npos);
    text.replace(text.find(end), end.size(), "t_end_s = 2.0");
    std::ofstream(dir / "b.toml") << text;
    std::ofstream(dir / "s.toml") << "name = \"startup\"\nbase = \"b.toml\"\nsamples = 2\nseed = 1\n[random]\n"
                                     "\"uav.position_m\" = { jitter_normal_m = [1.0, 1.0, 1.0] }\n";
  }
  const std::vector<std::vector<std::string>> commands{
      {"--version"},
      {"--help"},
      {"simulate", "--out", run.string()},
      {"figures", run.string(), "--format", "png"},
      {"compare", golden, golden},
      {"compare", std::string(UAVFORM_SOURCE_DIR) + "/tests/render/golden", std::string(UAVFORM_SOURCE_DIR) + "/tests/render/golden"},
      {"study", (dir / "s.toml").string(), "--out", (dir / "study").string(), "--jobs", "1"},
  };
  for (const auto& args : commands) {
    int status = -1;
    const std::string objects = LoadedObjects(args, dir, &status);
    EXPECT_EQ(status, 0) << args[0];
    EXPECT_NE(objects.find("libstdc++"), std::string::npos) << "LD_DEBUG logged nothing for " << args[0];
    for (const char* lib : {"libLLVM", "libOSMesa", "libEGL", "libGL", "libgallium", "swrast"}) {
      EXPECT_EQ(objects.find(lib), std::string::npos) << args[0] << " mapped " << lib;
    }
  }
  // The check can see them: render maps Mesa and LLVM.
  int status = -1;
  const std::string objects =
      LoadedObjects({"render", run.string(), "--frames", "0:1", "--no-stills", "--size", "64x64", "--view", "inertial"}, dir, &status);
  EXPECT_EQ(status, 0);
  EXPECT_NE(objects.find("libLLVM"), std::string::npos);
  EXPECT_NE(objects.find("libOSMesa"), std::string::npos);
}

}  // namespace
}  // namespace uavform::render
