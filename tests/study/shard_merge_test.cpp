// study/index_ordered_lines.hpp and the streaming merge (MergeStudy): shard
// files read in index order whatever order they were written in, and merges
// of every shipped study checked against the in-memory merge they replace
// (every shard read into one table, sorted) and against the shards' lines
// concatenated and sorted as text.

#include "study/index_ordered_lines.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "io/interrupt.hpp"
#include "run/number_text.hpp"
#include "sim/scene_file.hpp"
#include "study/aggregates.hpp"
#include "study/rankings.hpp"
#include "study/results_table.hpp"
#include "study/study_runner.hpp"
#include "../test_files.hpp"
#include "synthetic_shards.hpp"

namespace uavform::study {
namespace {

namespace fs = std::filesystem;
using ::uavform::test::Slurp;
using ::uavform::test::TempDir;

std::vector<std::pair<long, std::string>> ReadAll(IndexOrderedLines& in) {
  std::vector<std::pair<long, std::string>> out;
  long i = 0;
  std::string_view line;
  while (in.Next(i, line)) out.emplace_back(i, std::string(line));
  return out;
}

TEST(IndexOrderedLines, ReadsAFileInIndexOrderWhateverOrderItWasWrittenIn) {
  const TempDir d("ordered");
  std::ofstream(d / "in_order.csv") << "index,x\n0,a\n1,b\n\n1,c\n4,d\n";
  std::ofstream(d / "shuffled.csv") << "index,x\n3,a\n1,b\n2,c\n\n1,d\n0,e\n5,torn";
  IndexOrderedLines straight(d / "in_order.csv", IndexOrderedLines::BadIndex::kRefuse);
  EXPECT_TRUE(straight.in_order());
  EXPECT_EQ(straight.header(), "index,x");
  EXPECT_EQ(ReadAll(straight), (std::vector<std::pair<long, std::string>>{{0, "0,a"}, {1, "1,b"}, {1, "1,c"}, {4, "4,d"}}));
  // Small blocks: most reads are outside the block in memory.
  IndexOrderedLines shuffled(d / "shuffled.csv", IndexOrderedLines::BadIndex::kRefuse, 16);
  EXPECT_FALSE(shuffled.in_order());
  EXPECT_EQ(shuffled.lines(), 5u);  // not the empty line, not the torn last one
  long i = 0;
  std::string_view line;
  std::vector<std::pair<std::string, size_t>> seen;
  while (shuffled.Next(i, line)) seen.emplace_back(std::string(line), shuffled.reader().line_number());
  // A repeated index keeps file order; each line knows its line number.
  EXPECT_EQ(seen, (std::vector<std::pair<std::string, size_t>>{{"0,e", 7}, {"1,b", 3}, {"1,d", 6}, {"2,c", 4}, {"3,a", 2}}));
}

TEST(IndexOrderedLines, ABadIndexIsNamedOrSkipped) {
  const TempDir d("badindex");
  std::ofstream(d / "bad.csv") << "index,x\n2,a\n1,b\nx1,c\n";
  try {
    IndexOrderedLines in(d / "bad.csv", IndexOrderedLines::BadIndex::kRefuse);
    ADD_FAILURE() << "read an index x1";
  } catch (const ResultsError& e) {
    EXPECT_EQ(std::string(e.what()), (d / "bad.csv").string() + ":4: index: \"x1\" is not an index");
  }
  IndexOrderedLines skip(d / "bad.csv", IndexOrderedLines::BadIndex::kSkip);
  EXPECT_EQ(ReadAll(skip), (std::vector<std::pair<long, std::string>>{{1, "1,b"}, {2, "2,a"}}));
  std::ofstream(d / "empty.csv").flush();
  IndexOrderedLines empty(d / "empty.csv", IndexOrderedLines::BadIndex::kRefuse);
  EXPECT_TRUE(empty.empty_file());
  EXPECT_EQ(ReadAll(empty).size(), 0u);
}

// A quoted index is an index (a shard saved by a spreadsheet); the header is
// checked before any index is read; what is not an index is shown short and
// printable; with kSkip a line with no comma is not a line of the file.
TEST(IndexOrderedLines, QuotedIndicesHeaderFirstAndJunk) {
  const TempDir d("quoted");
  std::ofstream(d / "quoted.csv") << "index,x\n\"2\",a\n0,b\n";
  IndexOrderedLines quoted(d / "quoted.csv", IndexOrderedLines::BadIndex::kRefuse);
  EXPECT_EQ(ReadAll(quoted), (std::vector<std::pair<long, std::string>>{{0, "0,b"}, {2, "\"2\",a"}}));
  std::string junk = "\x01\x02" "binary";
  junk += std::string(100, 'z') + ",1\n";
  std::ofstream(d / "junk.csv") << "not,a,header\n" << junk;
  const auto refuse_header = [](const std::string& h) {
    if (h != "index,x") throw ResultsError("header: " + h);
  };
  try {
    IndexOrderedLines in(d / "junk.csv", IndexOrderedLines::BadIndex::kRefuse, 1 << 20, refuse_header);
    ADD_FAILURE() << "read a file with another header";
  } catch (const ResultsError& e) {
    EXPECT_EQ(std::string(e.what()), "header: not,a,header");
  }
  try {
    IndexOrderedLines in(d / "junk.csv", IndexOrderedLines::BadIndex::kRefuse);
    ADD_FAILURE() << "read junk as an index";
  } catch (const ResultsError& e) {
    EXPECT_EQ(std::string(e.what()), (d / "junk.csv").string() + ":2: index: \"??binary" + std::string(32, 'z') + "\" is not an index");
  }
  std::ofstream(d / "times.csv") << "index,wall_s\n5\n3,0.1\n";
  IndexOrderedLines times(d / "times.csv", IndexOrderedLines::BadIndex::kSkip);
  EXPECT_EQ(ReadAll(times), (std::vector<std::pair<long, std::string>>{{3, "3,0.1"}}));
}

TEST(IndexMerge, InterleavesSourcesByIndexEqualIndicesInSourceOrder) {
  const TempDir d("imerge");
  std::ofstream(d / "a.csv") << "h\n4,a4\n1,a1\n2,a2\n";
  std::ofstream(d / "b.csv") << "h\n0,b0\n2,b2\n5,b5\n";
  std::ofstream(d / "c.csv") << "h\n2,c2\n";
  std::vector<std::unique_ptr<IndexOrderedLines>> sources;
  for (const char* f : {"a.csv", "b.csv", "c.csv"}) sources.push_back(std::make_unique<IndexOrderedLines>(d / f, IndexOrderedLines::BadIndex::kRefuse));
  IndexMerge m(std::move(sources));
  long i = 0;
  std::string_view line;
  size_t s = 0;
  std::string got;
  while (m.Next(i, line, s)) got += std::string(line) + "@" + std::to_string(s) + " ";
  EXPECT_EQ(got, "0,b0@1 1,a1@0 2,a2@0 2,b2@1 2,c2@2 4,a4@0 5,b5@1 ");
}

// The in-memory merge that the streaming one replaces: every shard read
// whole (torn tails dropped), the first row of each index, sorted.
ResultsTable InMemoryMerge(const fs::path& dir) {
  ResultsTable t;
  std::map<long, VariantRow> rows;
  for (const auto& e : fs::directory_iterator(dir / "shards")) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".csv" || name.find(".timings") != std::string::npos) continue;
    ResultsTable s = ReadResults(e.path(), true);
    t.varied_columns = s.varied_columns;
    for (auto& r : s.rows) rows.emplace(r.index, std::move(r));
  }
  for (auto& [i, r] : rows) t.rows.push_back(std::move(r));
  return t;
}

