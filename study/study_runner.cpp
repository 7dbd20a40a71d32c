#include "study/study_runner.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "io/read_file.hpp"
#include "io/atomic_write.hpp"
#include "io/interrupt.hpp"
#include "run/line_reader.hpp"
#include "run/number_text.hpp"
#include "run/run_data.hpp"
#include "sim/closed_loop.hpp"
#include "sim/run_output.hpp"
#include "sim/scene_file.hpp"
#include "study/index_ordered_lines.hpp"
#include "study/rankings.hpp"
#include "study/variants.hpp"

namespace uavform::study {

namespace fs = std::filesystem;

namespace {

constexpr const char* kResolvedFile = "study.resolved.json";

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string ShardName(int k, int n) { return std::to_string(k) + "-of-" + std::to_string(n); }

// A file rows are appended to as they finish: each row is one write(2) of a
// whole line, so a killed process leaves complete lines (and at worst a torn
// last one, which --resume drops).
class AppendFile {
 public:
  AppendFile(const fs::path& p, const std::string& header_if_new) : path_(p) {
    std::error_code ec;
    const bool fresh = !fs::exists(p, ec) || fs::file_size(p, ec) == 0;
    fd_ = ::open(p.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error("RunStudy(): cannot write " + p.string() + ": " + std::strerror(errno));
    if (fresh) Write(header_if_new);
  }
  ~AppendFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  void Write(std::string_view s) {
    size_t off = 0;
    while (off < s.size()) {
      const ssize_t n = ::write(fd_, s.data() + off, s.size() - off);
      if (n < 0) {
        if (errno == EINTR) continue;
        throw std::runtime_error("RunStudy(): cannot write " + path_.string() + ": " + std::strerror(errno));
      }
      off += static_cast<size_t>(n);
    }
  }
  void Sync() {
    if (::fsync(fd_) != 0) throw std::runtime_error("RunStudy(): cannot sync " + path_.string() + ": " + std::strerror(errno));
  }

 private:
  fs::path path_;
  int fd_ = -1;
};

// Cuts a torn last line (no '\n') off a file appended to by a killed run,
// reading the file backwards a block at a time from its end.
void DropTornTail(const fs::path& p) {
  if (const std::string why = io::WhyNotAFile(p); !why.empty()) throw BadInput(p.string() + ": cannot read: " + why);
  std::ifstream in(p, std::ios::binary | std::ios::ate);
  if (!in) throw BadInput(p.string() + ": cannot read: " + std::strerror(errno));
  const auto size = static_cast<std::uint64_t>(in.tellg());
  std::uint64_t end = size, keep = 0;
  std::string block(std::size_t{1} << 16, '\0');
  while (end > 0) {
    const std::uint64_t begin = end > block.size() ? end - block.size() : 0;
    in.seekg(static_cast<std::streamoff>(begin));
    in.read(block.data(), static_cast<std::streamsize>(end - begin));
    if (!in) throw std::runtime_error("RunStudy(): cannot read " + p.string() + ": " + std::strerror(errno));
    const size_t nl = std::string_view(block.data(), end - begin).rfind('\n');
    if (nl != std::string_view::npos) {
      keep = begin + nl + 1;
      break;
    }
    end = begin;
  }
  if (keep != size && ::truncate(p.c_str(), static_cast<off_t>(keep)) != 0) {
    throw std::runtime_error("RunStudy(): cannot truncate " + p.string() + ": " + std::strerror(errno));
  }
}

// Writes study.resolved.json, or checks that dir holds this study.
void ClaimFolder(const fs::path& dir, const StudySpec& spec) {
  std::error_code ec;
  // A folder that holds no study but has what a study replaces (figures/,
  // runs/, a report, results) is not taken over: those could be the user's
  // own. (shards/ and slurm/ are a study's first files: Slurm tasks start
  // in a folder `study slurm` made.)
  if (!fs::exists(dir / kResolvedFile, ec)) {
    for (const char* f : {"figures", "runs", "report.md", "report.html", "results.csv", "study.json", "timings.csv"}) {
      if (fs::exists(fs::symlink_status(dir / f, ec))) {
        throw StudyError(dir.string() + ": holds no study (no " + std::string(kResolvedFile) + ") but has " + f +
                         ", which a study would replace: give an empty or new folder with --out");
      }
    }
  }
  fs::create_directories(dir / "shards", ec);
  if (ec) throw std::runtime_error("RunStudy(): cannot create output folder " + (dir / "shards").string() + ": " + ec.message());
  const fs::path resolved = dir / kResolvedFile;
  if (fs::exists(resolved, ec)) {
    const StudySpec old = StudyFromResolvedJson(io::ReadWholeFile(resolved), resolved.string());
    if (StudyHash(old) != StudyHash(spec)) {
      throw StudyError(dir.string() + ": holds another study (" + old.name + ", hash " + StudyHash(old) + "; this one is " +
                       StudyHash(spec) + "): use another --out, or remove the folder");
    }
  }
  io::WriteFileAtomic(resolved, ResolvedStudyJson(spec), "RunStudy()");
}

std::string Reason(const SceneError& e) {
  // "FILE:LINE: KEY: reason" -> "KEY: reason": the file is the variant itself.
  const std::string m = e.what();
  if (!e.key().empty()) {
    const size_t at = m.find(e.key() + ": ");
    if (at != std::string::npos) return m.substr(at);
  }
  const size_t c = m.find(": ");
  return c == std::string::npos ? m : m.substr(c + 2);
}

}  // namespace

study::VariantRow RunVariant(long index, const std::vector<double>& varied, const std::string& scene_toml,
                           const std::string& problem, const std::function<void(double)>& progress) {
  study::VariantRow row;
  row.index = index;
  row.varied = varied;
  auto invalid = [&](const std::string& why) {
    row.status = "invalid";
    row.message = why;
    return row;
  };
  if (!problem.empty()) return invalid(problem);
  Scenario s;
  try {
    s = ParseScene(scene_toml, "variant_" + std::to_string(index) + ".toml");
  } catch (const SceneError& e) {
    return invalid(Reason(e));
  }
  // A scene that parsed is consistent: RunClosedLoop's std::invalid_argument
  // would be uavform's own error, and ends the study as one.
  const SimulationResult r = RunClosedLoop(s, nullptr, progress);
  row.status = ToString(r.status);
  row.converged = r.t_converged_s.has_value();
  row.t_converged_s = r.t_converged_s;
  row.w_final_max_m2 = r.w_final_m2 ? std::optional<double>(r.w_final_m2->maxCoeff()) : std::nullopt;
  row.min_separation_m = r.min_separation_m;
  row.min_separation_t_s = r.min_separation_t_s;
  row.input_saturation_fraction = r.input_saturation_fraction;
  row.assignment_cost_m = r.plan.used.cost_m;
  row.optimal_assignment_cost_m = r.plan.optimal.cost_m;
  row.leader = s.uavs[r.plan.used.leader].id;
  row.pi_iterations_mean = r.pi_iterations_mean;
  row.pi_iterations_max = r.pi_iterations_max;
  row.pi_unconverged_calls = r.pi_unconverged_calls;
  row.message = r.status_message;
  row.min_separation_uav_a = s.uavs[r.min_separation_pair[0]].id;
  row.min_separation_uav_b = s.uavs[r.min_separation_pair[1]].id;
  row.start_separation_m = r.start_separation_m;
  row.safety_active_fraction = r.safety_active_fraction;
  row.safety_infeasible_samples = r.safety_infeasible_samples;
  return row;
}

StudySpec LoadStudyFolder(const fs::path& dir) {
  const fs::path p = dir / kResolvedFile;
  std::error_code ec;
  if (!fs::exists(p, ec)) {  // one that is there but not a file: ReadWholeFile says so
    throw StudyError(dir.string() + ": not a study folder (no " + std::string(kResolvedFile) + "; run `uavform study` into it first)");
  }
  return StudyFromResolvedJson(io::ReadWholeFile(p), p.string());
}

namespace {

// This shard's files: with --resume, the variants already in results.csv or
// the shard (whose torn last lines go); otherwise what an earlier run of the
// shard left is removed. A previous merge (results.csv, study.json,
// timings.csv, runs/) of this study stays as it was until the next merge
// replaces it, staged: a run stopped part-way leaves it whole. The files are
// read a row at a time; what is done is one bit per variant of the study.
std::vector<bool> PrepareShard(const StudyRunOptions& o, const VariantMaker& maker, long variants, const fs::path& shard_csv,
                               const fs::path& timings_csv) {
  std::error_code ec;
  std::vector<bool> done(static_cast<size_t>(variants), false);
  if (!o.resume) {
    for (const fs::path& p : {shard_csv, timings_csv}) fs::remove(p, ec);
    return done;
  }
  for (const fs::path& p : {o.out_dir / "results.csv", shard_csv}) {
    // An empty shard is one whose header was never written (the disk was
    // full when it was created): it holds no rows.
    if (!fs::exists(p, ec) || (fs::is_regular_file(p, ec) && fs::file_size(p, ec) == 0)) continue;
    const std::vector<std::string> columns = study::ForEachResult(p, true, [&done](study::VariantRow& r) {
      if (r.index < static_cast<long>(done.size())) done[static_cast<size_t>(r.index)] = true;
    });
    if (columns != maker.columns()) {
      throw StudyError(p.string() + ": its columns are not this study's; it cannot be resumed (remove it, or use another --out)");
    }
  }
  if (fs::exists(shard_csv, ec)) DropTornTail(shard_csv);
  if (fs::exists(timings_csv, ec)) DropTornTail(timings_csv);
  return done;
}

// The shard's variants on `jobs` threads, each row appended to the shard's
// CSV as it finishes; a stop request (o.should_stop) ends the work at the
// next control sample of every thread.
class ShardWorkers {
 public:
  // The variants shard_index, shard_index + shard_count, ... below
  // `variants` that are not done.
  ShardWorkers(const StudyRunOptions& o, const VariantMaker& maker, long variants, const std::vector<bool>& done,
               AppendFile& rows, AppendFile& times, StudyRunReport& rep)
      : o_(o), maker_(maker), variants_(variants), done_(done), rows_(rows), times_(times), rep_(rep), finished_(rep.skipped) {}

