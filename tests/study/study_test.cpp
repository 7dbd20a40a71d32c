// study/: variants as pure functions of (study, index); runs that give the
// same bytes whatever the threads or shards; aggregates against a hand
// computation; bad study files rejected word for word.

#include "study/study_runner.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <atomic>
#include <mutex>
#include <fstream>
#include <set>
#include <sstream>

#include "study/results_table.hpp"
#include "study/rankings.hpp"
#include "sim/scene_file.hpp"
#include "study/aggregates.hpp"
#include "study/variants.hpp"
#include "../test_files.hpp"

namespace uavform::study {
namespace {

namespace fs = std::filesystem;
using ::uavform::test::Slurp;
using ::uavform::test::TempDir;

// Three UAVs into two slots, 4 s: a variant takes a few milliseconds.
const char* kBase = R"(name = "tiny"
[simulation]
t_end_s = 4.0
[flight]
cruise_velocity_mps = [30.45, 0.0, 0.0]
relative_origin_m = [0.0, 0.0, 0.0]
[game]
weight_scale = 0.1
converged_w_m2 = 50.0
[limiter]
dv_max_mps = 3.0
[formation]
slots_m = [[-20.0, 20.0, 0.0], [-20.0, -20.0, 0.0]]
[[uav]]
id = "a"
position_m = [0.0, 0.0, 500.0]
[[uav]]
id = "b"
position_m = [-10.0, 5.0, 500.0]
[[uav]]
id = "c"
position_m = [-15.0, -25.0, 505.0]
)";

StudySpec Study(const fs::path& dir, const std::string& body) {
  std::ofstream(dir / "tiny.toml") << kBase;
  std::ofstream(dir / "study.toml") << body;
  return LoadStudyFile(dir / "study.toml");
}

const std::string kStudy = R"(name = "t"
base = "tiny.toml"
samples = 6
seed = 7
[grid]
"limiter.dv_max_mps" = [2.0, 4.0]
[random]
"game.weight_scale" = { log_uniform = [0.01, 1.0] }
"autopilot.actuator_tau_s" = { uniform = [0.02, 0.1] }
"uav.position_m" = { jitter_normal_m = [10.0, 10.0, 5.0] }
)";

TEST(Study, AVariantIsAFunctionOfTheStudyAndItsIndex) {
  const TempDir d("variant");
  const StudySpec s = Study(d, kStudy);
  ASSERT_EQ(s.variant_count(), 12);
  const VariantMaker m1(s), m2(s);
  EXPECT_EQ(m1.Make(7).scene_toml, m2.Make(7).scene_toml);
  EXPECT_NE(m1.Make(7).scene_toml, m1.Make(8).scene_toml);
  // Columns: grid, then random keys in key order, vectors by component, per-UAV keys per UAV.
  const std::vector<std::string> cols = m1.columns();
  ASSERT_EQ(cols.size(), 1u + 3u + 1u + 9u);
  EXPECT_EQ(cols[0], "limiter.dv_max_mps");
  EXPECT_EQ(cols[1], "autopilot.actuator_tau_s[0]");
  EXPECT_EQ(cols[4], "game.weight_scale");
  EXPECT_EQ(cols[5], "uav[a].position_m[0]");
  EXPECT_EQ(cols[13], "uav[c].position_m[2]");
  // Varied() is Make()'s values without the scene text, bit for bit.
  for (long i = 0; i < s.variant_count(); ++i) {
    const std::vector<double> a = m1.Varied(i), b = m2.Make(i).varied;
    ASSERT_EQ(a.size(), b.size()) << i;
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0) << i;
  }
  // Variant 7 is grid point 1 (dv_max 4), draw 1.
  const Variant v = m1.Make(7);
  EXPECT_DOUBLE_EQ(v.varied[0], 4.0);
  // A scalar range on a 3-vector key: one draw for all three components.
  EXPECT_EQ(v.varied[1], v.varied[2]);
  EXPECT_EQ(v.varied[1], v.varied[3]);
  EXPECT_GE(v.varied[1], 0.02);
  EXPECT_LT(v.varied[1], 0.1);
  EXPECT_GE(v.varied[4], 0.01);
  EXPECT_LT(v.varied[4], 1.0);
  // Jitter is added to the base value, independently per UAV.
  EXPECT_NE(v.varied[5], 0.0);
  EXPECT_NE(v.varied[5] - 0.0, v.varied[8] - (-10.0));
  // The same index with another key added: the other keys' draws do not move.
  const TempDir d2("variant2");
  const StudySpec s2 = Study(d2, kStudy + "\"autopilot.thrust_max_N\" = { uniform = [350.0, 450.0] }\n");
  const VariantMaker m3(s2);
  const Variant w = m3.Make(7);
  auto at = [](const VariantMaker& m, const Variant& x, const std::string& col) {
    for (size_t i = 0; i < m.columns().size(); ++i) {
      if (m.columns()[i] == col) return x.varied[i];
    }
    ADD_FAILURE() << "no column " << col;
    return 0.0;
  };
  for (const char* col : {"game.weight_scale", "autopilot.actuator_tau_s[0]", "uav[b].position_m[1]"}) {
    EXPECT_EQ(at(m3, w, col), at(m1, v, col)) << col;
  }
}

