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

// `render SCENE` of a simulation that ends in envelope_exit exits 3 (the
// README's status for a run that stopped early, as `run` gives), and the
// frames of what was simulated are rendered.
TEST(CliRender, RenderOfARunThatStoppedEarlyExitsThree) {
  const TempDir dir("render_stopped");
  std::ofstream(dir / "b.toml") << Replace(SceneB(), "t_end_s = 20.0", "t_end_s = 5.0\nv_min_mps = 30.0");
  const CliResult r = Exec("render " + (dir / "b.toml").string() + " --out " + (dir / "o").string() + kTinyRender);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("simulation stopped early: UAV "), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "o" / "frames" / "relative" / "frame_000000.png"));
}

// Renders of the paper run finish, every frame written, twice in a row. The
// full run matters: frames drawn on two threads, each with its own OSMesa
// context, crash inside Mesa 22.3's llvmpipe (SIGSEGV in 29 of 30 such
// renders), while the test suite's smaller runs pass.
TEST(CliRender, RendersOfThePaperRunFinishWithEveryFrame) {
  const TempDir dir("paper_small");
  ASSERT_EQ(Exec("simulate --out " + (dir / "run").string()).status, 0);
  for (int i = 0; i < 2; ++i) {
    const CliResult r = Exec("render " + (dir / "run").string() + " --out " + (dir / "o").string() +
                             " --size 160x96 --fps 2 --view inertial --no-stills");
    ASSERT_EQ(r.status, 0) << "render " << i << ": " << r.err;
  }
  int frames = 0;
  for (const auto& e : fs::directory_iterator(dir / "o" / "frames" / "inertial")) frames += e.path().extension() == ".png";
  EXPECT_EQ(frames, 121);  // 60 s at 2 fps, both ends
}

// airframe.cg_fraction is the mesh's pivot: frames with 0.05 and 0.95
// differ.
TEST(CliRender, CgFractionChangesTheRenderedAircraft) {
  const TempDir dir("cg");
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
}

// `render --at T` writes a still of time T in each view, named after T,
// with the overlay and mesh of the frames: with the full mesh given to both,
// the still at t = 12 s is the pixels of frame 24 at 2 frames/s (the frame
// path and the still path agree). Bad times are bad input before anything
// is simulated or drawn.
TEST(CliRender, RenderAtWritesStillsOfThoseTimesAsTheFramesDrawThem) {
  const TempDir dir("render_at");
  ASSERT_EQ(Exec("simulate --out " + (dir / "run").string()).status, 0);
  const std::string mesh = " --mesh " + std::string(UAVFORM_SOURCE_DIR) + "/assets/cessna172_0p35.glb";
  const std::string run = (dir / "run").string(), out = (dir / "o").string();
  CliResult r = Exec("render " + run + " --out " + out + " --size 160x96 --at 12,0.5" + mesh);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* name : {"inertial_t12.png", "inertial_t0.5.png", "relative_t12.png", "relative_t0.5.png"}) {
    EXPECT_TRUE(fs::exists(dir / "o" / name)) << name;
  }
  EXPECT_FALSE(fs::exists(dir / "o" / "frames")) << "--at draws no frames";
  EXPECT_FALSE(fs::exists(dir / "o" / "inertial.png")) << "--at draws no final still";
  r = Exec("render " + run + " --out " + (dir / "f").string() + " --size 160x96 --fps 2 --frames 24:25 --no-stills" + mesh);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* view : {"inertial", "relative"}) {
    const std::string frame = (dir / "f" / "frames" / view / "frame_000024.png").string();
    const std::string still = (dir / "o" / (std::string(view) + "_t12.png")).string();
    const CliResult c = Exec("compare " + frame + " " + still + " --tolerance 0 --min-pass 1 --max-mean 0");
    EXPECT_EQ(c.status, 0) << view << ": " << c.out << c.err;
  }
  r = Exec("render " + run + " --out " + out + " --at 75");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: --at 75: outside the run (the run spans 0 to 60 s)\n");
  r = Exec("render " + run + " --out " + out + " --at 1,x");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--at: \"x\" (entry 2 of \"1,x\") is not a time in seconds"), std::string::npos) << r.err;
  r = Exec("render " + run + " --out " + out + " --at 1 --frames 0:2");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--at"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace uavform::test