  void Run(int jobs) {
    std::vector<std::thread> pool;
    for (long j = 0; j < jobs && j < rep_.in_shard - rep_.skipped; ++j) pool.emplace_back(&ShardWorkers::Work, this);
    for (auto& t : pool) t.join();
    rows_.Sync();
    times_.Sync();
    if (failure_) std::rethrow_exception(failure_);
    if (stop_.load() && o_.stop_error) std::rethrow_exception(o_.stop_error());
    rep_.simulate_s = simulate_s_;
    rep_.make_s = make_s_;
    rep_.write_s = write_s_;
  }

 private:
  struct Stopped {};

  void Work() {
    std::string line;
    for (;;) {
      if (stop_.load()) return;
      if (o_.should_stop && o_.should_stop()) {
        stop_.store(true);
        return;
      }
      const long index = o_.shard_index + next_.fetch_add(1) * o_.shard_count;
      if (index >= variants_) return;
      if (done_[static_cast<size_t>(index)]) continue;
      try {
        RunOne(index, line);
      } catch (const Stopped&) {
        stop_.store(true);
        return;
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu_);
        if (!failure_) failure_ = std::current_exception();
        stop_.store(true);
        return;
      }
    }
  }

  void RunOne(long index, std::string& line) {
    const auto tm = Clock::now();
    const Variant v = maker_.Make(index);
    const double t_make = Since(tm);
    const auto ts = Clock::now();
    const study::VariantRow row = RunVariant(v.index, v.varied, v.scene_toml, v.problem, [&](double) {
      if (o_.should_stop && o_.should_stop()) throw Stopped{};
    });
    const double t_sim = Since(ts);
    line.clear();
    study::AppendResultRow(line, row);
    char wall[run::kMaxDoubleChars];
    const std::string timing = std::to_string(v.index) + "," + std::string(wall, run::FormatDouble(wall, t_make + t_sim)) + "\n";
    const auto tw = Clock::now();
    std::lock_guard<std::mutex> lock(mu_);
    rows_.Write(line);
    times_.Write(timing);
    write_s_ += Since(tw);
    make_s_ += t_make;
    simulate_s_ += t_sim;
    ++finished_;
    ++rep_.ran;
    if (o_.progress) o_.progress(finished_, rep_.in_shard);
  }

