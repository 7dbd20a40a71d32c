// io/read_file.hpp: only a file is read; a folder, FIFO or device is
// refused before it is opened, with what it is.

#include "io/read_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <stdexcept>

#include "../test_files.hpp"

namespace uavform::io {
namespace {

namespace fs = std::filesystem;
using ::uavform::test::TempDir;

std::string ErrorOf(const fs::path& p) {
  try {
    ReadWholeFile(p);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ReadFile, AFileIsReadWholeAndAFileLinkIsAFile) {
  const TempDir d("read_whole");
  const std::string bytes("line 1\nwith a \0 byte\n", 21);
  std::ofstream(d / "a.json", std::ios::binary) << bytes;
  fs::create_symlink(d / "a.json", d / "link.json");
  EXPECT_EQ(ReadWholeFile(d / "a.json"), bytes);
  EXPECT_EQ(ReadWholeFile(d / "link.json"), bytes);
  EXPECT_EQ(WhyNotAFile(d / "a.json"), "");
  EXPECT_EQ(WhyNotAFile(d / "link.json"), "");
}

// A FIFO, a folder or a device is refused before it is opened: a FIFO as
// study.json would block `study merge` and `figures` in open().
TEST(ReadFile, WhatIsNotAFileIsRefusedBeforeOpening) {
  const TempDir d("read_not_a_file");
  ASSERT_EQ(::mkfifo((d / "fifo.json").c_str(), 0600), 0);
  fs::create_directories(d / "folder.json");
  EXPECT_EQ(ErrorOf(d / "fifo.json"), (d / "fifo.json").string() + ": cannot read: it is not a regular file (a FIFO, socket or device)");
  EXPECT_EQ(ErrorOf(d / "folder.json"), (d / "folder.json").string() + ": cannot read: it is a folder, not a file");
  EXPECT_EQ(ErrorOf("/dev/zero"), "/dev/zero: cannot read: it is not a regular file (a FIFO, socket or device)");
  EXPECT_EQ(ErrorOf(d / "none.json"), (d / "none.json").string() + ": cannot read: No such file or directory");
}

}  // namespace
}  // namespace uavform::io
