// io/data_files.hpp: the data folders in their documented order, relative
// to the running binary (this test's own executable), and the one-line
// message naming every place looked in.

#include "io/data_files.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "../test_files.hpp"
#include "io/bad_input.hpp"

namespace uavform::io {
namespace {

namespace fs = std::filesystem;
using ::uavform::test::TempDir;

// The folder of this test executable, found independently of /proc.
fs::path TestBinaryDir() { return fs::canonical(UAVFORM_TEST_BINARY_DIR); }

class DataFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* v = std::getenv("UAVFORM_DATA_DIR")) saved_ = v;
    unsetenv("UAVFORM_DATA_DIR");
  }
  void TearDown() override {
    if (saved_) setenv("UAVFORM_DATA_DIR", saved_->c_str(), 1);
    else unsetenv("UAVFORM_DATA_DIR");
  }
  std::optional<std::string> saved_;
};

// This test's binary is in build/tests/, not a build folder's top (no
// CMakeCache.txt there): only the place beside it applies.
TEST_F(DataFiles, BesideTheBinaryAndTheBuildTreeOnlyInABuildFolder) {
  const fs::path bin = TestBinaryDir();
  ASSERT_FALSE(fs::exists(bin / "CMakeCache.txt"));
  const std::vector<fs::path> dirs = DataDirs();
  ASSERT_EQ(dirs.size(), 1u);
  EXPECT_EQ(dirs[0], (bin.parent_path() / "share" / "uavform").lexically_normal());
}

TEST_F(DataFiles, TheVariableComesFirstAndAnEmptyOneIsUnset) {
  const TempDir dir("data_files");
  setenv("UAVFORM_DATA_DIR", dir.path().c_str(), 1);
  std::vector<fs::path> dirs = DataDirs();
  ASSERT_EQ(dirs.size(), 2u);
  EXPECT_EQ(dirs[0], dir.path());
  setenv("UAVFORM_DATA_DIR", "", 1);
  EXPECT_EQ(DataDirs().size(), 1u);
}

TEST_F(DataFiles, TheFirstPlaceThatHasTheFileWins) {
  const TempDir dir("data_files");
  fs::create_directories(dir / "studies");
  std::ofstream(dir / "studies" / "x.toml") << "name = 1\n";
  setenv("UAVFORM_DATA_DIR", dir.path().c_str(), 1);
  EXPECT_EQ(FindDataFile("studies/x.toml", "shipped study"), dir / "studies" / "x.toml");
}

TEST_F(DataFiles, AMissingFileIsOneLineNamingEveryPlace) {
  const fs::path bin = TestBinaryDir();
  try {
    FindDataFile("studies/none.toml", "shipped study");
    FAIL() << "found studies/none.toml";
  } catch (const BadInput& e) {
    EXPECT_EQ(std::string(e.what()), "no shipped study studies/none.toml: looked in $UAVFORM_DATA_DIR (not set), " +
                                         (bin.parent_path() / "share" / "uavform").string());
  }
  const TempDir dir("data_files");
  setenv("UAVFORM_DATA_DIR", dir.path().c_str(), 1);
  try {
    FindDataFile("studies/none.toml", "shipped study");
    FAIL() << "found studies/none.toml";
  } catch (const BadInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("no shipped study studies/none.toml: looked in $UAVFORM_DATA_DIR=" +
                                              dir.path().string() + ", ", 0), 0u)
        << e.what();
  }
  setenv("UAVFORM_DATA_DIR", (dir / "none").c_str(), 1);
  try {
    FindDataFile("studies/none.toml", "shipped study");
    FAIL() << "found studies/none.toml";
  } catch (const BadInput& e) {
    EXPECT_NE(std::string(e.what()).find("$UAVFORM_DATA_DIR=" + (dir / "none").string() + " (not a folder), "),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace uavform::io