  const StudyRunOptions& o_;
  const VariantMaker& maker_;
  const long variants_;
  const std::vector<bool>& done_;
  AppendFile &rows_, &times_;
  StudyRunReport& rep_;
  std::atomic<long> next_{0};
  std::atomic<bool> stop_{false};
  std::mutex mu_;  // guards the files, the sums, the report and failure_
  std::exception_ptr failure_;
  long finished_;
  double simulate_s_ = 0, make_s_ = 0, write_s_ = 0;
};

}  // namespace

StudyRunReport RunStudy(const StudySpec& spec, const StudyRunOptions& o) {
  const auto t0 = Clock::now();
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    throw std::invalid_argument("RunStudy(): shard " + std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count));
  }
  const VariantMaker maker(spec);
  ClaimFolder(o.out_dir, spec);
  const std::string shard = ShardName(o.shard_index, o.shard_count);
  const fs::path shard_csv = o.out_dir / "shards" / (shard + ".csv");
  const fs::path timings_csv = o.out_dir / "shards" / (shard + ".timings.csv");
  const std::vector<bool> done = PrepareShard(o, maker, spec.variant_count(), shard_csv, timings_csv);
  const long keep = o.keep.value_or(spec.keep);
  io::WriteFileAtomic(o.out_dir / "shards" / (shard + ".json"),
                      nlohmann::json{{"study_hash", StudyHash(spec)}, {"shard", o.shard_index}, {"of", o.shard_count}, {"keep", keep}}.dump(2) + "\n",
                      "RunStudy()");
  StudyRunReport rep;
  rep.shard_csv = shard_csv;
  for (long i = o.shard_index; i < spec.variant_count(); i += o.shard_count) {
    ++rep.in_shard;
    rep.skipped += done[static_cast<size_t>(i)];
  }
  AppendFile rows(shard_csv, study::ResultsHeader(maker.columns())), times(timings_csv, "index,wall_s\n");
  const int jobs = std::max(1, o.jobs > 0 ? o.jobs : static_cast<int>(std::thread::hardware_concurrency()));
  ShardWorkers(o, maker, spec.variant_count(), done, rows, times, rep).Run(jobs);
  if (o.shard_count == 1) {
    MergeOptions m;
    m.keep = keep;
    m.command_line = o.command_line;
    rep.merge = MergeStudy(o.out_dir, m);
    rep.merged = true;
  }
  rep.wall_s = Since(t0);
  return rep;
}