TEST(Study, DrawsAreUniformAndNormal) {
  // Moments of 20 000 draws against their expectations (5 standard errors).
  double sum = 0, sum2 = 0, nsum = 0, nsum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    DrawStream d(3, i, "x");
    const double u = d.Uniform01(), z = d.Normal();
    sum += u;
    sum2 += u * u;
    nsum += z;
    nsum2 += z * z;
  }
  EXPECT_NEAR(sum / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(sum2 / n - (sum / n) * (sum / n), 1.0 / 12, 0.005);
  EXPECT_NEAR(nsum / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(nsum2 / n, 1.0, 0.05);
}

TEST(Study, ResultsAreTheSameBytesWhateverTheThreadsAndShards) {
  const TempDir d("bytes");
  const StudySpec s = Study(d, kStudy);
  auto run = [&](const std::string& name, int jobs, int k, int n) {
    StudyRunOptions o;
    o.out_dir = d / name;
    o.jobs = jobs;
    o.shard_index = k;
    o.shard_count = n;
    return RunStudy(s, o);
  };
  run("j1", 1, 0, 1);
  run("j2", 2, 0, 1);
  const std::string ref = Slurp(d / "j1" / "results.csv");
  ASSERT_FALSE(ref.empty());
  EXPECT_EQ(Slurp(d / "j2" / "results.csv"), ref);
  for (int n : {3, 4}) {
    const std::string name = "shards" + std::to_string(n);
    for (int k = n - 1; k >= 0; --k) run(name, 2, k, n);
    EXPECT_FALSE(fs::exists(d / name / "results.csv"));  // only merge writes it
    MergeStudy(d / name);
    EXPECT_EQ(Slurp(d / name / "results.csv"), ref) << n << " shards";
  }
  // 13 lines: the header and 12 variants, sorted by index.
  const study::ResultsTable t = study::ReadResults(d / "j1" / "results.csv");
  ASSERT_EQ(t.rows.size(), 12u);
  for (size_t i = 0; i < t.rows.size(); ++i) EXPECT_EQ(t.rows[i].index, static_cast<long>(i));
}

// o, stopped after n variants as SIGTERM would stop it (RunStudy throws
// "interrupted"); finished counts the variants done.
StudyRunOptions StoppedAfter(const StudyRunOptions& o, long n, std::atomic<long>& finished) {
  StudyRunOptions stop = o;
  stop.progress = [&finished](long done, long) { finished = done; };
  stop.should_stop = [&finished, n] { return finished.load() >= n; };
  stop.stop_error = [] { return std::make_exception_ptr(std::runtime_error("interrupted")); };
  return stop;
}

TEST(Study, AStoppedRunResumesToTheSameResults) {
  const TempDir d("resume");
  const StudySpec s = Study(d, kStudy);
  StudyRunOptions o;
  o.out_dir = d / "ref";
  o.jobs = 2;
  RunStudy(s, o);
  // Stop after 5 variants, as SIGTERM would; then tear the last line as SIGKILL might.
  std::atomic<long> finished{0};
  StudyRunOptions stop = StoppedAfter(o, 5, finished);
  stop.out_dir = d / "stopped";
  stop.jobs = 1;
  EXPECT_THROW(RunStudy(s, stop), std::runtime_error);
  const fs::path shard = d / "stopped" / "shards" / "0-of-1.csv";
  const study::ResultsTable partial = study::ReadResults(shard);
  ASSERT_GT(partial.rows.size(), 0u);
  ASSERT_LT(partial.rows.size(), 12u);
  EXPECT_FALSE(fs::exists(d / "stopped" / "results.csv"));
  std::ofstream(shard, std::ios::app) << "11,4,0.05";  // a torn line
  StudyRunOptions resume = o;
  resume.out_dir = d / "stopped";
  resume.resume = true;
  const StudyRunReport rep = RunStudy(s, resume);
  EXPECT_EQ(rep.skipped, static_cast<long>(partial.rows.size()));
  EXPECT_EQ(rep.ran, 12 - rep.skipped);
  EXPECT_EQ(Slurp(d / "stopped" / "results.csv"), Slurp(d / "ref" / "results.csv"));
}

// A fresh run into a merged folder of the same study leaves the merge as it
// was until its own merge replaces it: stopped part-way, the folder still
// holds the whole previous results, study.json and timings.csv.
TEST(Study, AFreshRunKeepsThePreviousMergeUntilItsOwn) {
  const TempDir d("fresh_over_merged");
  const StudySpec s = Study(d, kStudy);
  StudyRunOptions o;
  o.out_dir = d / "out";
  o.jobs = 1;
  RunStudy(s, o);
  const std::string results = Slurp(d / "out" / "results.csv"), study_json = Slurp(d / "out" / "study.json");
  ASSERT_FALSE(results.empty());
  std::atomic<long> finished{0};
  const StudyRunOptions stop = StoppedAfter(o, 3, finished);
  EXPECT_THROW(RunStudy(s, stop), std::runtime_error);
  EXPECT_EQ(Slurp(d / "out" / "results.csv"), results);
  EXPECT_EQ(Slurp(d / "out" / "study.json"), study_json);
  EXPECT_TRUE(fs::exists(d / "out" / "timings.csv"));
  RunStudy(s, o);  // and a run to the end merges over it
  EXPECT_EQ(Slurp(d / "out" / "results.csv"), results);
}

// An empty shard (no header), as a full disk leaves it when the shard is
// created, is resumed from the start: refused, it would stop every later
// --resume (as Slurm tasks run).
TEST(Study, AnEmptyShardFromAFullDiskResumes) {
  const TempDir d("emptyshard");
  const StudySpec s = Study(d, kStudy);
  StudyRunOptions o;
  o.out_dir = d / "ref";
  o.jobs = 2;
  RunStudy(s, o);
  fs::create_directories(d / "empty" / "shards");
  std::ofstream(d / "empty" / "shards" / "0-of-1.csv");
  StudyRunOptions resume = o;
  resume.out_dir = d / "empty";
  resume.resume = true;
  const StudyRunReport rep = RunStudy(s, resume);
  EXPECT_EQ(rep.skipped, 0);
  EXPECT_EQ(Slurp(d / "empty" / "results.csv"), Slurp(d / "ref" / "results.csv"));
}

TEST(Study, MergeNamesTheMissingVariantsAndRefusesAnotherStudy) {
  const TempDir d("merge");
  const StudySpec s = Study(d, kStudy);
  StudyRunOptions o;
  o.out_dir = d / "m";
  o.shard_index = 1;
  o.shard_count = 3;
  RunStudy(s, o);
  try {
    MergeStudy(d / "m");
    FAIL() << "merged with shards 0 and 2 missing";
  } catch (const StudyError& e) {
    EXPECT_EQ(std::string(e.what()), (d / "m").string() + ": 8 of 12 variants have no result yet: 0, 2, 3, 5, 6, 8, 9, 11 "
                                                        "(run the missing shards, or `uavform study ... --resume`)");
  }
  // A shard of another study in the same folder.
  const StudySpec other = Study(d, std::string(kStudy).replace(kStudy.find("seed = 7"), 8, "seed = 8"));
  o.shard_index = 0;
  EXPECT_THROW(RunStudy(other, o), StudyError);
}

TEST(Study, AggregatesMatchAHandComputation) {
  // Wilson 95 % interval for 5 of 10: p = 0.5, z = 1.959964:
  // centre = (0.5 + 0.19208) / 1.38415 = 0.5, half = z sqrt(0.025 + 0.0096) / 1.38415 = 0.26339.
  const Interval w = WilsonInterval(5, 10);
  EXPECT_NEAR(w.lo, 0.23659, 1e-5);
  EXPECT_NEAR(w.hi, 0.76341, 1e-5);
  // 8 of 8: lower end n / (n + z^2) = 8 / 11.8415 = 0.67559.
  EXPECT_NEAR(WilsonInterval(8, 8).lo, 0.67559, 1e-5);
  EXPECT_DOUBLE_EQ(WilsonInterval(8, 8).hi, 1.0);
  // Type-7 quantiles of 1..4: h = 3p.
  const std::vector<double> x = {1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(Quantile(x, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.95), 3.85);
  EXPECT_DOUBLE_EQ(Quantile(x, 1.0), 4.0);
  study::ResultsTable t;
  auto row = [](long i, const char* status, std::optional<double> tc, std::optional<double> sep) {
    study::VariantRow r;
    r.index = i;
    r.status = status;
    r.converged = tc.has_value();
    r.t_converged_s = tc;
    r.min_separation_m = sep;
    return r;
  };
  t.rows = {row(0, "completed", 10.0, 5.0), row(1, "completed", 20.0, 2.0), row(2, "completed", std::nullopt, 8.0),
            row(3, "envelope_exit", std::nullopt, 1.0), row(4, "invalid", std::nullopt, std::nullopt)};
  const StudyAggregates a = Aggregate(t, 3.658);
  EXPECT_EQ(a.variants, 5);
  EXPECT_EQ(a.ran, 4);
  EXPECT_EQ(a.converged, 2);
  EXPECT_DOUBLE_EQ(a.share_converged, 0.5);
  EXPECT_EQ(a.below_wing_span, 2);
  ASSERT_TRUE(a.t_converged_s);
  EXPECT_DOUBLE_EQ(a.t_converged_s->q[2], 15.0);
  ASSERT_TRUE(a.min_separation_m);
  EXPECT_DOUBLE_EQ(a.min_separation_m->q[2], 3.5);  // of 1, 2, 5, 8
  EXPECT_EQ(a.statuses.at("invalid"), 1);
  EXPECT_EQ(a.statuses.at("envelope_exit"), 1);
}

TEST(Study, AVariantThatMakesAnInvalidSceneIsRecordedNotAnError) {
  const TempDir d("invalid");
  // d up to 1.2: K = 1 - 2 * 0.2 * d <= 0 from d = 2.5 on; pick [0.4, 3.0].
  const StudySpec s = Study(d, "name = \"k\"\nbase = \"tiny.toml\"\nsamples = 8\n[random]\n\"game.d\" = { uniform = [0.4, 3.0] }\n");
  StudyRunOptions o;
  o.out_dir = d / "k";
  RunStudy(s, o);
  const study::ResultsTable t = study::ReadResults(d / "k" / "results.csv");
  int invalid = 0;
  for (const auto& r : t.rows) {
    const bool k_fails = r.varied[0] >= 2.5 || r.varied[1] >= 2.5 || r.varied[2] >= 2.5;
    EXPECT_EQ(r.status == "invalid", k_fails) << r.index << " " << r.message;
    if (r.status == "invalid") {
      ++invalid;
      EXPECT_EQ(r.message.rfind("game.", 0), 0u) << r.message;
      EXPECT_FALSE(r.t_converged_s || r.min_separation_m);
      EXPECT_FALSE(r.converged);
    }
  }
  EXPECT_GT(invalid, 0);
  // An invalid variant's outcomes are empty, "converged" too.
  const std::string csv = Slurp(d / "k" / "results.csv");
  EXPECT_NE(csv.find(",invalid,,,"), std::string::npos) << csv;
  EXPECT_EQ(csv.find(",invalid,0,"), std::string::npos) << csv;
}

// A merge refuses shards that disagree (a row edited in one of two shard
// files covering the same variant) and rows copied from another study's
// shard.
TEST(Study, MergeRefusesConflictingOrForeignRows) {
  const TempDir d("foreign");
  const StudySpec s = Study(d, kStudy);
  StudyRunOptions o;
  o.out_dir = d / "m";
  RunStudy(s, o);  // 0-of-1 covers everything
  for (int k = 0; k < 3; ++k) {
    o.shard_index = k;
    o.shard_count = 3;
    RunStudy(s, o);
  }
  EXPECT_NO_THROW(MergeStudy(d / "m"));  // duplicates that agree are fine
  const fs::path shard = d / "m" / "shards" / "1-of-3.csv";
  const std::string good = Slurp(shard);
  std::string edited = good;
  const size_t at = edited.find(",completed,");
  ASSERT_NE(at, std::string::npos);
  edited.replace(at, 11, ",envelope_exit,");
  std::ofstream(shard) << edited;
  try {
    MergeStudy(d / "m");
    ADD_FAILURE() << "merged two different results of one variant";
  } catch (const StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("has two different results in the shards"), std::string::npos) << e.what();
  }
  // Rows of another study (seed 8) under this study's shard description.
  const StudySpec other = Study(d, std::string(kStudy).replace(kStudy.find("seed = 7"), 8, "seed = 8"));
  StudyRunOptions oo;
  oo.out_dir = d / "other";
  oo.shard_index = 1;
  oo.shard_count = 3;
  RunStudy(other, oo);
  fs::copy_file(d / "other" / "shards" / "1-of-3.csv", shard, fs::copy_options::overwrite_existing);
  try {
    MergeStudy(d / "m");
    ADD_FAILURE() << "merged another study's rows";
  } catch (const StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("varied values are not this study's"), std::string::npos) << e.what();
  }
}

