// io/subprocess.hpp: a child's exit status and output, a program that
// cannot start, and a child stopped when uavform is interrupted.

#include "io/subprocess.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <stdexcept>
#include <string>

#include "io/interrupt.hpp"

namespace uavform::io {
namespace {

TEST(Subprocess, ExitCodeAndBothStreamsAreReturned) {
  const ChildResult r = RunProgram({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"}, "test");
  EXPECT_EQ(r.exit_code(), 3);
  EXPECT_EQ(r.output, "out\nerr\n");
  EXPECT_EQ(DescribeWaitStatus(r.status), "exit status 3");
}

TEST(Subprocess, StdinIsEmpty) {
  // cat copies stdin to stdout: /dev/null gives nothing and an immediate end.
  const ChildResult r = RunProgram({"/bin/cat"}, "test");
  EXPECT_EQ(r.exit_code(), 0);
  EXPECT_EQ(r.output, "");
}

TEST(Subprocess, OnlyTheLast64KiBOfTheOutputAreKept) {
  // 100 000 bytes: 99 999 'x' and a final 'y'.
  const ChildResult r = RunProgram({"/bin/sh", "-c", "head -c 99999 /dev/zero | tr '\\0' x; printf y"}, "test");
  ASSERT_EQ(r.exit_code(), 0);
  ASSERT_EQ(r.output.size(), 65536u);
  EXPECT_EQ(r.output.back(), 'y');
  EXPECT_EQ(r.output.front(), 'x');
}

TEST(Subprocess, AChildKilledByASignalHasNoExitCode) {
  const ChildResult r = RunProgram({"/bin/sh", "-c", "kill -9 $$"}, "test");
  EXPECT_EQ(r.exit_code(), -1);
  EXPECT_TRUE(WIFSIGNALED(r.status));
  EXPECT_EQ(DescribeWaitStatus(r.status), "killed by signal Killed");
}

TEST(Subprocess, AProgramThatDoesNotExistIsNamed) {
  try {
    RunProgram({"/nonexistent/program", "a"}, "Who()");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "Who(): cannot start /nonexistent/program: No such file or directory");
  }
}

TEST(Subprocess, AnInterruptionStopsTheChildAndIsThrown) {
  // The child would sleep for 10 minutes; the recorded signal stops it at
  // the first check, and the child is reaped (no zombie is left: waitpid
  // for any child finds none).
  SimulateInterruptForTesting(SIGTERM);
  try {
    RunProgram({"/bin/sleep", "600"}, "test");
    SimulateInterruptForTesting(0);
    FAIL() << "not interrupted";
  } catch (const Interrupted& e) {
    SimulateInterruptForTesting(0);
    EXPECT_EQ(e.signal(), SIGTERM);
  }
  int st = 0;
  EXPECT_EQ(::waitpid(-1, &st, WNOHANG), -1);
  EXPECT_EQ(errno, ECHILD);
}

TEST(Subprocess, OneLineJoinsLinesAndKeepsTheEnd) {
  EXPECT_EQ(OneLine("a  \r\n\n b\nc"), "a;  b; c");
  EXPECT_EQ(OneLine(""), "");
  EXPECT_EQ(OneLine("abcdef", 3), "...def");
  EXPECT_EQ(OneLine(std::string(700, 'z')).size(), 603u);
  EXPECT_EQ(OneLine(std::string(700, 'z'), std::string::npos).size(), 700u);
}

}  // namespace
}  // namespace uavform::io