std::vector<long> SelectKept(const study::ResultsTable& t, long keep, const std::vector<std::string>& keep_by) {
  KeptSelection kept(keep, keep_by);
  for (const auto& r : t.rows) kept.Add(r);
  return kept.Indices();
}

namespace {

// The shard files of a study folder, whatever the sharding that made them:
// each shard description's rows and timings (in name order), and the
// largest keep they recorded.
struct ShardFiles {
  std::vector<fs::path> rows, timings;  ///< the shards', then the previous merge's (with `previous`)
  long keep = 0;
  bool described = false;  ///< a shard description was there (its keep counts)
  /// The previous merge's results.csv and timings.csv are the last of rows
  /// and timings. They only fill in variants no shard has (a fresh run
  /// replaces what they say), and are used only when that merge's
  /// study.json is of this study and its results.csv has this study's columns.
  bool previous = false;
  std::optional<std::vector<long>> previous_kept;  ///< that study.json's "kept"
};

// The shard descriptions (shards/*.json), in name order.
std::vector<fs::path> ShardDescriptions(const fs::path& dir) {
  std::error_code ec;
  std::vector<fs::path> metas;
  if (fs::is_directory(dir / "shards", ec)) {
    for (const auto& e : fs::directory_iterator(dir / "shards")) {
      const fs::path p = e.path();
      if (p.extension() == ".json" && !io::IsTemporaryName(p.filename().string())) metas.push_back(p);
    }
  }
  std::sort(metas.begin(), metas.end());
  return metas;
}

// The previous merge as the last source (ShardFiles::previous): its shards
// may have been removed to save the disk.
void AddPreviousMerge(const fs::path& dir, const StudySpec& spec, const std::vector<std::string>& columns, ShardFiles& out) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / "study.json", ec) || !fs::is_regular_file(dir / "results.csv", ec)) return;
  nlohmann::json j = nlohmann::json::parse(io::ReadWholeFile(dir / "study.json"), nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("study_hash", "") != StudyHash(spec)) return;
  run::LineReader in(dir / "results.csv");
  std::string_view header;
  if (!in.Next(header) || std::string(header) + "\n" != study::ResultsHeader(columns)) return;
  out.previous = true;
  out.rows.push_back(dir / "results.csv");
  if (fs::is_regular_file(dir / "timings.csv", ec)) out.timings.push_back(dir / "timings.csv");
  if (j.contains("kept") && j["kept"].is_array()) {
    std::vector<long> kept;
    for (const auto& k : j["kept"]) {
      if (!k.is_number_integer()) return;
      kept.push_back(k.get<long>());
    }
    out.previous_kept = kept;
  }
}