// A cloud scales c and d by N c d of the varied c and d, after the grid has
// set them: scaled by the base scene's c and d, a study of c, d and
// formation size would get K = 1 - N c d <= 0 (invalid variants).
TEST(Study, CloudScalesTheVariedCAndD) {
  const TempDir d("cloud_cd");
  const StudySpec s = Study(d, "name = \"cd\"\nbase = \"tiny.toml\"\nsamples = 3\n[grid]\n\"game.c\" = [0.01, 0.2]\n"
                               "\"game.d\" = [0.1, 0.4]\n[cloud]\nn_uav = 20\n");
  const VariantMaker m(s);
  ASSERT_EQ(m.columns(), (std::vector<std::string>{"game.c[0]", "game.c[1]", "game.c[2]", "game.d[0]", "game.d[1]", "game.d[2]",
                                                    "cloud.n_uav", "cloud.cd_scale"}));
  constexpr double kTol = 1e-12;
  for (long i = 0; i < s.variant_count(); ++i) {
    const Variant v = m.Make(i);
    const double c = v.varied[0], dd = v.varied[3], n_followers = v.varied[6] - 1;
    // The scale that brings N c d of the grid's c and d down to 0.5, or 1.
    const double want = std::min(1.0, std::sqrt(0.5 / (n_followers * c * dd)));
    EXPECT_NEAR(v.varied[7], want, kTol) << "variant " << i;
    const Scenario sc = ParseScene(v.scene_toml, "v.toml");  // throws for K <= 0
    EXPECT_NEAR(sc.weights.c.x(), want * c, kTol) << "variant " << i;
    EXPECT_NEAR(sc.weights.d.x(), want * dd, kTol) << "variant " << i;
    EXPECT_LE(n_followers * sc.weights.c.x() * sc.weights.d.x(), 0.5 + kTol) << "variant " << i;
  }
}

