// Slurm batch scripts: quoting checked by bash itself, the #SBATCH block, the
// refusals, and submission through a stand-in sbatch that records its
// arguments (the real one is tested with a running cluster, label slurm).

#include "slurm/batch_script.hpp"
#include "io/bad_input.hpp"
#include "../test_files.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace uavform::slurm {
namespace {

namespace fs = std::filesystem;
using ::uavform::test::TempDir;
using ::uavform::test::Slurp;

// What bash makes of the text `printf %s WORD`.
std::string BashPrints(const fs::path& dir, const std::string& word) {
  std::ofstream(dir / "q.sh") << "printf %s " << word << "\n";
  const std::string cmd = "bash '" + (dir / "q.sh").string() + "' > '" + (dir / "q.out").string() + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return Slurp(dir / "q.out");
}

TEST(BatchScript, ShellQuoteIsOneBashWordForAnyText) {
  const TempDir dir("quote");
  for (const std::string s : {"plain", "two words", "it's", "'", "''", "\"double\"", "$HOME `date` $(id) \\n *?[a]",
                              "tab\there", "-starts-with-dash", "%A_%a", ""}) {
    EXPECT_EQ(BashPrints(dir, ShellQuote(s)), s) << ShellQuote(s);
  }
}

BatchScript Sample() {
  BatchScript s;
  s.job_name = "uavform-a b/c";
  s.log_dir = "/data/st\"u dy%1/slurm";
  s.log_stem = "array";
  s.array_tasks = 4;
  s.sbatch_args = {"--time=01:00:00", "--partition=long"};
  s.comment = {"what it does"};
  s.command = "echo hi";
  return s;
}

TEST(BatchScript, SbatchLinesComeFirstAndNameTheArrayAndTheLogs) {
  const std::string t = BatchScriptText(Sample());
  std::istringstream in(t);
  std::string line;
  std::vector<std::string> sbatch;
  std::getline(in, line);
  EXPECT_EQ(line, "#!/bin/bash");
  // sbatch reads #SBATCH lines up to the first command: every line before
  // `set` is a comment.
  while (std::getline(in, line) && line.rfind("set ", 0) != 0) {
    ASSERT_EQ(line[0], '#') << line;
    if (line.rfind("#SBATCH ", 0) == 0) sbatch.push_back(line.substr(8));
  }
  EXPECT_EQ(line, "set -euo pipefail");
  std::getline(in, line);
  EXPECT_EQ(line, "exec echo hi");
  EXPECT_FALSE(std::getline(in, line));
  // '"' escaped and '%' doubled in the folder; the pattern's own '%' single.
  const std::vector<std::string> expected = {"--job-name=uavform-a_b_c",
                                             "--array=0-3",
                                             "--output=\"/data/st\\\"u dy%%1/slurm/array-%A_%a.out\"",
                                             "--error=\"/data/st\\\"u dy%%1/slurm/array-%A_%a.err\"",
                                             "--open-mode=append",
                                             "--time=01:00:00",
                                             "--partition=long"};
  EXPECT_EQ(sbatch, expected);
  BatchScript one = Sample();
  one.array_tasks = 0;
  const std::string t1 = BatchScriptText(one);
  EXPECT_EQ(t1.find("--array"), std::string::npos);
  EXPECT_NE(t1.find("/slurm/array-%j.out\"\n"), std::string::npos);
}

TEST(BatchScript, RefusesArgumentsThatWouldBreakTheSbatchBlock) {
  for (const std::string bad : {"--time=1\nrm -rf /", "--time=1\r", "time=1", ""}) {
    EXPECT_THROW(CheckSbatchArg(bad), BadInput) << bad;
    BatchScript s = Sample();
    s.sbatch_args = {bad};
    EXPECT_THROW(BatchScriptText(s), BadInput) << bad;
  }
  try {
    CheckSbatchArg("--mem=1G\n--time=2");
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_STREQ(e.what(), "--sbatch-arg: \"--mem=1G; --time=2\" holds a newline or another control character; give one sbatch "
                           "option per --sbatch-arg");
  }
  EXPECT_NO_THROW(CheckSbatchArg("--constraint=\"a b\""));
  BatchScript s = Sample();
  s.log_dir = "/data/back\\slash";
  EXPECT_THROW(BatchScriptText(s), BadInput);
  s.log_dir = "/data/new\nline";
  EXPECT_THROW(BatchScriptText(s), BadInput);
}

// A stand-in sbatch: records its arguments one a line, prints `out`, exits `status`.
fs::path FakeSbatch(const fs::path& dir, const std::string& out, int status) {
  const fs::path p = dir / "sbatch";
  std::ofstream(p) << "#!/bin/sh\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done >> '" << (dir / "args").string()
                   << "'\nprintf '" << out << "'\nexit " << status << "\n";
  chmod(p.c_str(), 0755);
  return p;
}

TEST(BatchScript, SubmitPassesParsableAndTheArgumentsAndReturnsTheJobId) {
  const TempDir dir("submit");
  const fs::path sbatch = FakeSbatch(dir, "sbatch: warning: something\\n1234;cluster\\n", 0);
  EXPECT_EQ(Submit(sbatch, "/x y/a.sbatch", {"--dependency=afterok:99"}), "1234");
  EXPECT_EQ(Slurp(dir / "args"), "--parsable\n--dependency=afterok:99\n/x y/a.sbatch\n");
}

TEST(BatchScript, AFailedSubmissionIsOneLineWithSbatchsOwnWords) {
  const TempDir dir("submitfail");
  const fs::path sbatch = FakeSbatch(dir, "sbatch: error: Batch job submission failed: Invalid partition name specified\\n", 1);
  try {
    Submit(sbatch, "/a.sbatch");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(),
                 "sbatch /a.sbatch failed: sbatch: error: Batch job submission failed: Invalid partition name specified");
  }
  // Exit 0 but no job id is a failure too.
  const fs::path quiet = FakeSbatch(dir, "", 0);
  EXPECT_THROW(Submit(quiet, "/a.sbatch"), std::runtime_error);
}

TEST(BatchScript, FindSbatchLooksOnPath) {
  const TempDir dir("find");
  FakeSbatch(dir, "1\\n", 0);
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", ("/nonexistent:" + dir.string()).c_str(), 1);
  EXPECT_EQ(FindSbatch(), dir / "sbatch");
  setenv("PATH", "/nonexistent", 1);
  EXPECT_EQ(FindSbatch(), fs::path());
  setenv("PATH", saved.c_str(), 1);
}

}  // namespace
}  // namespace uavform::slurm