ShardFiles FindShards(const fs::path& dir, const StudySpec& spec, const std::vector<std::string>& columns) {
  const std::string hash = StudyHash(spec);
  ShardFiles out;
  std::error_code ec;
  for (const fs::path& meta : ShardDescriptions(dir)) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(io::ReadWholeFile(meta));
    } catch (const nlohmann::json::exception& e) {
      throw StudyError(meta.string() + ": not a shard description: " + e.what());
    }
    if (j.value("study_hash", "") != hash) {
      throw StudyError(meta.string() + ": the shard belongs to another study (hash " + j.value("study_hash", "?") + ", this study's is " +
                       hash + ")");
    }
    out.keep = std::max<long>(out.keep, j.value("keep", 0L));
    out.described = true;
    const fs::path csv = meta.parent_path() / (meta.stem().string() + ".csv");
    if (!fs::exists(csv, ec)) continue;
    out.rows.push_back(csv);
    const fs::path tcsv = meta.parent_path() / (meta.stem().string() + ".timings.csv");
    if (fs::exists(tcsv, ec)) out.timings.push_back(tcsv);
  }
  AddPreviousMerge(dir, spec, columns, out);
  return out;
}

// Every reader of a merge gets a share of kMergeBufferBytes (at most 1 MiB,
// at least 64 KiB each): a merge of thousands of shards stays within a few
// tens of MB.
constexpr size_t kMergeBufferBytes = size_t{64} << 20;