// A row of a hand-made results table.
VariantRow Row(long index, const std::string& status, bool converged, std::optional<double> t_s, double w_final_m2,
               double min_separation_m) {
  VariantRow r;
  r.index = index;
  r.status = status;
  r.converged = converged;
  r.t_converged_s = t_s;
  r.w_final_max_m2 = w_final_m2;
  r.min_separation_m = min_separation_m;
  return r;
}

std::vector<long> Indices(const std::vector<const VariantRow*>& rows) {
  std::vector<long> out;
  for (const VariantRow* r : rows) out.push_back(r->index);
  return out;
}

// Failures rank by how far they ended (w_final_max, the largest first), not
// by index: a study where variants 0-4 failed near the goal and 5 and 6 far
// from it lists 5 and 6 first.
TEST(Study, TheSlowestListRanksFailuresByHowFarTheyEnded) {
  ResultsTable t;
  t.rows = {Row(0, "envelope_exit", false, std::nullopt, 2.4, 9.0),  Row(1, "envelope_exit", false, std::nullopt, 24.7, 9.0),
            Row(2, "completed", false, std::nullopt, 12.0, 0.5),      Row(3, "completed", true, 30.0, 0.5, 8.0),
            Row(4, "completed", true, 20.0, 0.4, 0.097),              Row(5, "envelope_exit", false, std::nullopt, 945.0, 9.0),
            Row(6, "completed", false, std::nullopt, 716.0, 6.0),     Row(7, "invalid", false, std::nullopt, 0.0, 0.0),
            Row(8, "completed", true, 30.0, 0.5, 0.10)};
  t.rows[7].w_final_max_m2.reset();
  t.rows[7].min_separation_m.reset();
  EXPECT_EQ(Indices(SlowestFirst(t)), (std::vector<long>{5, 1, 0, 6, 2, 3, 8, 4}));
  EXPECT_EQ(Indices(FastestFirst(t)), (std::vector<long>{4, 3, 8}));
  // keep = 1: the slowest and the fastest, then the largest final w and the closest approach, without repeats.
  EXPECT_EQ(SelectKept(t, 1, {"t_converged"}), (std::vector<long>{5, 4}));
  EXPECT_EQ(SelectKept(t, 1, {"t_converged", "min_separation"}), (std::vector<long>{5, 4}));  // 4 is also the closest
  EXPECT_EQ(SelectKept(t, 2, {"t_converged", "min_separation"}), (std::vector<long>{5, 1, 4, 3, 8}));
  EXPECT_EQ(SelectKept(t, 2, {"min_separation", "w_final"}), (std::vector<long>{4, 8, 5, 6}));
  EXPECT_EQ(SelectKept(t, 0, {"t_converged", "w_final", "min_separation"}), std::vector<long>{});
}

