// run/run_writer.hpp: what is written reads back bit for bit, and a folder
// changes only when a run is complete.

#include "run/run_writer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <limits>
#include <random>

#include "run/number_text.hpp"
#include "run/schema.hpp"
#include "run_test_util.hpp"

namespace uavform::run {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A run with awkward values: large coordinates (10 significant digits would
// quantise x to about 1 mm at 1e6 m), tiny and negative values, many digits.
RunData AwkwardRun(int n_times) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  RunData run;
  run.uavs = {{"lead", true, 0, {}}, {"f-1", false, 1, {}}, {"f_2", false, 2, {}}};
  for (int k = 0; k < n_times; ++k) {
    const double t = k / 7.0 + 1e5;  // not representable in few digits
    for (size_t u = 0; u < run.uavs.size(); ++u) {
      TrackSample s;
      s.t_s = t;
      s.position_m = {1e6 + unit(rng) * 1e3, -9.87654321e7 * unit(rng), 500 + 1e-9 * unit(rng)};
      s.V_mps = 30.45 + unit(rng);
      s.gamma_rad = 1e-300 * unit(rng);
      s.psi_rad = std::numeric_limits<double>::denorm_min() * (k % 3);
      s.thrust_N = 69.11 + unit(rng);
      s.alpha_rad = 0.1 * unit(rng);
      s.sigma_rad = -0.0;
      s.dv_raw_mps = {2.6e6 * unit(rng), unit(rng), 1.0 / 3.0};
      s.dv_cmd_mps = {3 * unit(rng), 0.1, -2.0 / 3.0};
      s.wind_mps = {5 * unit(rng), -0.1, 1e-9 * unit(rng)};
      s.safety_change_mps = std::abs(unit(rng)) * 1e-3;
      run.uavs[u].samples.push_back(s);
    }
    run.w_m2.emplace_back(unit(rng) * unit(rng) + 1, 1e-17, 3.3e8);
    run.pi_iterations.push_back(k % 40);
    run.pi_converged.push_back(k % 2);
    run.pi_delta_chi.push_back(1e-7 * (1 + unit(rng)));
    run.pi_hjb_residual.push_back(std::abs(unit(rng)));
  }
  return run;
}

TEST(RunWriter, WhatIsWrittenReadsBackBitForBit) {
  const test::TempDir dir("roundtrip");
  const RunData in = AwkwardRun(200);
  WriteRunFolder(dir, in, "{\"scene\": \"roundtrip\"}\n");
  const RunData out = LoadRunFolder(dir);
  ASSERT_EQ(out.uavs.size(), in.uavs.size());
  EXPECT_TRUE(out.has_dv);
  EXPECT_TRUE(out.has_wind);
  EXPECT_TRUE(out.has_pi);
  for (size_t u = 0; u < in.uavs.size(); ++u) {
    EXPECT_EQ(out.uavs[u].id, in.uavs[u].id);
    EXPECT_EQ(out.uavs[u].leader, in.uavs[u].leader);
    EXPECT_EQ(out.uavs[u].slot, in.uavs[u].slot);
    ASSERT_EQ(out.uavs[u].samples.size(), in.uavs[u].samples.size());
    for (size_t k = 0; k < in.uavs[u].samples.size(); ++k) {
      const TrackSample &a = in.uavs[u].samples[k], &b = out.uavs[u].samples[k];
      const double va[] = {a.t_s, a.position_m.x(), a.position_m.y(), a.position_m.z(), a.V_mps, a.gamma_rad, a.psi_rad,
                           a.thrust_N, a.alpha_rad, a.sigma_rad, a.dv_raw_mps.x(), a.dv_raw_mps.y(), a.dv_raw_mps.z(),
                           a.dv_cmd_mps.x(), a.dv_cmd_mps.y(), a.dv_cmd_mps.z(), a.wind_mps.x(), a.wind_mps.y(), a.wind_mps.z(), a.safety_change_mps};
      const double vb[] = {b.t_s, b.position_m.x(), b.position_m.y(), b.position_m.z(), b.V_mps, b.gamma_rad, b.psi_rad,
                           b.thrust_N, b.alpha_rad, b.sigma_rad, b.dv_raw_mps.x(), b.dv_raw_mps.y(), b.dv_raw_mps.z(),
                           b.dv_cmd_mps.x(), b.dv_cmd_mps.y(), b.dv_cmd_mps.z(), b.wind_mps.x(), b.wind_mps.y(), b.wind_mps.z(), b.safety_change_mps};
      for (size_t c = 0; c < std::size(va); ++c) ASSERT_TRUE(SameBits(va[c], vb[c])) << "uav " << u << " row " << k << " value " << c;
    }
  }
  ASSERT_EQ(out.w_m2.size(), in.w_m2.size());
  for (size_t k = 0; k < in.w_m2.size(); ++k) {
    for (int a = 0; a < 3; ++a) ASSERT_TRUE(SameBits(out.w_m2[k][a], in.w_m2[k][a]));
    EXPECT_EQ(out.pi_iterations[k], in.pi_iterations[k]);
    EXPECT_EQ(out.pi_converged[k], in.pi_converged[k]);
    ASSERT_TRUE(SameBits(out.pi_delta_chi[k], in.pi_delta_chi[k]));
    ASSERT_TRUE(SameBits(out.pi_hjb_residual[k], in.pi_hjb_residual[k]));
  }
  EXPECT_EQ(test::TemporariesIn(dir), 0);
}

// Every double is written in its shortest text that reads back to the same
// bits. %.10g would not do: a 1e6 m shift would change w_x in the fourth
// digit, and a 1e5 s run would quantise x to about 1 mm.
TEST(RunWriter, EveryDoubleIsWrittenShortestAndReadsBackBitForBit) {
  for (double v : {1e6 + 0.123456789012345, 100000.00000000001, 0.1 + 0.2, 1e-310, -123456.789012345678, 2.0 / 3.0}) {
    char buf[kMaxDoubleChars];
    const std::string_view text(buf, static_cast<size_t>(FormatDouble(buf, v) - buf));
    const std::optional<double> back = ParseDouble(text);
    ASSERT_TRUE(back) << text;
    EXPECT_TRUE(SameBits(*back, v)) << text;
  }
  // Shortest: no digits beyond what the value needs.
  char buf[kMaxDoubleChars];
  EXPECT_EQ(std::string(buf, FormatDouble(buf, 38.38)), "38.38");
  EXPECT_EQ(std::string(buf, FormatDouble(buf, 0.1 + 0.2)), "0.30000000000000004");
}

TEST(RunWriter, AnAbandonedWriterLeavesTheFolderAsItWas) {
  const test::TempDir dir("abandon");
  const RunData old = AwkwardRun(3);
  WriteRunFolder(dir, old, "{\"scene\": \"old\"}\n");
  const std::string before = test::Slurp(dir / "trajectory.csv");
  {
    RunFolderWriter w(dir, {{"x", true, 0}, {"y", false, 1}});
    const TrackSample s[2];
    w.Append(0.0, s, WSample{});
    EXPECT_EQ(test::TemporariesIn(dir), 2);  // the two CSVs, streaming
  }  // destroyed without Commit(): an exception or an interruption
  EXPECT_EQ(test::TemporariesIn(dir), 0);
  EXPECT_EQ(test::Slurp(dir / "trajectory.csv"), before);
  EXPECT_EQ(test::Slurp(dir / "summary.json"), "{\"scene\": \"old\"}\n");
}

TEST(RunWriter, ACommittedFolderReplacesTheOldOneWhole) {
  const test::TempDir dir("replace");
  WriteRunFolder(dir, AwkwardRun(50), "{\"scene\": \"old\"}\n");
  WriteRunFolder(dir, AwkwardRun(2), "{\"scene\": \"new\"}\n");
  const RunData r = LoadRunFolder(dir);
  EXPECT_EQ(r.scene, "new");
  EXPECT_EQ(r.uavs.front().samples.size(), 2u);
  EXPECT_EQ(r.w_m2.size(), 2u);
  EXPECT_EQ(test::TemporariesIn(dir), 0);
}

TEST(RunWriter, TheHeaderIsTheSchema) {
  const test::TempDir dir("header");
  WriteRunFolder(dir, AwkwardRun(1), "{}\n");
  const std::string t = test::Slurp(dir / "trajectory.csv");
  EXPECT_EQ(t.substr(0, t.find('\n')),
            "t_s,uav,role,slot,x_m,y_m,z_m,V_mps,gamma_rad,psi_rad,thrust_N,alpha_rad,sigma_rad,"
            "dvx_raw_mps,dvy_raw_mps,dvz_raw_mps,dvx_cmd_mps,dvy_cmd_mps,dvz_cmd_mps,wind_x_mps,wind_y_mps,wind_z_mps,"
            "safety_change_mps");
  const std::string w = test::Slurp(dir / "w.csv");
  EXPECT_EQ(w.substr(0, w.find('\n')), "t_s,wx_m2,wy_m2,wz_m2,pi_iterations,pi_converged,pi_delta_chi,pi_hjb_residual");
}

// The writer formats batches on several threads and writes them in order:
// a long run (many batches) is the same bytes as the rows formatted one
// after another here, with std::to_chars and printf-free code of its own.
TEST(RunWriter, BatchesFormattedOnSeveralThreadsAreWrittenInOrder) {
  const test::TempDir dir("ordered");
  const int times = static_cast<int>(RunFolderWriter::kBatchTimes * RunFolderWriter::kBatchesInFlight * 5 + 17);
  const RunData run = AwkwardRun(times);
  const auto num = [](double v) {
    char b[64];
    return std::string(b, std::to_chars(b, b + sizeof b, v).ptr);
  };
  std::string traj = "t_s,uav,role,slot,x_m,y_m,z_m,V_mps,gamma_rad,psi_rad,thrust_N,alpha_rad,sigma_rad,"
                     "dvx_raw_mps,dvy_raw_mps,dvz_raw_mps,dvx_cmd_mps,dvy_cmd_mps,dvz_cmd_mps,wind_x_mps,wind_y_mps,wind_z_mps,"
                     "safety_change_mps\n";
  std::string w = "t_s,wx_m2,wy_m2,wz_m2,pi_iterations,pi_converged,pi_delta_chi,pi_hjb_residual\n";
  for (int k = 0; k < times; ++k) {
    for (const UavTrack& t : run.uavs) {
      const TrackSample& s = t.samples[k];
      traj += num(s.t_s) + "," + t.id + (t.leader ? ",leader," : ",follower,") + std::to_string(t.slot);
      for (double v : {s.position_m.x(), s.position_m.y(), s.position_m.z(), s.V_mps, s.gamma_rad, s.psi_rad, s.thrust_N,
                       s.alpha_rad, s.sigma_rad, s.dv_raw_mps.x(), s.dv_raw_mps.y(), s.dv_raw_mps.z(), s.dv_cmd_mps.x(),
                       s.dv_cmd_mps.y(), s.dv_cmd_mps.z(), s.wind_mps.x(), s.wind_mps.y(), s.wind_mps.z(), s.safety_change_mps}) {
        traj += "," + num(v);
      }
      traj += "\n";
    }
    w += num(run.uavs[0].samples[k].t_s) + "," + num(run.w_m2[k][0]) + "," + num(run.w_m2[k][1]) + "," +
         num(run.w_m2[k][2]) + "," + std::to_string(run.pi_iterations[k]) + "," + std::to_string(run.pi_converged[k]) +
         "," + num(run.pi_delta_chi[k]) + "," + num(run.pi_hjb_residual[k]) + "\n";
  }
  for (int repeat = 0; repeat < 3; ++repeat) {
    WriteRunFolder(dir, run, "{}\n");
    const std::string got = test::Slurp(dir / "trajectory.csv");
    ASSERT_EQ(got.size(), traj.size()) << "repeat " << repeat;
    ASSERT_TRUE(got == traj) << "repeat " << repeat << ": first difference at byte "
                             << std::mismatch(got.begin(), got.end(), traj.begin()).first - got.begin();
    ASSERT_EQ(test::Slurp(dir / "w.csv"), w) << "repeat " << repeat;
  }
}

TEST(RunWriter, InvalidUtf8BecomesEscapedText) {
  EXPECT_EQ(ValidUtf8("plain"), "plain");
  EXPECT_EQ(ValidUtf8("bad\xff.toml"), "bad\\xff.toml");
  EXPECT_EQ(ValidUtf8("caf\xc3\xa9"), "caf\xc3\xa9");        // é stays
  EXPECT_EQ(ValidUtf8("\xc3"), "\\xc3");                      // truncated sequence
  EXPECT_EQ(ValidUtf8("\xed\xa0\x80"), "\\xed\\xa0\\x80");    // a UTF-16 surrogate
  EXPECT_EQ(ValidUtf8("\xc0\xaf"), "\\xc0\\xaf");             // overlong '/'
}

}  // namespace
}  // namespace uavform::run