// A merge holds every shard open: the soft limit on open files (often 1024)
// is raised to what it needs if the hard limit allows.
void AllowOpenFiles(size_t files) {
  const rlim_t need = static_cast<rlim_t>(files) + 64;  // and the outputs, the libraries, the kept runs
  rlimit r{};
  if (getrlimit(RLIMIT_NOFILE, &r) != 0 || r.rlim_cur == RLIM_INFINITY || r.rlim_cur >= need) return;
  rlimit raised = r;
  raised.rlim_cur = r.rlim_max == RLIM_INFINITY ? need : std::min(need, r.rlim_max);
  if (setrlimit(RLIMIT_NOFILE, &raised) == 0 && raised.rlim_cur >= need) return;
  throw std::runtime_error("MergeStudy(): the merge reads " + std::to_string(files) + " files at once, but this process may open " +
                           std::to_string(r.rlim_max) + " files at most (ulimit -Hn): raise the limit to " + std::to_string(need) +
                           " or more and merge again");
}

IndexMerge OpenMerge(const std::vector<fs::path>& files, IndexOrderedLines::BadIndex bad,
                     const std::function<void(const fs::path&, const std::string&)>& check_header = {}) {
  AllowOpenFiles(files.size());
  const size_t block = std::clamp<size_t>(kMergeBufferBytes / std::max<size_t>(1, 2 * files.size()), 64 << 10, 1 << 20);
  std::vector<std::unique_ptr<IndexOrderedLines>> sources;
  for (const fs::path& f : files) {
    std::function<void(const std::string&)> check;
    if (check_header) check = [&check_header, &f](const std::string& header) { check_header(f, header); };
    sources.push_back(std::make_unique<IndexOrderedLines>(f, bad, block, check));
  }
  return IndexMerge(std::move(sources));
}

// The variants with no row, counted, and the first 20 named.
struct Missing {
  long count = 0, listed = 0;
  std::string list;
  void Add(long from, long to) {  // [from, to)
    for (long i = from; i < to && listed < 20; ++i, ++listed) list += (listed ? ", " : "") + std::to_string(i);
    count += std::max(0L, to - from);
  }
};

// What the pass over the rows found.
struct MergedRows {
  StudyAggregates aggregates;
  std::vector<long> kept;
};

// Every shard's rows in index order into results (the header first), each
// checked as a row of this study (its index in the study, its varied
// values), a variant in two shards with the same result in both, and every
// variant there; the aggregates and the kept variants taken on the way.
MergedRows MergeRows(const fs::path& dir, const StudySpec& spec, const VariantMaker& maker, const ShardFiles& shards,
                     long keep, io::StreamingFile& results, const std::function<void(long, long)>& progress) {
  // An empty shard file is one whose header was never written (the disk
  // was full when it was made): it holds no rows, as for --resume.
  IndexMerge rows = OpenMerge(shards.rows, IndexOrderedLines::BadIndex::kRefuse, [&maker](const fs::path& f, const std::string& header) {
    if (study::ParseResultsHeader(header, f) != maker.columns()) throw StudyError(f.string() + ": its columns are not this study's");
  });
  results.Append(study::ResultsHeader(maker.columns()));
  const Scenario base = ParseScene(spec.base_text, spec.base_source);
  AggregateBuilder aggregates(2 * base.airframe.semi_span_m);
  KeptSelection kept(keep, spec.keep_by);
  std::vector<std::string> fields;
  VariantRow row;
  std::string text, previous;
  long expected = 0, previous_index = -1, index = 0;
  std::string_view line;
  size_t s = 0;
  Missing missing;
  long merged = 0;
  while (rows.Next(index, line, s)) {
    if ((++merged & 4095) == 0) {
      // A long merge stops on SIGINT (the temporary files go) and shows how far it is.
      io::ThrowIfInterrupted();
      if (progress) progress(expected, spec.variant_count());
    }
    // The previous merge fills in only what no shard has: a fresh run
    // replaces it.
    if (shards.previous && s + 1 == rows.size() && index == previous_index) continue;
    run::LineReader& in = rows.source(s).reader();
    study::ParseResultRow(line, maker.columns(), in, fields, row);
    const auto at = [&in] { return in.path().string() + ":" + std::to_string(in.line_number()) + ": index: "; };
    if (row.index >= spec.variant_count()) {
      throw StudyError(at() + "variant " + std::to_string(row.index) + " is not in the study (it has " +
                       std::to_string(spec.variant_count()) + ")");
    }
    const std::vector<double> varied = maker.Varied(row.index);
    if (varied.size() != row.varied.size() ||
        !std::equal(varied.begin(), varied.end(), row.varied.begin(),
                    [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; })) {
      throw StudyError(at() + "variant " + std::to_string(row.index) + "'s varied values are not this study's (a shard of another study?)");
    }
    text.clear();
    study::AppendResultRow(text, row);
    if (row.index == previous_index) {
      if (text != previous) throw StudyError(at() + "variant " + std::to_string(row.index) + " has two different results in the shards");
      continue;
    }
    missing.Add(expected, row.index);
    expected = row.index + 1;
    results.Append(text);
    aggregates.Add(row);
    kept.Add(row);
    previous_index = row.index;
    std::swap(previous, text);
  }
  missing.Add(expected, spec.variant_count());
  if (progress) progress(expected, spec.variant_count());
  if (missing.count > 0) {
    throw StudyError(dir.string() + ": " + std::to_string(missing.count) + " of " + std::to_string(spec.variant_count()) +
                     " variants have no result yet: " + missing.list + (missing.count > 20 ? ", ..." : "") +
                     " (run the missing shards, or `uavform study ... --resume`)");
  }
  return {aggregates.Finish(), kept.Indices()};
}