struct BadStudy {
  std::string body, error;  // error after "FILE:"
};

TEST(Study, BadStudyFilesNameTheFileLineAndKey) {
  const TempDir d("bad");
  std::ofstream(d / "tiny.toml") << kBase;
  const std::string head = "name = \"b\"\nbase = \"tiny.toml\"\n";
  const BadStudy cases[] = {
      {head + "sample = 3\n", "3: sample: unknown key (name, description, base, samples, seed, keep, keep_by, common_draws, [grid], [random], [cloud])"},
      {head + "keep_by = \"t_converged\"\n", "3: keep_by: expected an array of t_converged, w_final, min_separation, got a string"},
      {head + "keep_by = []\n", "3: keep_by: give at least one of t_converged, w_final, min_separation"},
      {head + "keep_by = [\"fastest\"]\n", "3: keep_by: \"fastest\" is not one of t_converged, w_final, min_separation"},
      {head + "keep_by = [\"w_final\", \"w_final\"]\n", "3: keep_by: \"w_final\" is listed twice"},
      {head + "[random]\n\"limiter.dv_max_mpz\" = { uniform = [1.0, 2.0] }\n", "4: random.limiter.dv_max_mpz: \"limiter.dv_max_mpz\" is not a scene key"},
      {head + "[random]\n\"limitr.dv_max_mps\" = { uniform = [1.0, 2.0] }\n", "4: random.limitr.dv_max_mps: \"limitr.dv_max_mps\" is not a scene key"},
      {head + "[grid]\n\"limiter.dv_max_mps\" = [2.0, -1.0]\n",
       "4: grid.limiter.dv_max_mps: value -1 makes the base scene invalid: limiter.dv_max_mps: must be in [0.001, 300], got -1"},
      {head + "[random]\n\"limiter.dv_max_mps\" = { uniform = [-1.0, 2.0] }\n",
       "4: random.limiter.dv_max_mps.uniform: lo -1 makes the base scene invalid: limiter.dv_max_mps: must be in [0.001, 300], got -1"},
      {head + "[random]\n\"game.weight_scale\" = { log_uniform = [0.0, 1.0] }\n", "4: random.game.weight_scale.log_uniform: needs 0 < lo, got 0"},
      {head + "[random]\n\"game.weight_scale\" = { uniform = [2.0, 1.0] }\n", "4: random.game.weight_scale.uniform: needs lo < hi, got [2, 1]"},
      {head + "[random]\n\"game.weight_scale\" = { normal = [1.0] }\n", "4: random.game.weight_scale.normal: expected [mean, sd]"},
      {head + "[random]\n\"game.weight_scale\" = { jitter_normal_m = [1.0, 1.0, 1.0] }\n",
       "4: random.game.weight_scale.jitter_normal_m: a scalar key takes one sd"},
      // An sd that can draw -inf (1e308) is refused here, not written into a shard that merge refuses.
      {head + "[random]\n\"uav.position_m\" = { jitter_normal_m = 1e308 }\n",
       "4: random.uav.position_m.jitter_normal_m: must be at most 1e12, got 1e308"},
      {head + "[random]\n\"game.weight_scale\" = { normal = [1.0, 1e300] }\n",
       "4: random.game.weight_scale.normal: needs sd <= 1e12, got 1e300"},
      {head + "[random]\n\"game.max_iterations\" = { jitter_normal_m = 3.0 }\n",
       "4: random.game.max_iterations.jitter_normal_m: an integer key cannot be jittered; use uniform or normal"},
      {head + "[random]\n\"game.weight_scale\" = { poisson = [1.0] }\n",
       "4: random.game.weight_scale: unknown distribution \"poisson\" (uniform, log_uniform, normal, jitter_normal_m, jitter_uniform_m)"},
      {head + "[random]\n\"limiter.kind\" = { uniform = [1.0, 2.0] }\n",
       "4: random.limiter.kind: a string or boolean key is varied on a [grid], by its values"},
      {head + "[random]\n\"game.tolerance\" = { jitter_normal_m = 0.1 }\n",
       "4: random.game.tolerance.jitter_normal_m: jitter is added to the base value, and the base scene does not set "
       "game.tolerance; set it there or use uniform or normal"},
      {head + "samples = 3\n", "3: samples: more than one sample per grid point needs a [random] key or a [cloud]; the draws would be identical"},
      {head + "[grid]\n\"limiter.dv_max_mps\" = [2.0]\n[random]\n\"limiter.dv_max_mps\" = { uniform = [1.0, 2.0] }\n",
       "6: random.limiter.dv_max_mps: the key is also in [grid]; vary it in one of them"},
      {"name = \"../x\"\nbase = \"tiny.toml\"\n", "1: name: must not start with '.' (it names the output folder out/<name>/)"},
      {"name = \"a/b\"\nbase = \"tiny.toml\"\n", "1: name: must be a plain name, without '/' or '\\' (it names the output folder out/<name>/)"},
      {"name = \"b\"\nbase = \"nope.toml\"\n", "2: base: no built-in scene \"nope.toml\" and no file " + (d / "nope.toml").string() +
                                                " (built-in scenes: echelon_climb, paper_hexagon, paper_literal, swarm_64, vee_nine)"},
      {"name = \"b\"\nbase = \"tiny.toml\"\nseed = -1\n", "3: seed: must be in [0, 9223372036854775807], got -1"},
      {"name = \"b\"\nbase = \"tiny.toml\"\n[grid\n", "3: TOML syntax error: Error while parsing table header: expected ']', saw '\\n'"},
  };
  for (const BadStudy& c : cases) {
    std::ofstream(d / "s.toml") << c.body;
    try {
      LoadStudyFile(d / "s.toml");
      ADD_FAILURE() << "accepted:\n" << c.body;
    } catch (const StudyError& e) {
      EXPECT_EQ(std::string(e.what()), (d / "s.toml").string() + ":" + c.error) << c.body;
    }
  }
  // An invalid base scene: its own error, inside the study's.
  std::ofstream(d / "bad_base.toml") << "[airframe]\nmass_kg = -1\n";
  std::ofstream(d / "s.toml") << "name = \"b\"\nbase = \"bad_base.toml\"\n";
  try {
    LoadStudyFile(d / "s.toml");
    ADD_FAILURE();
  } catch (const StudyError& e) {
    EXPECT_EQ(std::string(e.what()).rfind((d / "s.toml").string() + ":2: base: the base scene is invalid: " + (d / "bad_base.toml").string() + ":", 0), 0u)
        << e.what();
  }
}

