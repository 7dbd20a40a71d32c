// The command line's render paths (they need an OpenGL context: label gl).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_util.hpp"

namespace uavform::test {
namespace {

namespace fs = std::filesystem;

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

constexpr const char* kTinyRender = " --view relative --size 160x90 --fps 2 --no-stills";

// Issue 12 item 2: `render SCENE` exited 0 although the simulation ended in
// envelope_exit (the README says 3, and `run` did it).
TEST(CliRender, RenderOfARunThatStoppedEarlyExitsThree) {
  const fs::path dir = FreshDir("render_stopped");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 5.0\nv_min_mps = 30.0");
  const CliResult r = Exec("render " + (dir / "b.toml").string() + " --out " + (dir / "o").string() + kTinyRender);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("simulation stopped early: UAV "), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "o" / "frames" / "relative" / "frame_000000.png"));
  fs::remove_all(dir);
}

// Issue 12 item 14: airframe.cg_fraction was accepted and ignored (frames
// with 0.05 and 0.95 were byte-identical). It is the mesh's pivot now.
TEST(CliRender, CgFractionIsAcceptedAndIgnoredRegression) {
  const fs::path dir = FreshDir("cg");
  std::string frames[2];
  const char* cg[2] = {"0.05", "0.95"};
  for (int k = 0; k < 2; ++k) {
    const fs::path scene = dir / ("cg" + std::to_string(k) + ".toml");
    std::ofstream(scene) << Replace(Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 1.0"), "[flight]",
                                    std::string("[airframe]\ncg_fraction = ") + cg[k] + "\n[flight]");
    const fs::path out = dir / ("o" + std::to_string(k));
    const CliResult r = Exec("render " + scene.string() + " --out " + out.string() + kTinyRender + " --mesh-scale 3");
    ASSERT_EQ(r.status, 0) << r.err;
    frames[k] = Bytes(out / "frames" / "relative" / "frame_000000.png");
    ASSERT_FALSE(frames[k].empty());
  }
  EXPECT_TRUE(frames[0] != frames[1]) << "frames with cg_fraction 0.05 and 0.95 are byte-identical";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uavform::test
