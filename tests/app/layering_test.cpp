// The architecture, as includes: each module includes only the modules
// below it (README "Layout"). A file that reaches up or sideways fails here.
//
//   io/  <-  run/  <-  sim/  <-  study/
//            run/  <-  render/, figures/
//   io/  <-  image/ <-  render/ (GL), verify/ (image checking, no GL)
//   io/  <-  slurm/ (batch scripts, sbatch)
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

TEST(Layering, ModulesIncludeOnlyTheModulesBelowThem) {
  const std::map<std::string, std::set<std::string>> allowed = {
      {"io", {"io"}},
      {"run", {"io", "run"}},
      {"sim", {"io", "run", "sim"}},
      {"study", {"io", "run", "sim", "study"}},
      {"image", {"io", "image"}},
      {"verify", {"io", "image", "verify"}},
      {"render", {"io", "run", "image", "render"}},
      {"figures", {"io", "run", "figures"}},
      {"slurm", {"io", "slurm"}},
  };
  const std::regex include(R"re(^\s*#\s*include\s*"([a-z_]+)/)re");
  int files = 0;
  for (const auto& [module, may] : allowed) {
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
        if (std::regex_search(line, m, include) && allowed.count(m[1]) && !may.count(m[1])) {
          ADD_FAILURE() << e.path().string() << ":" << n << ": " << module << "/ must not include " << m[1] << "/: " << line;
        }
      }
    }
  }
  EXPECT_GT(files, 50);
}

}  // namespace