void ExpectQuantiles(const nlohmann::json& j, const std::optional<Quantiles>& q, const std::string& what) {
  ASSERT_TRUE(q.has_value()) << what;
  const char* names[5] = {"p05", "p25", "p50", "p75", "p95"};
  for (int k = 0; k < 5; ++k) EXPECT_EQ(j.at(names[k]).get<double>(), q->q[k]) << what << " " << names[k];
  EXPECT_EQ(j.at("n").get<long>(), q->n) << what;
}

TEST(StreamingMerge, GivesTheInMemoryMergesBytesForEveryShippedStudy) {
  const TempDir d("shipped");
  for (const auto& e : fs::directory_iterator(fs::path(UAVFORM_SOURCE_DIR) / "studies")) {
    if (e.path().extension() != ".toml") continue;
    SCOPED_TRACE(e.path().filename().string());
    const StudySpec spec = LoadStudyFile(e.path());
    const fs::path dir = d / e.path().stem();
    // 3 shards: one in order, two in a completion order; each torn at the end.
    test::WriteSyntheticShards(dir, spec, 3, 8, true);
    MergeOptions o;
    o.keep = 0;  // the kept runs would be simulated: TopRowsAreTheFirstOfTheRanking checks the choice
    const MergeReport rep = MergeStudy(dir, o);
    const ResultsTable t = InMemoryMerge(dir);
    ASSERT_EQ(static_cast<long>(t.rows.size()), spec.variant_count());
    WriteResults(d / "reference.csv", t);
    EXPECT_EQ(Slurp(dir / "results.csv"), Slurp(d / "reference.csv"));
    EXPECT_EQ(Slurp(dir / "results.csv"), test::ConcatenatedAndSorted(dir, ".csv", ResultsHeader(t.varied_columns)));
    EXPECT_EQ(Slurp(dir / "timings.csv"), test::ConcatenatedAndSorted(dir, ".timings.csv", "index,wall_s\n"));
    const Scenario base = ParseScene(spec.base_text, spec.base_source);
    const StudyAggregates a = Aggregate(t, 2 * base.airframe.semi_span_m);
    const nlohmann::json j = nlohmann::json::parse(Slurp(dir / "study.json")).at("aggregates");
    EXPECT_EQ(j.at("variants").get<long>(), a.variants);
    EXPECT_EQ(j.at("ran").get<long>(), a.ran);
    EXPECT_EQ(j.at("converged").get<long>(), a.converged);
    EXPECT_EQ(j.at("share_converged").get<double>(), a.share_converged);
    EXPECT_EQ(j.at("below_wing_span").get<long>(), a.below_wing_span);
    EXPECT_EQ(j.at("below_wing_span_from_outside").get<long>(), a.below_wing_span_from_outside);
    const auto statuses = j.at("statuses").get<std::map<std::string, long>>();
    EXPECT_EQ(statuses, a.statuses);
    EXPECT_EQ(a.statuses.size(), 4u);  // every status is in the made-up rows
    ExpectQuantiles(j.at("t_converged_s"), a.t_converged_s, "t_converged_s");
    ExpectQuantiles(j.at("min_separation_m"), a.min_separation_m, "min_separation_m");
    EXPECT_EQ(rep.aggregates.variants, a.variants);
  }
}