// Every shard's timing lines in index order, the first of an index that
// appears twice. A line that is not "INDEX,SECONDS" of a variant of the
// study is left out. Returns the lines written.
long MergeTimings(const ShardFiles& shards, long variants, io::StreamingFile& timings) {
  timings.Append("index,wall_s\n");
  IndexMerge lines = OpenMerge(shards.timings, IndexOrderedLines::BadIndex::kSkip);
  long index = 0, previous = -1, timed = 0;
  std::string_view line;
  size_t s = 0;
  while (lines.Next(index, line, s)) {
    const auto wall_s = run::ParseDouble(line.substr(line.find(',') + 1));
    if (index >= variants || !wall_s || !std::isfinite(*wall_s) || *wall_s < 0) continue;
    if (index == previous) continue;
    previous = index;
    // Rewritten, not copied: "007" or a quoted index reads as 7.
    char number[run::kMaxDoubleChars];
    timings.Append(std::to_string(index) + "," + std::string(number, run::FormatDouble(number, *wall_s)) + "\n");
    ++timed;
  }
  return timed;
}

// Kept run folders, simulated again into the staging folder (a variant is a
// pure function of the study and its index, so they are the runs the rows
// describe). An interruption (io/interrupt.hpp) stops the run at its next
// control sample; its writer removes what it had written, the staging
// folder the rest.
void SimulateKeptRuns(const fs::path& dir, const VariantMaker& maker, const std::vector<long>& kept,
                      const io::StagingFolder& staging) {
  for (long i : kept) {
    const Variant v = maker.Make(i);
    const fs::path run_dir = staging.path() / std::to_string(i);
    // The kept run's summary names the folder it ends up in.
    const fs::path final_dir = dir / "runs" / std::to_string(i);
    const Scenario s = ParseScene(v.scene_toml, (final_dir / "scene.toml").string());
    SimulateToFolder(run_dir, s, [](double) { io::ThrowIfInterrupted(); },
                     {"uavform", "simulate", (final_dir / "scene.toml").string(), "--out", final_dir.string()});
    io::WriteFileAtomic(run_dir / "scene.toml", v.scene_toml, "MergeStudy()");
  }
  io::ThrowIfInterrupted();
}

