// The architecture, as includes: each module includes only the modules
// below it (README "Layout"). A file that reaches up or sideways fails here.
//
//   io/    <-  run/   <-  sim/  <-  study/
//   io/    <-  image/ <-  render/ (GL, reads run/), verify/ (image checking, no GL)
//   stats/ <-  study/, figures/
//   run/, image/, stats/  <-  figures/, which reads a study's results table
//                             through study/results_table.hpp and its rankings
//                             (study/rankings.hpp) alone (no simulator)
//   io/    <-  slurm/ (batch scripts, sbatch)
//   app/ may include everything.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>

namespace {

namespace fs = std::filesystem;

const std::map<std::string, std::set<std::string>> kAllowed = {
    {"io", {"io"}},
    {"stats", {"stats"}},
    {"run", {"io", "run"}},
    {"image", {"io", "image"}},
    {"verify", {"io", "image", "verify"}},
    {"sim", {"io", "run", "sim"}},
    {"study", {"io", "run", "sim", "stats", "study"}},
    {"render", {"io", "run", "image", "render"}},
    {"figures", {"io", "run", "image", "stats", "figures"}},
    {"slurm", {"io", "slurm"}},
};

// Single headers a module may include from a module it is otherwise kept from.
const std::map<std::string, std::set<std::string>> kAllowedHeaders = {
    {"figures", {"study/results_table.hpp", "study/rankings.hpp"}},
};

TEST(Layering, ModulesIncludeOnlyTheModulesBelowThem) {
  const std::regex include(R"re(^\s*#\s*include\s*"(([a-z_]+)/[^"]+)")re");
  int files = 0;
  for (const auto& [module, may] : kAllowed) {
    for (const auto& e : fs::recursive_directory_iterator(fs::path(UAVFORM_SOURCE_DIR) / module)) {
      const std::string ext = e.path().extension().string();
      if (ext != ".cpp" && ext != ".hpp") continue;
      ++files;
      std::ifstream in(e.path());
      std::string line;
      int n = 0;
      while (std::getline(in, line)) {
        ++n;
        std::smatch m;
        if (!std::regex_search(line, m, include) || !kAllowed.count(m[2]) || may.count(m[2])) continue;
        const auto headers = kAllowedHeaders.find(module);
        if (headers != kAllowedHeaders.end() && headers->second.count(m[1])) continue;
        ADD_FAILURE() << e.path().string() << ":" << n << ": " << module << "/ must not include " << m[1] << ": " << line;
      }
    }
  }
  EXPECT_GT(files, 60);
}

TEST(Layering, RunHoldsOnlyTheRunFolder) {
  // The run folder's schema, writer, reader and summary, and the text
  // helpers they share: nothing of studies, statistics or colours.
  const std::set<std::string> expected = {"line_reader", "number_text", "run_data", "run_error", "run_summary", "run_writer", "schema"};
  std::set<std::string> stems;
  for (const auto& e : fs::directory_iterator(fs::path(UAVFORM_SOURCE_DIR) / "run")) stems.insert(e.path().stem().string());
  EXPECT_EQ(stems, expected);
}

}  // namespace