// Each ranking's first k as rows stream past in any order are the first k of
// the sorted ranking.
TEST(StreamingMerge, TopRowsAreTheFirstOfTheRanking) {
  ResultsTable t;
  for (long i = 0; i < 500; ++i) t.rows.push_back(test::SyntheticRow((i * 7919) % 500, {0.0}));
  for (Ranking r : {Ranking::kSlowest, Ranking::kFastest, Ranking::kLargestFinalW, Ranking::kClosest}) {
    const auto ranked = Ranked(t, r);
    ASSERT_GT(ranked.size(), 10u);
    for (long k : {0L, 1L, 7L, 2000L}) {
      TopRows top(r, k);
      for (const auto& row : t.rows) top.Add(row);
      const auto got = top.Indices();
      ASSERT_EQ(got.size(), std::min<size_t>(static_cast<size_t>(k), ranked.size()));
      const auto first = FirstRanked(t.rows, r, static_cast<size_t>(k));
      ASSERT_EQ(first.size(), got.size());
      for (size_t n = 0; n < got.size(); ++n) {
        EXPECT_EQ(got[n], ranked[n]->index) << static_cast<int>(r) << " k " << k;
        EXPECT_EQ(first[n], ranked[n]) << static_cast<int>(r) << " k " << k;
      }
    }
  }
  // Ranked by hand: the fastest are the converged by t_converged_s.
  std::vector<std::pair<double, long>> fast;
  for (const auto& row : t.rows) {
    if (row.status == "completed" && row.converged) fast.emplace_back(*row.t_converged_s, row.index);
  }
  std::sort(fast.begin(), fast.end());
  const auto ranked = FastestFirst(t);
  ASSERT_EQ(ranked.size(), fast.size());
  for (size_t n = 0; n < fast.size(); ++n) EXPECT_EQ(ranked[n]->index, fast[n].second);
}