// study.json: the resolved study, its hash, the aggregates and the kept runs.
std::string StudyJson(const StudySpec& spec, const MergeReport& rep) {
  nlohmann::json j;
  j["study"] = nlohmann::json::parse(ResolvedStudyJson(spec));
  j["study_hash"] = StudyHash(spec);
  const StudyAggregates& a = rep.aggregates;
  auto quantiles = [](const std::optional<Quantiles>& q) {
    if (!q) return nlohmann::json(nullptr);
    return nlohmann::json{{"p05", q->q[0]}, {"p25", q->q[1]}, {"p50", q->q[2]}, {"p75", q->q[3]}, {"p95", q->q[4]}, {"n", q->n}};
  };
  j["aggregates"] = {{"variants", a.variants},
                     {"ran", a.ran},
                     {"converged", a.converged},
                     {"share_converged", a.share_converged},
                     {"share_converged_wilson95", {a.share_converged_95.lo, a.share_converged_95.hi}},
                     {"t_converged_s", quantiles(a.t_converged_s)},
                     {"min_separation_m", quantiles(a.min_separation_m)},
                     {"wing_span_m", a.wing_span_m},
                     {"below_wing_span", a.below_wing_span},
                     {"started_within_wing_span", a.started_within_wing_span},
                     {"below_wing_span_from_outside", a.below_wing_span_from_outside},
                     {"statuses", a.statuses}};
  j["kept"] = rep.kept;
  return j.dump(2) + "\n";
}

// Every new file complete (synced, under a temporary name) before anything
// of the previous merge is replaced: a full disk here leaves it. From the
// removal of the old study.json until the new one is in place the folder is
// not a merged study: runs/, timings.csv, results.csv, then study.json,
// whose presence marks a merged study.
void CommitMerge(const fs::path& dir, const MergeReport& rep, io::StreamingFile& results, io::StreamingFile& timings,
                 io::StreamingFile& study, io::StagingFolder& staging) {
  for (io::StreamingFile* f : {&timings, &results, &study}) f->Finish();
  io::ThrowIfInterrupted();
  std::error_code ec;
  fs::remove(dir / "study.json", ec);
  if (ec) throw std::runtime_error("MergeStudy(): cannot remove the old " + (dir / "study.json").string() + ": " + ec.message());
  if (rep.kept.empty()) {
    fs::remove_all(dir / "runs", ec);  // no kept runs: no runs/ folder (the empty staging folder goes with `staging`)
  } else {
    staging.Replace();
  }
  for (io::StreamingFile* f : {&timings, &results, &study}) f->Commit();
}

}  // namespace

// The previous merge (study.json, results.csv, runs/) stays as it was until
// this one is complete: results.csv and timings.csv are streamed to
// temporary files, the new kept runs are made in a staging folder, and
// everything is replaced only after they all are.
MergeReport MergeStudy(const fs::path& dir, const MergeOptions& o) {
  StudySpec spec = LoadStudyFolder(dir);
  if (o.keep_by) spec.keep_by = *o.keep_by;
  const VariantMaker maker(spec);
  const ShardFiles shards = FindShards(dir, spec, maker.columns());
  io::StreamingFile results(dir / "results.csv", "MergeStudy()");
  MergedRows merged =
      MergeRows(dir, spec, maker, shards, o.keep.value_or(shards.described ? shards.keep : spec.keep), results, o.progress);
  // No shard description left (removed after a merge): the previous merge's
  // kept runs stay the kept runs, unless --keep or --keep-by chooses again.
  if (!shards.described && shards.previous_kept && !o.keep && !o.keep_by) merged.kept = *shards.previous_kept;
  io::StreamingFile timings(dir / "timings.csv", "MergeStudy()");
  MergeReport rep;
  rep.timed = MergeTimings(shards, spec.variant_count(), timings);
  rep.variants = spec.variant_count();
  rep.aggregates = std::move(merged.aggregates);
  rep.kept = std::move(merged.kept);
  io::StagingFolder staging(dir / "runs", "MergeStudy()");
  SimulateKeptRuns(dir, maker, rep.kept, staging);
  io::StreamingFile study(dir / "study.json", "MergeStudy()");
  study.Append(StudyJson(spec, rep));
  CommitMerge(dir, rep, results, timings, study, staging);
  return rep;
}

}  // namespace uavform::study