// A study file or base scene that is not a file is refused unread: a FIFO
// would block in open(), deaf to SIGTERM, and /dev/zero would be read until
// memory ran out.
TEST(Study, AStudyOrBaseSceneThatIsNotAFileIsRefusedUnread) {
  const TempDir d("not_a_file");
  const std::string not_a_file = "it is not a regular file (a FIFO, socket or device)";
  for (const char* device : {"/dev/zero", "/dev/null"}) {
    try {
      LoadStudyFile(device);
      ADD_FAILURE() << device;
    } catch (const BadInput& e) {
      EXPECT_EQ(std::string(e.what()), std::string(device) + ": cannot read study file: " + not_a_file);
    }
  }
  {
    ::uavform::test::FifoThatUnblocks fifo(d / "fifo.toml");
    ASSERT_TRUE(fifo.ok());
    try {
      LoadStudyFile(d / "fifo.toml");
      ADD_FAILURE();
    } catch (const BadInput& e) {
      EXPECT_EQ(std::string(e.what()), (d / "fifo.toml").string() + ": cannot read study file: " + not_a_file);
    }
  }
  std::ofstream(d / "s.toml") << "name = \"b\"\nbase = \"base.toml\"\n";
  ::uavform::test::FifoThatUnblocks fifo(d / "base.toml");
  ASSERT_TRUE(fifo.ok());
  try {
    LoadStudyFile(d / "s.toml");
    ADD_FAILURE();
  } catch (const StudyError& e) {
    EXPECT_EQ(std::string(e.what()), (d / "s.toml").string() + ":2: base: cannot read " + (d / "base.toml").string() + ": " + not_a_file);
  }
}