// Timing lines that are not "INDEX,SECONDS" of a variant of the study do not
// take the place of a real one; an empty shard file (its header never
// written) holds no rows.
TEST(StreamingMerge, JunkTimingsAreLeftOutAndAnEmptyShardHoldsNoRows) {
  const TempDir d("junk");
  const StudySpec spec = LoadStudyFile(fs::path(UAVFORM_SOURCE_DIR) / "studies" / "paper_gains.toml");
  test::WriteSyntheticShards(d / "clean", spec, 3);
  MergeOptions o;
  o.keep = 0;
  EXPECT_EQ(MergeStudy(d / "clean", o).timed, spec.variant_count());
  // A shard without its timings file: the merge counts the variants timed.
  test::WriteSyntheticShards(d / "short", spec, 3);
  fs::remove(d / "short" / "shards" / "1-of-3.timings.csv");
  EXPECT_EQ(MergeStudy(d / "short", o).timed, spec.variant_count() - (spec.variant_count() + 1) / 3);
  test::WriteSyntheticShards(d / "junk", spec, 3);
  // Shard 1 comes before shard 2, whose lines hold variants 2 and 5.
  const fs::path t = d / "junk" / "shards" / "1-of-3.timings.csv";
  std::string text = Slurp(t);
  text.insert(text.find('\n') + 1, "5\n2,not-a-time\n99999,0.5\n8,-1\n");
  std::ofstream(t) << text;
  // Every variant of shard 0 again in a shard 3 of 4, and shard 0 emptied.
  fs::copy_file(d / "junk" / "shards" / "0-of-3.csv", d / "junk" / "shards" / "3-of-4.csv");
  fs::copy_file(d / "junk" / "shards" / "0-of-3.json", d / "junk" / "shards" / "3-of-4.json");
  std::ofstream(d / "junk" / "shards" / "0-of-3.csv", std::ios::trunc).flush();
  fs::copy_file(d / "junk" / "shards" / "0-of-3.timings.csv", d / "junk" / "shards" / "3-of-4.timings.csv");
  MergeStudy(d / "junk", o);
  EXPECT_EQ(Slurp(d / "junk" / "timings.csv"), Slurp(d / "clean" / "timings.csv"));
  EXPECT_EQ(Slurp(d / "junk" / "results.csv"), Slurp(d / "clean" / "results.csv"));
}

