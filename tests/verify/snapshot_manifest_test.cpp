// snapshot.json: round trip, the notes that explain differences, time
// names, version parsing and the file hash. Label: render.
#include "verify/snapshot_manifest.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "../test_files.hpp"

namespace uavform::verify {
namespace {

namespace fs = std::filesystem;

SnapshotManifest Sample() {
  SnapshotManifest m;
  m.uavform_version = "0.1.0";
  m.renderer = {"osmesa", "OpenGL 4.5 (Core Profile) Mesa 22.3.6; llvmpipe (LLVM 15.0.6, 256 bits)", "22.3.6", "15.0.6",
                "2",      "",       "2.12.1", "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "adadfef763426946"};
  m.size = "320x180";
  m.views = {"inertial", "relative"};
  m.times_s = {0, 30.5, 60};
  m.options = {{"camera", "auto"}, {"mesh_scale", "0"}};
  m.scene = "paper_hexagon";
  m.trajectory_fnv1a64 = "0123456789abcdef";
  m.images = {"inertial/t_0.png", "relative/t_30.5.png"};
  return m;
}

TEST(SnapshotManifest, RoundTripsThroughJson) {
  const SnapshotManifest m = Sample();
  const SnapshotManifest r = ParseManifest(ManifestJson(m), "x");
  EXPECT_EQ(ManifestJson(r), ManifestJson(m));
  EXPECT_EQ(r.renderer.gl, m.renderer.gl);
  EXPECT_EQ(r.times_s, m.times_s);
  EXPECT_EQ(r.options, m.options);  // in the order written
  EXPECT_EQ(r.images, m.images);
  EXPECT_TRUE(ManifestNotes(m, r).empty());
}

TEST(SnapshotManifest, RejectsOtherFilesWithTheirName) {
  try {
    ParseManifest("{\"format\": \"something else\"}", "base/snapshot.json");
    ADD_FAILURE();
  } catch (const ManifestError& e) {
    EXPECT_EQ(std::string(e.what()),
              "base/snapshot.json: not a uavform snapshot.json: \"format\" is not \"uavform snapshot 1\"");
  }
  EXPECT_THROW(ParseManifest("{", "x"), ManifestError);
  EXPECT_THROW(ParseManifest("{\"format\": \"uavform snapshot 1\"}", "x"), ManifestError);  // keys missing
}

// A hand-edited manifest: the key that is missing or of the wrong type is
// named by its path, not left to the JSON library's words.
TEST(SnapshotManifest, AMissingOrMistypedKeyIsNamed) {
  const std::string good = ManifestJson(Sample());
  auto error = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at == std::string::npos) return std::string();
    text.replace(at, from.size(), to);
    try {
      ParseManifest(text, "b/snapshot.json");
    } catch (const ManifestError& e) {
      return std::string(e.what());
    }
    return std::string("(parsed)");
  };
  EXPECT_EQ(error("\"size\":", "\"sizes\":"), "b/snapshot.json: not a uavform snapshot.json: size is missing");
  EXPECT_EQ(error("\"size\": \"", "\"size\": 1, \"x\": \""), "b/snapshot.json: not a uavform snapshot.json: size is number, not a string");
  EXPECT_EQ(error("\"backend\":", "\"back\":"), "b/snapshot.json: not a uavform snapshot.json: renderer.backend is missing");
  EXPECT_EQ(error("\"scene\": \"", "\"scene\": [], \"y\": \""), "b/snapshot.json: not a uavform snapshot.json: input.scene is array, not a string");
  EXPECT_EQ(error("\"camera\": \"", "\"camera\": 3, \"z\": \""), "b/snapshot.json: not a uavform snapshot.json: options.camera is number, not a string");
}

// A snapshot.json that is not a file is refused unread: a FIFO would block
// `snapshot` in open(), and /dev/zero would be read until memory ran out.
TEST(SnapshotManifest, AManifestThatIsNotAFileIsRefusedUnread) {
  const ::uavform::test::TempDir d("manifest_fifo");
  ::uavform::test::FifoThatUnblocks fifo(d / "snapshot.json");
  ASSERT_TRUE(fifo.ok());
  for (const fs::path& p : {d / "snapshot.json", fs::path("/dev/zero")}) {
    try {
      ReadManifest(p);
      ADD_FAILURE() << p;
    } catch (const ManifestError& e) {
      EXPECT_EQ(std::string(e.what()), p.string() + ": cannot read: it is not a regular file (a FIFO, socket or device)");
    }
  }
  // A manifest is a few kB: one over 16 MiB is refused by its size, before
  // it is read (a 1 GiB sparse file would take 2.1 GB and 17 s to parse).
  { std::ofstream(d / "big.json") << "{"; }
  fs::resize_file(d / "big.json", 1ULL << 30);
  try {
    ReadManifest(d / "big.json");
    ADD_FAILURE();
  } catch (const ManifestError& e) {
    EXPECT_EQ(std::string(e.what()), (d / "big.json").string() + ": 1073741824 bytes, more than the 16 MiB of any snapshot manifest");
  }
}

TEST(SnapshotManifest, NotesSayWhatDiffers) {
  const SnapshotManifest base = Sample();
  SnapshotManifest now = Sample();
  now.renderer.gl = "OpenGL 4.5 (Core Profile) Mesa 25.0.7; llvmpipe (LLVM 19.1.7, 256 bits)";
  now.renderer.environment = "LP_PERF=no_mipmap";
  now.options[1].second = "2";
  now.trajectory_fnv1a64 = "fedcba9876543210";
  const std::vector<std::string> notes = ManifestNotes(base, now);
  ASSERT_EQ(notes.size(), 3u);
  EXPECT_EQ(notes[0],
            "renderer differs: gl OpenGL 4.5 (Core Profile) Mesa 22.3.6; llvmpipe (LLVM 15.0.6, 256 bits) (baseline), "
            "OpenGL 4.5 (Core Profile) Mesa 25.0.7; llvmpipe (LLVM 19.1.7, 256 bits) (this run); environment (none) "
            "(baseline), LP_PERF=no_mipmap (this run). Images from another Mesa, LLVM, FreeType or font may differ by "
            "more than the tolerance.");
  EXPECT_EQ(notes[1], "options differ: mesh_scale 0 (baseline), 2 (this run).");
  EXPECT_EQ(notes[2],
            "input differs: trajectory_fnv1a64 0123456789abcdef (baseline), fedcba9876543210 (this run). The simulation "
            "or the run folder changed, so the images show another flight.");
  now = Sample();
  now.options.push_back({"stretch", "1"});
  now.times_s = {0, 60};
  now.uavform_version = "0.2.0";
  EXPECT_EQ(ManifestNotes(base, now, "A", "B"),
            (std::vector<std::string>{"options differ: times_s 0,30.5,60 (A), 0,60 (B); stretch (none) (A), 1 (B).",
                                      "version differs: uavform 0.1.0 (A), 0.2.0 (B)."}));
}

TEST(SnapshotManifest, TimesAreNamedToTheMicrosecond) {
  EXPECT_EQ(FormatSnapshotTime(0), "0");
  EXPECT_EQ(FormatSnapshotTime(-0.0), "0");
  EXPECT_EQ(FormatSnapshotTime(30.5), "30.5");
  EXPECT_EQ(FormatSnapshotTime(0.1 + 0.2), "0.3");
  EXPECT_EQ(FormatSnapshotTime(-1.25), "-1.25");
  EXPECT_EQ(FormatSnapshotTime(60), "60");
  EXPECT_EQ(FormatSnapshotTime(1.0000004), "1");
  EXPECT_EQ(FormatSnapshotTime(1.0000006), "1.000001");
  EXPECT_EQ(FormatSnapshotTime(1234.000001), "1234.000001");
}

TEST(SnapshotManifest, MesaAndLlvmVersionsComeFromTheGlString) {
  EXPECT_EQ(MesaAndLlvmVersions("OpenGL 4.5 (Core Profile) Mesa 22.3.6; llvmpipe (LLVM 15.0.6, 256 bits)"),
            std::make_pair(std::string("22.3.6"), std::string("15.0.6")));
  EXPECT_EQ(MesaAndLlvmVersions("OpenGL 4.6.0 NVIDIA 535.54; NVIDIA GeForce"), std::make_pair(std::string(), std::string()));
}

TEST(SnapshotManifest, FileHashIsFnv1a64) {
  // Reference values of the FNV-1a 64-bit test suite (Fowler, Noll, Vo).
  const ::uavform::test::TempDir dir("fnv");
  std::ofstream(dir / "empty").close();
  std::ofstream(dir / "a") << "a";
  std::ofstream(dir / "foobar") << "foobar";
  EXPECT_EQ(FileFnv1a64(dir / "empty"), "cbf29ce484222325");
  EXPECT_EQ(FileFnv1a64(dir / "a"), "af63dc4c8601ec8c");
  EXPECT_EQ(FileFnv1a64(dir / "foobar"), "85944171f73967e8");
  EXPECT_THROW(FileFnv1a64(dir / "none"), std::runtime_error);
}

TEST(SnapshotManifest, OnlySnapshotImageNamesAreListed) {
  EXPECT_TRUE(IsSnapshotImageName("inertial/t_0.png"));
  EXPECT_TRUE(IsSnapshotImageName("relative/t_30.500000.png"));
  EXPECT_FALSE(IsSnapshotImageName("../../precious.txt"));
  EXPECT_FALSE(IsSnapshotImageName("/etc/passwd"));
  EXPECT_FALSE(IsSnapshotImageName("inertial/../t_0.png"));
  EXPECT_FALSE(IsSnapshotImageName("inertial/t_0.png/x"));
}

}  // namespace
}  // namespace uavform::verify