TEST(Study, TheDocumentedExampleStudyReadsAsCommented) {
  const TempDir d("minimum");
  std::ofstream(d / "s.toml") << R"(name = "paper_robustness"          # output folder out/<name>/ by default
description = "..."
base = "paper_hexagon"             # a built-in scene name, or a path relative to this file
samples = 1000                     # random draws; with a [grid], draws per grid point
seed = 1

[grid]                             # cartesian product; any scene key by its dotted path
"limiter.dv_max_mps" = [2.0, 3.0, 5.0]

[random]                           # distributions
"game.weight_scale" = { log_uniform = [0.01, 1.0] }
"autopilot.actuator_tau_s" = { uniform = [0.02, 0.1] }      # a scalar range for a 3-vector key sets all three components to one draw
"uav.position_m" = { jitter_normal_m = [10.0, 10.0, 5.0] }  # every UAV's start, independently
)";
  const StudySpec s = LoadStudyFile(d / "s.toml");
  EXPECT_EQ(s.variant_count(), 3000);
  EXPECT_EQ(s.base_source, "paper_hexagon (built-in)");
  const Variant v = VariantMaker(s).Make(2999);
  EXPECT_DOUBLE_EQ(v.varied[0], 5.0);
}

}  // namespace
}  // namespace uavform::study