// Thousands of shards: the merge raises the soft limit on open files to what
// it needs, and says what to do when the hard limit is below it.
TEST(StreamingMerge, ManyShardsRaiseTheOpenFileLimitOrSayWhy) {
  const TempDir d("many");
  const StudySpec spec = LoadStudyFile(fs::path(UAVFORM_SOURCE_DIR) / "studies" / "paper_gains.toml");
  test::WriteSyntheticShards(d, spec, 100);
  MergeOptions o;
  o.keep = 0;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Soft 40: raised to 164. Then hard 60: refused, naming the limit (the
    // first merge's results.csv is a 101st file).
    rlimit r{};
    getrlimit(RLIMIT_NOFILE, &r);
    r.rlim_cur = 40;
    setrlimit(RLIMIT_NOFILE, &r);
    int code = 0;
    try {
      MergeStudy(d, o);
    } catch (...) {
      code |= 1;
    }
    r.rlim_cur = r.rlim_max = 60;
    setrlimit(RLIMIT_NOFILE, &r);
    try {
      MergeStudy(d, o);
      code |= 2;
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      if (m.find("reads 101 files at once, but this process may open 60 files at most (ulimit -Hn): raise the limit to 165") ==
          std::string::npos) {
        code |= 4;
      }
    }
    std::_Exit(code);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: a soft limit of 40 was not raised; 2: a hard limit of 60 merged; 4: another message";
  EXPECT_EQ(Slurp(d / "results.csv"), test::ConcatenatedAndSorted(d, ".csv", ResultsHeader(VariantMaker(spec).columns())));
}

// A merged study whose shards were removed (to save the disk) merges again
// from its results.csv and timings.csv: the same bytes and the same kept
// runs. The previous merge only fills in what no shard has: a fresh run's
// shards replace it, and one of another study (its study.json's hash) is
// not read.
TEST(StreamingMerge, AMergedStudyWithoutItsShardsMergesAgain) {
  const TempDir d("noshards");
  const StudySpec spec = LoadStudyFile(fs::path(UAVFORM_SOURCE_DIR) / "studies" / "paper_gains.toml");
  ASSERT_GT(spec.keep, 1);
  test::WriteSyntheticShards(d, spec, 3, 8, true);
  // A --keep other than the study's, which only the shard descriptions record.
  MergeOptions one;
  one.keep = 1;
  const MergeReport first = MergeStudy(d, one);
  ASSERT_FALSE(first.kept.empty());
  const std::string results = Slurp(d / "results.csv"), timings = Slurp(d / "timings.csv"), summary = Slurp(d / "study.json");
  auto runs = [&d] {
    std::set<std::string> r;
    for (const auto& e : fs::directory_iterator(d / "runs")) r.insert(e.path().filename().string());
    return r;
  };
  const std::set<std::string> kept_runs = runs();
  EXPECT_EQ(kept_runs.size(), first.kept.size());
  fs::remove_all(d / "shards");
  MergeStudy(d);
  EXPECT_EQ(Slurp(d / "results.csv"), results);
  EXPECT_EQ(Slurp(d / "timings.csv"), timings);
  EXPECT_EQ(Slurp(d / "study.json"), summary);
  EXPECT_EQ(runs(), kept_runs);
  // Shards again, and a results.csv that disagrees: the shards win.
  test::WriteSyntheticShards(d, spec, 3);
  std::string edited = Slurp(d / "results.csv");
  const size_t at = edited.find(",completed,");
  ASSERT_NE(at, std::string::npos);
  edited.replace(at, 11, ",envelope_exit,");
  std::ofstream(d / "results.csv") << edited;
  MergeStudy(d);
  EXPECT_EQ(Slurp(d / "results.csv"), results);
  // A study.json of another study: its results.csv is not a source.
  std::string other = Slurp(d / "study.json");
  other.replace(other.find("\"study_hash\": \"") + 15, 4, "0000");
  std::ofstream(d / "study.json") << other;
  fs::remove_all(d / "shards");
  try {
    MergeStudy(d);
    ADD_FAILURE() << "merged the rows of a study.json of another study";
  } catch (const StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("variants have no result yet"), std::string::npos) << e.what();
  }
}

// Text fields with commas and quotes read back as written; a line break
// (a reader's message may hold one) is written as a space, so that the row
// stays one line and the file reads back.
TEST(StreamingMerge, TextFieldsReadBackWithCommasQuotesAndLineBreaks) {
  const TempDir d("text");
  VariantRow r = test::SyntheticRow(0, {1.5});
  r.status = "envelope_exit";
  r.message = "line one, \"quoted\"\nline two\r\nthree";
  ResultsTable t;
  t.varied_columns = {"game.c"};
  t.rows = {r, test::SyntheticRow(1, {2.5})};
  WriteResults(d / "r.csv", t);
  const std::string text = Slurp(d / "r.csv");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3) << text;
  EXPECT_NE(text.find(",\"line one, \"\"quoted\"\" line two  three\","), std::string::npos) << text;
  const ResultsTable back = ReadResults(d / "r.csv");
  ASSERT_EQ(back.rows.size(), 2u);
  EXPECT_EQ(back.rows[0].message, "line one, \"quoted\" line two  three");
  EXPECT_EQ(back.rows[1].message, t.rows[1].message);
}

