// run/line_reader.hpp: lines as written (CR LF, blank, unterminated), lines
// longer than the read buffer, the 16 MiB refusal, and comma splitting.

#include "run/line_reader.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "../test_files.hpp"
#include "run/run_error.hpp"

namespace uavform::run {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> ReadAll(const fs::path& p, std::vector<size_t>* numbers = nullptr, bool* unterminated = nullptr) {
  LineReader in(p);
  std::vector<std::string> lines;
  std::string_view line;
  while (in.Next(line)) {
    lines.emplace_back(line);
    if (numbers) numbers->push_back(in.line_number());
    if (unterminated) *unterminated = in.last_line_unterminated();
  }
  return lines;
}

TEST(LineReader, LinesComeAsWrittenWithoutTheirEndings) {
  const test::TempDir dir("line_reader_plain");
  const fs::path p = dir.path() / "f.csv";
  std::ofstream(p, std::ios::binary) << "a,b\r\nbb\n\nlast";
  std::vector<size_t> numbers;
  bool unterminated = false;
  EXPECT_EQ(ReadAll(p, &numbers, &unterminated), (std::vector<std::string>{"a,b", "bb", "", "last"}));
  EXPECT_EQ(numbers, (std::vector<size_t>{1, 2, 3, 4}));
  EXPECT_TRUE(unterminated);
  std::ofstream(p, std::ios::binary) << "x\n";
  EXPECT_EQ(ReadAll(p, nullptr, &unterminated), (std::vector<std::string>{"x"}));
  EXPECT_FALSE(unterminated);
  std::ofstream(p, std::ios::binary).flush();  // empty
  EXPECT_TRUE(ReadAll(p).empty());
}

TEST(LineReader, ALineLongerThanTheBufferIsReadWhole) {
  const test::TempDir dir("line_reader_long");
  const fs::path p = dir.path() / "f.csv";
  // A small first line sizes the buffer by the file; then 3 MiB, across
  // several 1 MiB reads, then a short line.
  const std::string big(3u << 20, 'q');
  std::ofstream(p, std::ios::binary) << "h\n" << big << "\nend\n";
  const std::vector<std::string> lines = ReadAll(p);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1].size(), big.size());
  EXPECT_EQ(lines[1], big);
  EXPECT_EQ(lines[2], "end");
}

TEST(LineReader, ALineOverSixteenMebibytesIsRefusedWithItsNumber) {
  const test::TempDir dir("line_reader_endless");
  const fs::path p = dir.path() / "f.csv";
  {
    std::ofstream f(p, std::ios::binary);
    f << "first\n";
    const std::string block(1u << 20, 'z');
    for (int i = 0; i < 17; ++i) f << block;
  }
  try {
    ReadAll(p);
    FAIL() << "a 17 MiB line was read";
  } catch (const RunFolderError& e) {
    EXPECT_EQ(std::string(e.what()),
              p.string() + ":2: line: longer than 16 MiB without a newline (not a CSV of uavform's)");
  }
}

TEST(LineReader, AMissingFileOrAFolderIsRefusedNamingIt) {
  const test::TempDir dir("line_reader_missing");
  EXPECT_THROW(LineReader(dir.path() / "none.csv"), RunFolderError);
  try {
    LineReader r(dir.path());
    FAIL();
  } catch (const RunFolderError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(dir.path().string() + ": cannot read: ", 0), 0u) << e.what();
  }
}

TEST(LineReader, SplitFieldsCountsEveryFieldAndStoresUpToMax) {
  std::string_view f[3];
  EXPECT_EQ(SplitFields("a,,b", f, 3), 3u);
  EXPECT_EQ(f[0], "a");
  EXPECT_EQ(f[1], "");
  EXPECT_EQ(f[2], "b");
  std::string_view g[2];
  EXPECT_EQ(SplitFields("1,2,3,4", g, 2), 4u);  // the extra fields are counted, not stored
  EXPECT_EQ(g[1], "2");
  EXPECT_EQ(SplitFields("", f, 3), 1u);  // one empty field
  EXPECT_EQ(f[0], "");
  EXPECT_EQ(SplitFields("x,", f, 3), 2u);
  EXPECT_EQ(f[1], "");
}

}  // namespace
}  // namespace uavform::run
