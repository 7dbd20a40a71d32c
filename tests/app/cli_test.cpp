// Runs the uavform executable as a user would.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

namespace fs = std::filesystem;

struct CliResult {
  int status;
  std::string out, err;
};

CliResult Exec(const std::string& args) {
  // CTest runs tests in parallel processes: give each call its own files.
  static int calls = 0;
  const std::string tag = std::to_string(getpid()) + "_" + std::to_string(calls++);
  const fs::path dir = fs::temp_directory_path();
  const fs::path out = dir / ("uavform_cli_out_" + tag + ".txt"), err = dir / ("uavform_cli_err_" + tag + ".txt");
  const std::string cmd = std::string(UAVFORM_EXE) + " " + args + " > " + out.string() + " 2> " + err.string();
  const int raw = std::system(cmd.c_str());
  auto slurp = [](const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  CliResult r{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
  fs::remove(out);
  fs::remove(err);
  return r;
}

TEST(Cli, VersionAndHelp) {
  const CliResult v = Exec("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_EQ(v.out.rfind("uavform ", 0), 0u);
  const CliResult h = Exec("--help");
  EXPECT_EQ(h.status, 0);
  EXPECT_NE(h.out.find("simulate"), std::string::npos);
}

TEST(Cli, BadSceneExitsWithStatus2OneLineAndWritesNothing) {
  const fs::path dir = fs::temp_directory_path() / "uavform_cli_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scene = dir / "bad.toml";
  std::ofstream(scene) << "[airframe]\nmass_kg = -1\n[formation]\nslots_m = [[1,0,0]]\n"
                          "[[uav]]\nid = \"a\"\nposition_m = [0,0,0]\n[[uav]]\nid = \"b\"\nposition_m = [1,0,0]\n";
  const fs::path out = dir / "out";
  const CliResult r = Exec("simulate " + scene.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "uavform: error: " + scene.string() + ":2: airframe.mass_kg: must be positive, got -1\n");
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(Cli, SimulateWritesTheRunFolder) {
  const fs::path out = fs::temp_directory_path() / "uavform_cli_run";
  fs::remove_all(out);
  const CliResult r = Exec("simulate " + std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_hexagon.toml --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("leader s4"), std::string::npos) << r.out;
  for (const char* f : {"trajectory.csv", "w.csv", "summary.json"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  fs::remove_all(out);
}

}  // namespace