// A long merge shows how far it is and stops on SIGINT, leaving nothing.
TEST(StreamingMerge, ALongMergeReportsProgressAndStopsWhenInterrupted) {
  const TempDir d("progress");
  const StudySpec spec = ParseStudy("name = \"tiny\"\nbase = \"paper_hexagon\"\nsamples = 10000\nseed = 1\nkeep = 0\n"
                                    "[random]\n\"simulation.t_end_s\" = { uniform = [0.02, 0.04] }\n",
                                    "tiny.toml", d.path());
  test::WriteSyntheticShards(d, spec, 2);
  MergeOptions o;
  std::vector<std::pair<long, long>> calls;
  o.progress = [&calls](long merged, long variants) { calls.emplace_back(merged, variants); };
  io::SimulateInterruptForTesting(SIGINT);
  EXPECT_THROW(MergeStudy(d, o), io::Interrupted);
  io::SimulateInterruptForTesting(0);
  EXPECT_TRUE(calls.empty()) << "stopped only after the rows, at " << calls.back().first;
  EXPECT_FALSE(fs::exists(d / "results.csv"));
  for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename().string().find(".uavform-"), std::string::npos) << e.path();
  calls.clear();
  MergeStudy(d, o);
  ASSERT_GE(calls.size(), 3u);  // every 4096 rows and at the end
  for (size_t k = 1; k < calls.size(); ++k) EXPECT_LE(calls[k - 1].first, calls[k].first);
  EXPECT_EQ(calls.back(), std::make_pair(10000L, 10000L));
}

// A field error in a shard written out of order names its line in the file.
TEST(StreamingMerge, ABadFieldInAShuffledShardNamesItsLine) {
  const TempDir d("badfield");
  const StudySpec spec = LoadStudyFile(fs::path(UAVFORM_SOURCE_DIR) / "studies" / "paper_gains.toml");
  test::WriteSyntheticShards(d, spec, 2, 5);
  const fs::path shard = d / "shards" / "1-of-2.csv";
  std::istringstream in(Slurp(shard));
  std::string text, line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (n == 4) line.replace(line.find(',', line.find(',') + 1), 0, "x");  // the second varied value gets an x
    text += line + "\n";
  }
  std::ofstream(shard) << text;
  try {
    MergeStudy(d);
    ADD_FAILURE() << "merged a bad number";
  } catch (const ResultsError& e) {
    EXPECT_NE(std::string(e.what()).find(shard.string() + ":4: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("is not a finite number"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(d / "results.csv"));
}

// More than 20 missing: the count, the first 20 and "...".
TEST(StreamingMerge, ManyMissingVariantsAreCountedAndTheFirstNamed) {
  const TempDir d("missing");
  const StudySpec spec = LoadStudyFile(fs::path(UAVFORM_SOURCE_DIR) / "studies" / "paper_gains.toml");
  test::WriteSyntheticShards(d, spec, 4);
  fs::remove(d / "shards" / "1-of-4.csv");
  const long n = spec.variant_count();
  std::string list;
  for (long i = 1, k = 0; k < 20; i += 4, ++k) list += (k ? ", " : "") + std::to_string(i);
  try {
    MergeStudy(d);
    ADD_FAILURE() << "merged without shard 1";
  } catch (const StudyError& e) {
    EXPECT_EQ(std::string(e.what()), d.path().string() + ": " + std::to_string((n + 2) / 4) + " of " + std::to_string(n) +
                                         " variants have no result yet: " + list +
                                         ", ... (run the missing shards, or `uavform study ... --resume`)");
  }
  EXPECT_FALSE(fs::exists(d / "results.csv"));
  EXPECT_FALSE(fs::exists(d / "study.json"));
}

}  // namespace
}  // namespace uavform::study
