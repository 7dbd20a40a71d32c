// io/atomic_write.hpp: the destination appears whole or not at all.

#include "io/atomic_write.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace uavform::io {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const char* name) {
  const fs::path d = fs::temp_directory_path() / ("uavform_io_" + std::string(name) + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int EntriesIn(const fs::path& d) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++n;
  return n;
}

TEST(AtomicWrite, TemporarySitsBesideTheFileAndKeepsItsExtension) {
  EXPECT_EQ(TemporaryPathFor("/a/b/inertial.mp4"), fs::path("/a/b/.inertial.tmp.mp4"));
  EXPECT_EQ(TemporaryPathFor("out/summary.json"), fs::path("out/.summary.tmp.json"));
  EXPECT_EQ(TemporaryPathFor("README"), fs::path(".README.tmp"));
}

TEST(AtomicWrite, WritesTheTextAndLeavesNoTemporary) {
  const fs::path d = FreshDir("text");
  WriteFileAtomic(d / "a.csv", "t_s,x\n0,1\n");
  EXPECT_EQ(Slurp(d / "a.csv"), "t_s,x\n0,1\n");
  WriteFileAtomic(d / "a.csv", "replaced");
  EXPECT_EQ(Slurp(d / "a.csv"), "replaced");
  EXPECT_EQ(EntriesIn(d), 1);
  fs::remove_all(d);
}

TEST(AtomicWrite, AFailingWriterLeavesTheOldFileAndNoTemporary) {
  const fs::path d = FreshDir("fail");
  WriteFileAtomic(d / "f.png", "old");
  EXPECT_THROW(WriteAtomically(d / "f.png", "test",
                               [](const fs::path& tmp) {
                                 std::ofstream(tmp) << "half";
                                 throw std::runtime_error("disk full");
                               }),
               std::runtime_error);
  EXPECT_EQ(Slurp(d / "f.png"), "old");
  EXPECT_EQ(EntriesIn(d), 1);
  fs::remove_all(d);
}

TEST(AtomicWrite, AWriterThatWritesNothingIsAnErrorNamingTheCaller) {
  const fs::path d = FreshDir("nothing");
  try {
    WriteAtomically(d / "g.svg", "PlotFigure(g)", [](const fs::path&) {});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "PlotFigure(g): nothing was written to " + (d / ".g.tmp.svg").string());
  }
  EXPECT_EQ(EntriesIn(d), 0);
  fs::remove_all(d);
}

TEST(AtomicWrite, AMissingFolderIsAnErrorNamingTheFile) {
  const fs::path d = FreshDir("missing") / "no" / "such";
  try {
    WriteFileAtomic(d / "w.csv", "x", "WriteRunOutputs()");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("WriteRunOutputs(): cannot write " + (d / ".w.tmp.csv").string() + ": ", 0), 0u) << m;
  }
  fs::remove_all(d.parent_path().parent_path());
}

}  // namespace
}  // namespace uavform::io
