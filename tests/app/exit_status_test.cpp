// app/exit_status.hpp: the error policy as exit statuses. One type, BadInput
// and what derives from it, means exit 2; a logic error is an internal
// error (exit 1); any other failure is exit 1; a signal wins over a failure
// it caused.

#include "app/exit_status.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <stdexcept>

#include "io/bad_input.hpp"
#include "io/interrupt.hpp"

namespace uavform::app {
namespace {

template <class E>
ExitStatus Of(const E& e, int signal = 0) {
  return ExitStatusOf(std::make_exception_ptr(e), signal);
}

struct DerivedBadInput : BadInput {
  using BadInput::BadInput;
};

TEST(ExitStatus, BadInputAndOnlyBadInputIsExitTwo) {
  EXPECT_EQ(Of(BadInput("f.toml:3: k: no")).code, 2);
  EXPECT_EQ(Of(BadInput("f.toml:3: k: no")).line, "uavform: error: f.toml:3: k: no\n");
  EXPECT_EQ(Of(DerivedBadInput("x")).code, 2);
  EXPECT_EQ(Of(std::runtime_error("cannot write x")).code, 1);
  EXPECT_EQ(Of(std::runtime_error("cannot write x")).line, "uavform: error: cannot write x\n");
  // A programming error is never bad input.
  EXPECT_EQ(Of(std::invalid_argument("SolveSng(): q must be finite")).code, 1);
  EXPECT_EQ(Of(std::invalid_argument("SolveSng(): q must be finite")).line,
            "uavform: internal error: SolveSng(): q must be finite\n");
  EXPECT_EQ(Of(std::logic_error("no context")).line, "uavform: internal error: no context\n");
  EXPECT_EQ(Of(42).line, "uavform: internal error: unknown exception\n");
}

TEST(ExitStatus, ASignalIsTheExitWhateverFailedBecauseOfIt) {
  EXPECT_EQ(Of(io::Interrupted(SIGINT)).code, 130);
  EXPECT_EQ(Of(io::Interrupted(SIGTERM)).line, "uavform: interrupted\n");
  EXPECT_EQ(Of(std::runtime_error("ffmpeg failed"), SIGTERM).code, 143);
  EXPECT_EQ(Of(std::logic_error("x"), SIGINT).code, 130);
  // Bad input was found before the signal mattered.
  EXPECT_EQ(Of(BadInput("x"), SIGINT).code, 2);
  EXPECT_EQ(ExitStatusOfCode(3, 0).code, 3);
  EXPECT_EQ(ExitStatusOfCode(0, SIGTERM).code, 143);
}

TEST(ExitStatus, BadInputComposesFileLineAndKey) {
  const BadInput e("s.toml", 4, "game.q", "must be > 0");
  EXPECT_EQ(std::string(e.what()), "s.toml:4: game.q: must be > 0");
  EXPECT_EQ(e.file(), "s.toml");
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.key(), "game.q");
  EXPECT_EQ(std::string(BadInput("s.toml", 0, "", "cannot read").what()), "s.toml: cannot read");
}

TEST(ExitStatus, NoOtherFileOfTheCliChoosesExitTwo) {
  // The mapping lives in exit_status.cpp alone: no command returns exit 2
  // itself or turns one exception into BadInput to get it.
  const std::regex bad(R"(kExitBadInput|catch \(const [^)]*(Error|exception)[^)]*\)[^{]*\{[^}]*throw BadInput)");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(UAVFORM_SOURCE_DIR) / "app")) {
    const std::string name = e.path().filename().string();
    const std::string ext = e.path().extension().string();
    if (name.rfind("exit_status", 0) == 0 || !e.is_regular_file() || (ext != ".cpp" && ext != ".hpp")) continue;
    std::ifstream in(e.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ++files;
    EXPECT_FALSE(std::regex_search(text, bad)) << name;
  }
  EXPECT_GT(files, 8);
}

TEST(FormatNumber, ShortestRoundTripWithAPlainExponent) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(FormatNumber(-5), "-5");
  EXPECT_EQ(FormatNumber(1e8), "1e8");
  EXPECT_EQ(FormatNumber(1e-5), "1e-5");
  EXPECT_EQ(FormatNumber(2.5e-300), "2.5e-300");
  EXPECT_EQ(FormatNumber(1e308), "1e308");
  EXPECT_EQ(FormatNumber(123456), "123456");
  EXPECT_EQ(FormatNumber(std::nan("")), "nan");
  EXPECT_EQ(FormatNumber(-HUGE_VAL), "-inf");
  for (double v : {0.1, 1.0 / 3.0, 6.02214076e23, -4.9e-324, 1.7976931348623157e308}) {
    EXPECT_EQ(std::strtod(FormatNumber(v).c_str(), nullptr), v) << FormatNumber(v);
  }
}

}  // namespace
}  // namespace uavform::app
