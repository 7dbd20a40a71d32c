#pragma once
// Shards of a study with made-up outcomes, written as `uavform study` would
// write them, without simulating: for merge tests and the merge benchmark.
// Each variant's outcome is a pure function of its index (every status,
// quoted messages, missing values); the varied values are the study's own
// (VariantMaker::Varied). Shards are written by index mod shards; shard 0 in
// index order (one thread), the others in a completion order of several
// threads (each block of `shuffle_block` rows reversed).

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "study/results_table.hpp"
#include "study/study_spec.hpp"
#include "study/variants.hpp"

namespace uavform::test {

inline std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// A number in [lo, hi) from the index and a salt.
inline double Draw(long index, int salt, double lo, double hi) {
  const double u = static_cast<double>(SplitMix(static_cast<std::uint64_t>(index) * 8 + static_cast<std::uint64_t>(salt)) >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

inline study::VariantRow SyntheticRow(long index, const std::vector<double>& varied) {
  study::VariantRow r;
  r.index = index;
  r.varied = varied;
  const double kind = Draw(index, 0, 0, 1);
  if (kind < 0.03) {
    r.status = "invalid";
    r.message = "uav[s2].position_m: below the ground, \"z\" < 0";
    return r;
  }
  r.status = kind < 0.06 ? "envelope_exit" : kind < 0.08 ? "integrator_failure" : "completed";
  if (r.status != "completed") r.message = "stopped at t = " + std::to_string(Draw(index, 1, 0, 60)) + " s, uav s3";
  r.converged = r.status == "completed" && Draw(index, 2, 0, 1) < 0.7;
  if (r.converged) r.t_converged_s = Draw(index, 3, 10, 60);
  if (Draw(index, 4, 0, 1) < 0.98) r.w_final_max_m2 = Draw(index, 5, 0.1, 2000);
  r.min_separation_m = Draw(index, 6, 0.5, 30);
  r.min_separation_t_s = Draw(index, 7, 0, 60);
  r.input_saturation_fraction = Draw(index, 8, 0, 1);
  r.assignment_cost_m = Draw(index, 9, 50, 500);
  r.optimal_assignment_cost_m = *r.assignment_cost_m - Draw(index, 10, 0, 20);
  r.leader = "s1";
  r.pi_iterations_mean = Draw(index, 11, 10, 40);
  r.pi_iterations_max = 40 + index % 7;
  r.pi_unconverged_calls = index % 3;
  r.min_separation_uav_a = "s2";
  r.min_separation_uav_b = "s" + std::to_string(3 + index % 4);
  r.start_separation_m = Draw(index, 12, 2, 40);
  return r;
}

// Writes study.resolved.json and `shards` shards of every variant of spec
// into dir. With torn_tail, each shard ends in half a row (a killed run).
inline void WriteSyntheticShards(const std::filesystem::path& dir, const study::StudySpec& spec, int shards,
                                 long shuffle_block = 8, bool torn_tail = false) {
  namespace fs = std::filesystem;
  fs::create_directories(dir / "shards");
  std::ofstream(dir / "study.resolved.json") << study::ResolvedStudyJson(spec);
  const study::VariantMaker maker(spec);
  const long n = spec.variant_count();
  std::string row;
  for (int k = 0; k < shards; ++k) {
    const std::string name = std::to_string(k) + "-of-" + std::to_string(shards);
    std::ofstream(dir / "shards" / (name + ".json"))
        << nlohmann::json{{"study_hash", study::StudyHash(spec)}, {"shard", k}, {"of", shards}, {"keep", spec.keep}}.dump(2) << "\n";
    std::ofstream rows(dir / "shards" / (name + ".csv"), std::ios::binary);
    std::ofstream times(dir / "shards" / (name + ".timings.csv"), std::ios::binary);
    rows << study::ResultsHeader(maker.columns());
    times << "index,wall_s\n";
    std::vector<long> order;
    for (long i = k; i < n; i += shards) order.push_back(i);
    if (k > 0) {
      for (size_t b = 0; b < order.size(); b += static_cast<size_t>(shuffle_block)) {
        std::reverse(order.begin() + static_cast<long>(b), order.begin() + static_cast<long>(std::min(order.size(), b + shuffle_block)));
      }
    }
    for (long i : order) {
      row.clear();
      study::AppendResultRow(row, SyntheticRow(i, maker.Varied(i)));
      rows << row;
      times << i << "," << Draw(i, 13, 0.01, 0.1) << "\n";
    }
    if (torn_tail && !order.empty()) {
      rows << row.substr(0, row.size() / 2);
      times << order.back() << ",0.0";
    }
  }
}

// The data lines of the shard files whose names end in suffix (".csv": the
// rows; ".timings.csv"), as text, concatenated in name order, sorted by the
// number before the first comma (stable), the first line of each index
// kept, a torn last line (no '\n') left out, after header: what the merged
// file must be, with no CSV parsing at all.
inline std::string ConcatenatedAndSorted(const std::filesystem::path& dir, const std::string& suffix, const std::string& header) {
  std::vector<std::pair<long, std::string>> lines;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir / "shards")) {
    const std::string name = e.path().filename().string();
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0 &&
        (suffix != ".csv" || name.find(".timings") == std::string::npos)) {
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  for (const std::filesystem::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      if (in.eof()) break;  // the torn last line has no '\n'
      lines.emplace_back(std::stol(line.substr(0, line.find(','))), line);
    }
  }
  std::stable_sort(lines.begin(), lines.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string out = header;
  for (size_t k = 0; k < lines.size(); ++k) {
    if (k == 0 || lines[k].first != lines[k - 1].first) out += lines[k].second + "\n";
  }
  return out;
}

}  // namespace uavform::test