namespace uavform::study {
namespace {

// The values a variant's scene gives a key.
Scenario SceneOf(const VariantMaker& m, long index) {
  return ParseScene(m.Make(index).scene_toml, "variant.toml");
}

TEST(Study, StringAndBooleanKeysAreVariedOnAGridByName) {
  const TempDir d("categorical");
  std::ofstream(d / "tiny.toml") << std::string(kBase) + "[turbulence]\nintensity = \"light\"\n";
  std::ofstream(d / "s.toml") << R"(name = "c"
base = "tiny.toml"
samples = 3
seed = 5
common_draws = true
[grid]
"controller.kind" = ["sng", "pd_slot", "consensus"]
"safety.enabled" = [false, true]
[random]
"uav.position_m" = { jitter_normal_m = [4.0, 4.0, 1.0] }
)";
  const StudySpec s = LoadStudyFile(d / "s.toml");
  ASSERT_EQ(s.variant_count(), 18);
  ASSERT_EQ(s.grid[0].labels, (std::vector<std::string>{"sng", "pd_slot", "consensus"}));  // as written
  const VariantMaker m(s);
  // Variant index = (grid point * samples + draw); the last grid key varies fastest.
  for (long i = 0; i < s.variant_count(); ++i) {
    const Scenario v = SceneOf(m, i);
    const long g = i / 3, kind = g / 2, safe = g % 2;
    EXPECT_EQ(ToString(v.controller.kind), s.grid[0].labels[kind]) << i;
    EXPECT_EQ(v.safety.enabled, safe == 1) << i;
    // The recorded values are the places of the names.
    EXPECT_EQ(m.Make(i).varied[0], kind);
    EXPECT_EQ(m.Make(i).varied[1], safe);
    // Common draws: the same starts and the same air at every grid point.
    const Scenario first = SceneOf(m, i % 3);
    EXPECT_EQ(v.uavs[1].position_m, first.uavs[1].position_m) << i;
    EXPECT_EQ(v.atmosphere.turbulence.seed, first.atmosphere.turbulence.seed) << i;
  }
  // Each draw flies its own turbulence.
  EXPECT_NE(SceneOf(m, 0).atmosphere.turbulence.seed, SceneOf(m, 1).atmosphere.turbulence.seed);
  // The resolved study reads back to the same study.
  EXPECT_EQ(StudyHash(StudyFromResolvedJson(ResolvedStudyJson(s), "r.json")), StudyHash(s));
  EXPECT_EQ(StudyFromResolvedJson(ResolvedStudyJson(s), "r.json").grid[0].labels, s.grid[0].labels);
}

TEST(Study, WithoutCommonDrawsEachVariantDrawsItsOwn) {
  const TempDir d("own_draws");
  std::ofstream(d / "tiny.toml") << kBase;
  std::ofstream(d / "s.toml") << "name = \"o\"\nbase = \"tiny.toml\"\nsamples = 2\nseed = 5\n[grid]\n"
                                 "\"safety.enabled\" = [false, true]\n[random]\n\"uav.position_m\" = { jitter_normal_m = 4.0 }\n";
  const StudySpec s = LoadStudyFile(d / "s.toml");  // a VariantMaker keeps a reference to its study
  const VariantMaker m(s);
  EXPECT_NE(SceneOf(m, 0).uavs[1].position_m, SceneOf(m, 2).uavs[1].position_m);
}

TEST(Study, VaryingAKeyOfAnAbsentTableMustNotSwitchItsFeatureOn) {
  const TempDir d("switch_on");
  std::ofstream(d / "tiny.toml") << kBase;  // no [turbulence], no [safety]
  const std::string head = "name = \"b\"\nbase = \"tiny.toml\"\n[grid]\n";
  auto error_of = [&](const std::string& body) -> std::string {
    std::ofstream(d / "s.toml") << head + body;
    try {
      LoadStudyFile(d / "s.toml");
      return "";
    } catch (const StudyError& e) {
      return e.what();
    }
  };
  EXPECT_EQ(error_of("\"turbulence.seed\" = [1, 2]\n"),
            (d / "s.toml").string() +
                ":4: grid.turbulence.seed: the base scene has no [turbulence] table, so varying turbulence.seed would switch "
                "Dryden turbulence on in every variant; write [turbulence] into the base scene (with model = \"none\" to keep "
                "it off), or vary turbulence.model too");
  EXPECT_EQ(error_of("\"safety.min_distance_m\" = [5.0, 6.0]\n"),
            (d / "s.toml").string() +
                ":4: grid.safety.min_distance_m: the base scene has no [safety] table, so varying safety.min_distance_m would "
                "switch the safety filter on in every variant; write [safety] into the base scene (with enabled = false to "
                "keep it off), or vary safety.enabled too");
  // Varying the switch too, or a base scene with the table, is explicit.
  EXPECT_EQ(error_of("\"safety.min_distance_m\" = [5.0, 6.0]\n\"safety.enabled\" = [false, true]\n"), "");
  std::ofstream(d / "tiny.toml") << kBase << "[turbulence]\nmodel = \"none\"\n";
  EXPECT_EQ(error_of("\"turbulence.seed\" = [1, 2]\n"), "");
}

TEST(Study, BadStringAndBooleanValuesNameTheValidOnes) {
  const TempDir d("categorical_bad");
  std::ofstream(d / "tiny.toml") << kBase;
  const std::string head = "name = \"b\"\nbase = \"tiny.toml\"\n[grid]\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"\"controller.kind\" = [\"sng\", \"bogus\"]\n",
       "4: grid.controller.kind: value bogus makes the base scene invalid: controller.kind: must be \"sng\", \"pd_slot\" or "
       "\"consensus\", got \"bogus\""},
      {"\"safety.enabled\" = [1]\n", "4: grid.safety.enabled: the key holds true or false, got an integer"},
      {"\"turbulence.intensity\" = [\"light\", 2.0]\n", "4: grid.turbulence.intensity: the key holds a string, got a floating-point number"},
      {"\"controller.kind\" = [\"sng\", \"sng\"]\n", "4: grid.controller.kind: the value sng is given twice"},
      {"\"turbulence.seed\" = [1, -1]\n",
       "4: grid.turbulence.seed: value -1 makes the base scene invalid: turbulence.seed: must be an integer >= 0, got -1"},
      {"safety.enabled = [false, true]\n",
       "4: grid.safety: a table, not a list of values: write a dotted scene key in quotes, \"safety.enabled\" = [...]"},
  };
  for (const auto& [body, error] : cases) {
    std::ofstream(d / "s.toml") << head + body;
    try {
      LoadStudyFile(d / "s.toml");
      ADD_FAILURE() << body;
    } catch (const StudyError& e) {
      EXPECT_EQ(std::string(e.what()), (d / "s.toml").string() + ":" + error);
    }
  }
}

}  // namespace
}  // namespace uavform::study
