// run/run_data.hpp: reading run folders, and rejecting bad ones word for word.

#include "run/run_data.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>

#include "run_test_util.hpp"

namespace uavform::run {
namespace {

using test::Write;

const std::string kHeader = "t_s,uav,role,slot,x_m,y_m,z_m,V_mps,gamma_rad,psi_rad,thrust_N,alpha_rad,sigma_rad\n";

std::string ErrorOf(const std::filesystem::path& dir) {
  try {
    LoadRunFolder(dir);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

// Two UAVs, a (leader) and b (slot 1), at t = 0 and t = 1.
std::string TwoUavRows() {
  return "0,a,leader,0,0,0,500,30,0,0,70,0.09,0\n"
         "0,b,follower,1,-10,10,500,30,0,0.1,70,0.09,0.2\n"
         "1,a,leader,0,30,0,500,30,0,0,70,0.09,0\n"
         "1,b,follower,1,20,13,500,30,0,0.1,70,0.09,0.2\n";
}

TEST(RunData, ReadsAHandWrittenRunAndInterpolates) {
  const test::TempDir dir("read");
  Write(dir / "trajectory.csv", kHeader + TwoUavRows());
  Write(dir / "summary.json", R"({"scene": "hand", "slots_m": [[-10, 10, 0]], "airframe": {"cg_fraction": 0.3}})");
  const RunData r = LoadRunFolder(dir);
  ASSERT_EQ(r.uavs.size(), 2u);
  EXPECT_EQ(r.scene, "hand");
  EXPECT_TRUE(r.uavs[0].leader);
  EXPECT_EQ(r.uavs[1].slot, 1);
  EXPECT_DOUBLE_EQ(r.t_end_s, 1.0);
  EXPECT_EQ(r.slots_m.size(), 1u);
  EXPECT_DOUBLE_EQ(r.cg_fraction, 0.3);
  EXPECT_FALSE(r.has_dv);
  const TrackSample s = SampleAt(r.uavs[1], 0.25);
  EXPECT_NEAR(s.position_m.x(), -10 + 30 * 0.25, 1e-12);
  EXPECT_NEAR(s.position_m.y(), 10 + 3 * 0.25, 1e-12);
}

TEST(RunData, HeadingInterpolatesAcrossTheWrap) {
  UavTrack t;
  t.samples.resize(2);
  t.samples[0].psi_rad = 3.1;
  t.samples[1].t_s = 1.0;
  t.samples[1].psi_rad = -3.1;
  // Halfway between 3.1 and -3.1 the short way round is pi, not 0.
  EXPECT_NEAR(std::abs(SampleAt(t, 0.5).psi_rad), M_PI, 1e-9);
}

TEST(RunData, BadTrajectoriesNameTheFileLineAndColumn) {
  const test::TempDir dir("badtraj");
  const std::string csv = (dir / "trajectory.csv").string();
  const std::string row0 = "0,a,leader,0,0,0,500,30,0,0,70,0.09,0\n";
  struct Case {
    std::string text, error;
  } cases[] = {
      {"", csv + ":1: header: the file is empty"},
      {"t_s,uav,role,slot,x_m,y_m,z_m\n" + row0, csv + ":1: V_mps: missing column"},
      {"t_s,uav,t_s\n", csv + ":1: t_s: the column appears twice"},
      {kHeader, csv + ":1: row: the file has a header but no samples"},
      {kHeader + row0 + "0.1,a,leader,0,3,0", csv + ":3: row: expected 13 fields, got 6 (truncated file?)"},
      {kHeader + row0 + "0.1,a,leader,0,nan,0,500,30,0,0,70,0.09,0\n", csv + ":3: x_m: the value nan is not finite"},
      {kHeader + row0 + "0.1,a,leader,0,abc,0,500,30,0,0,70,0.09,0\n", csv + ":3: x_m: \"abc\" is not a number"},
      // An absurd value is refused before it reaches a plot or the GL pipeline.
      {kHeader + row0 + "0.1,a,leader,0,1e308,0,500,30,0,0,70,0.09,0\n", csv + ":3: x_m: 1e308 is outside [-1e8, 1e8]"},
      {kHeader + row0 + "0.1,a,leader,0,0,0,500,-1,0,0,70,0.09,0\n", csv + ":3: V_mps: -1 is outside [0, 1e5]"},
      {kHeader + row0 + "0.1,a,pilot,0,0,0,500,30,0,0,70,0.09,0\n", csv + ":3: role: expected leader or follower, got \"pilot\""},
      {kHeader + row0 + "0.1,a,leader,1.5,0,0,500,30,0,0,70,0.09,0\n", csv + ":3: slot: \"1.5\" is not an integer"},
      {kHeader + "0,a,follower,0,0,0,500,30,0,0,70,0.09,0\n", csv + ":2: slot: a follower's slot is 1 or more, got 0"},
      {kHeader + "0,a,follower,1,0,0,500,30,0,0,70,0.09,0\n", csv + ":2: role: no UAV is the leader (exactly one row per time must have role leader)"},
      {kHeader + ",a,leader,0,0,0,500,30,0,0,70,0.09,0\n", csv + ":2: t_s: \"\" is not a number"},
      {kHeader + "0,,leader,0,0,0,500,30,0,0,70,0.09,0\n", csv + ":2: uav: \"\" is not a UAV id (1 to 64 bytes of UTF-8 without control characters, commas or quotes)"},
  };
  for (const Case& c : cases) {
    Write(dir / "trajectory.csv", c.text);
    EXPECT_EQ(ErrorOf(dir), c.error) << c.text;
  }
  std::filesystem::remove_all(dir);
  EXPECT_EQ(ErrorOf(dir), csv + ": cannot read: No such file or directory");
}

// Every time has exactly one row for every UAV: two rows for one UAV at one
// time (and none for another) are refused.
TEST(RunData, EveryTimeNeedsOneRowForEveryUav) {
  const test::TempDir dir("blocks");
  const std::string csv = (dir / "trajectory.csv").string();
  const std::string a0 = "0,a,leader,0,0,0,500,30,0,0,70,0.09,0\n", b0 = "0,b,follower,1,-10,10,500,30,0,0,70,0.09,0\n";
  const std::string a1 = "1,a,leader,0,30,0,500,30,0,0,70,0.09,0\n", b1 = "1,b,follower,1,20,10,500,30,0,0,70,0.09,0\n";
  struct Case {
    std::string rows, error;
  } cases[] = {
      {a0 + b0 + a1 + a1, csv + ":5: uav: UAV a has two rows at t = 1 s"},
      {a0 + b0 + a1, csv + ":4: uav: UAV b has no row at t = 1 s (rows from line 4; every time needs one row for every UAV)"},
      {a0 + a0, csv + ":3: uav: UAV a has two rows at t = 0 s (lines 2 and 3)"},
      {a0 + b0 + a1 + "1,c,follower,2,0,0,500,30,0,0,70,0.09,0\n",
       csv + ":5: uav: UAV c has no row at the first time t = 0 s (every time needs the same UAVs)"},
      {a1 + "1,b,follower,1,0,0,500,30,0,0,70,0.09,0\n" + a0, csv + ":4: t_s: time goes backwards: 0 s after 1 s"},
      {a0 + b0 + a1 + "1,b,follower,2,20,10,500,30,0,0,70,0.09,0\n", csv + ":5: slot: UAV b was a follower in slot 1 in the rows before"},
      {a0 + "0,b,leader,0,0,0,500,30,0,0,70,0.09,0\n", csv + ":2: role: 2 UAVs are leaders; a formation has one"},
  };
  for (const Case& c : cases) {
    Write(dir / "trajectory.csv", kHeader + c.rows);
    EXPECT_EQ(ErrorOf(dir), c.error) << c.rows;
  }
  // Rows of one time in any order are fine.
  Write(dir / "trajectory.csv", kHeader + a0 + b0 + b1 + a1);
  EXPECT_EQ(ErrorOf(dir), "(no error)");
}

// Blank lines read as nothing, however many: they count in the file's size
// but hold no samples, so the samples reserved from the size are capped (300
// MB of blank lines after three valid rows would otherwise be a bare
// std::bad_alloc under a 1 GB address-space limit).
TEST(RunData, BlankLinesReadAsNothingAndAnEndlessLineIsRefused) {
  const test::TempDir dir("blank");
  const std::string rows = TwoUavRows();
  const size_t second = rows.find("1,a,");
  Write(dir / "trajectory.csv", kHeader + rows.substr(0, second) + std::string(4 << 20, '\n') + rows.substr(second));
  const RunData r = LoadRunFolder(dir);
  ASSERT_EQ(r.uavs.size(), 2u);
  EXPECT_EQ(r.uavs[0].samples.size(), 2u);
  EXPECT_EQ(r.uavs[1].samples[1].position_m.x(), 20.0);
  // A tail of NUL bytes (a sparse or binary file) is one endless line: it is
  // refused when it passes 16 MiB, instead of being read into memory whole.
  Write(dir / "trajectory.csv", kHeader + rows + std::string(17 << 20, '\0'));
  EXPECT_EQ(ErrorOf(dir), (dir / "trajectory.csv").string() +
                              ":6: line: longer than 16 MiB without a newline (not a CSV of uavform's)");
}

TEST(RunData, BadSummariesNameTheKeyAndLine) {
  const test::TempDir dir("badsummary");
  Write(dir / "trajectory.csv", kHeader + TwoUavRows());
  const std::string js = (dir / "summary.json").string();
  struct Case {
    std::string text, error;
  } cases[] = {
      {"{\n  \"scene\": 7\n}\n", js + ":2: scene: expected a string, got a number"},
      {"{\n  \"scene\": \"x\",\n  \"relative_frame\": {\n    \"origin_m\": [0, \"0\", 0]\n  }\n}\n",
       js + ":4: relative_frame.origin_m: expected an array of 3 numbers, component 2 is a string"},
      {"{\"slots_m\": [[1, 2, 3], [1, 2]]}", js + ":1: slots_m: expected an array of 3 numbers, got an array (entry 2)"},
      {"{\"airframe\": {\"length_m\": -3}}", js + ":1: airframe.length_m: -3 is outside [0.01, 1000]"},
      {"{\"t_converged_s\": \"soon\"}", js + ":1: t_converged_s: expected a number or null, got a string"},
      {"{\"assignment\": {\"a\": 0, \"b\": \"one\"}}", js + ":1: assignment: UAV b: expected a slot number >= 0, got \"one\""},
      {"{\"pi_iterations\": {\"max\": 2.5}}", js + ":1: pi_iterations.max: expected an integer, got a number"},
      {"{\"settings\": {\n  \"weight_scale\": \"0.1\"}}", js + ":2: settings.weight_scale: expected a number, got a string"},
      {"{\"settings\": {\"limiter\": 3}}", js + ":1: settings.limiter: expected a string, got a number"},
      {"[1, 2]", js + ":1: summary: expected a JSON object, got an array"},
      {"{\n\"scene\": \"x\",\n\"leader\" \"a\"}",
       js + ":3: summary: JSON syntax error while parsing object separator - unexpected string literal; expected ':'"},
      // A number beyond a double is bad input (exit 2) naming the line, not
      // nlohmann_json's out_of_range (exit 1).
      {"{\n\"scene\": \"x\",\n\"t_end_s\": 5001e308}", js + ":3: summary: the number 5001e308 is outside the range of a double"},
      // A key twice in one object is refused, not read as its last value.
      {"{\n\"scene\": \"x\",\n\"t_end_s\": 5,\n\"t_end_s\": 6}",
       js + ":4: t_end_s: the key appears twice in one object (lines 3 and 4); give it once"},
      {"{\"relative_frame\": {\"origin_m\": [0, 0, 0],\n  \"origin_m\": [1, 1, 1]}}",
       js + ":2: origin_m: the key appears twice in one object (lines 1 and 2); give it once"},
      // The same key in an earlier object does not count: the lines named are those of the twice-given settings.integrator.
      {"{\"relative_frame\": {\"integrator\": 1},\n\"settings\": {\n\"integrator\": \"cvode\",\n\"integrator\": \"arkode\"}}",
       js + ":4: integrator: the key appears twice in one object (lines 3 and 4); give it once"},
  };
  for (const Case& c : cases) {
    Write(dir / "summary.json", c.text);
    EXPECT_EQ(ErrorOf(dir), c.error) << c.text;
  }
}

TEST(RunData, BadWFilesNameTheFileLineAndColumn) {
  const test::TempDir dir("badw");
  Write(dir / "trajectory.csv", kHeader + TwoUavRows());
  const std::string w = (dir / "w.csv").string();
  struct Case {
    std::string text, error;
  } cases[] = {
      {"t_s,wx_m2,wy_m2\n", w + ":1: wz_m2: missing column"},
      {"t_s,wx_m2,wy_m2,wz_m2\n0,1,1,1\n0,1,1,1\n", w + ":3: t_s: time 0 does not increase (the row before is at 0)"},
      {"t_s,wx_m2,wy_m2,wz_m2\n0,1,-1,1\n", w + ":2: wy_m2: -1 is outside [0, 1e30]"},
      {"t_s,wx_m2,wy_m2,wz_m2,pi_iterations\n0,1,1,1,3\n",
       w + ":1: pi_converged: missing column (the columns pi_iterations to pi_hjb_residual come all together or not at all)"},
      {"t_s,wx_m2,wy_m2,wz_m2,pi_iterations,pi_converged,pi_delta_chi,pi_hjb_residual\n0,1,1,1,3,2,0,0\n",
       w + ":2: pi_converged: 2 is outside [0, 1]"},
  };
  for (const Case& c : cases) {
    Write(dir / "w.csv", c.text);
    EXPECT_EQ(ErrorOf(dir), c.error) << c.text;
  }
}

TEST(RunData, AFolderGivenAsAFileIsNamedAsSuch) {
  const test::TempDir dir("folderfile");
  std::filesystem::create_directories(dir / "trajectory.csv");
  EXPECT_EQ(ErrorOf(dir), (dir / "trajectory.csv").string() + ": cannot read: it is a folder, not a file");
}

// A FIFO in place of w.csv or summary.json is refused unread: opened, it
// would block `figures` in open(), deaf to the first SIGTERM.
TEST(RunData, AFifoIsRefusedInsteadOfBlocking) {
  const test::TempDir dir("fifo");
  Write(dir / "trajectory.csv", kHeader + TwoUavRows());
  ASSERT_EQ(mkfifo((dir / "w.csv").c_str(), 0600), 0);
  EXPECT_EQ(ErrorOf(dir), (dir / "w.csv").string() + ": cannot read: it is not a regular file (a FIFO, socket or device)");
  std::filesystem::remove(dir / "w.csv");
  ASSERT_EQ(mkfifo((dir / "summary.json").c_str(), 0600), 0);
  EXPECT_EQ(ErrorOf(dir), (dir / "summary.json").string() + ": cannot read: it is not a regular file (a FIFO, socket or device)");
}

// Ids must be UTF-8 (a non-UTF-8 id would fail PLplot half way through
// `figures`), and raw commands may be any finite number: far-apart UAVs make
// raw commands beyond 1e12 m/s, which `simulate` writes and this reader must
// accept.
TEST(RunData, IdsMustBeUtf8AndRawCommandsAnyFiniteNumber) {
  const test::TempDir dir("idutf8");
  std::string rows = TwoUavRows();
  for (size_t at; (at = rows.find(",b,")) != std::string::npos;) rows.replace(at, 3, ",\xff\xfe,");
  Write(dir / "trajectory.csv", kHeader + rows);
  EXPECT_EQ(ErrorOf(dir), (dir / "trajectory.csv").string() +
                              ":3: uav: \"\\xff\\xfe\" is not a UAV id (1 to 64 bytes of UTF-8 without control characters, commas or quotes)");
  const std::string header = "t_s,uav,role,slot,x_m,y_m,z_m,V_mps,gamma_rad,psi_rad,thrust_N,alpha_rad,sigma_rad,"
                             "dvx_raw_mps,dvy_raw_mps,dvz_raw_mps,dvx_cmd_mps,dvy_cmd_mps,dvz_cmd_mps\n";
  std::string big;
  for (const std::string& line : {std::string("0,a,leader,0,0,0,500,30,0,0,70,0.09,0"), std::string("0,b,follower,1,-10,10,500,30,0,0.1,70,0.09,0.2"),
                                  std::string("1,a,leader,0,30,0,500,30,0,0,70,0.09,0"), std::string("1,b,follower,1,20,13,500,30,0,0.1,70,0.09,0.2")}) {
    big += line + ",-3.2e20,0,0,-3,0,0\n";
  }
  Write(dir / "trajectory.csv", header + big);
  EXPECT_EQ(ErrorOf(dir), "(no error)");
}

// summary.json values that contradict the run are refused, naming the key.
TEST(RunData, SummaryMustAgreeWithTheTrajectory) {
  const test::TempDir dir("agree");
  Write(dir / "trajectory.csv", kHeader + TwoUavRows());
  const std::string js = (dir / "summary.json").string();
  struct Case {
    std::string text, error;
  } cases[] = {
      {"{\"status\": \"weird\"}", js + ":1: status: \"weird\" is not completed, envelope_exit or integrator_failure"},
      {"{\"leader\": \"b\"}", js + ":1: leader: \"b\", but the leader in trajectory.csv is a"},
      {"{\"assignment\": {\"zz\": 1}}", js + ":1: assignment: UAV zz is not in trajectory.csv"},
      {"{\"assignment\": {\"a\": 0, \"b\": 2}}", js + ":1: assignment: UAV b has slot 2, but slot 1 in trajectory.csv"},
      {"{\"t_end_s\": -5}", js + ":1: t_end_s: -5 is outside [0, 1e9]"},
      {"{\"settings\": {\"weight_scale\": \"str\"}}", js + ":1: settings.weight_scale: expected a number, got a string"},
  };
  for (const Case& c : cases) {
    Write(dir / "summary.json", c.text);
    EXPECT_EQ(ErrorOf(dir), c.error) << c.text;
  }
}

// Files from spreadsheets and other programs are read: a UTF-8 byte-order
// mark, and CSV quotes around text fields.
TEST(RunData, ByteOrderMarkAndQuotedTextAreRead) {
  const test::TempDir dir("bom");
  Write(dir / "trajectory.csv", "\xEF\xBB\xBF" + kHeader +
                                    "0,\"a\",\"leader\",0,0,0,500,30,0,0,70,0.09,0\n0,\"b\",follower,1,-10,10,500,30,0,0.1,70,0.09,0.2\n");
  const RunData r = LoadRunFolder(dir);
  ASSERT_EQ(r.uavs.size(), 2u);
  EXPECT_EQ(r.uavs[0].id, "a");
  EXPECT_TRUE(r.uavs[0].leader);
  EXPECT_EQ(r.uavs[1].id, "b");
}

}  // namespace
}  // namespace uavform::run
