#include "render_test_util.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <sstream>

#include "render/gl_api.hpp"
#include "verify/snapshot_manifest.hpp"
#include "render/text.hpp"

namespace uavform::render::test {
namespace {

// FNV-1a 64-bit of the font file: enough to notice a different font build.
std::string FontHash() { return FileFnv1a64(DefaultFontPath()); }

// What produced the pixels: GL version and renderer (Mesa, LLVM) and the font.
std::string Environment() {
  const GlApi& gl = Gl();
  auto str = [&](GLenum e) { return std::string(reinterpret_cast<const char*>(gl.GetString(e))); };
  return "gl_version: " + str(GL_VERSION) + "\ngl_renderer: " + str(GL_RENDERER) + "\nfont: " +
         DefaultFontPath().string() + "\nfont_fnv1a64: " + FontHash() + "\n";
}

void CheckEnvironment(const fs::path& golden_dir, bool update) {
  const fs::path file = golden_dir / "VERSIONS.txt";
  const std::string now = Environment();
  if (update) {
    std::ofstream(file) << now;
    return;
  }
  std::ifstream in(file);
  std::stringstream recorded;
  recorded << in.rdbuf();
  if (recorded.str() != now) {
    std::printf("NOTE: the goldens were made with\n%s\nthis machine has\n%s"
                "small differences are expected and covered by the tolerance.\n",
                recorded.str().c_str(), now.c_str());
  }
}

}  // namespace

ExecResult Exec(const std::vector<std::string>& args, const std::vector<std::string>& env_extra,
                const fs::path& scratch_dir, const fs::path& cwd) {
  std::vector<std::string> argv_s(args);
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_s(env_extra);
  for (char** e = environ; *e; ++e) env_s.emplace_back(*e);
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);
  const fs::path out = fs::absolute(scratch_dir / "exec_stdout.txt"), err = fs::absolute(scratch_dir / "exec_stderr.txt");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&fa, cwd.c_str());
  pid_t pid = 0;
  ExecResult r;
  if (posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), envp.data()) == 0) {
    int raw = 0;
    waitpid(pid, &raw, 0);
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }
  posix_spawn_file_actions_destroy(&fa);
  auto slurp = [](const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  r.out = slurp(out);
  r.err = slurp(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

void ExpectMatchesGolden(const std::string& name, const RgbImage& img) {
  const fs::path golden = fs::path(UAVFORM_SOURCE_DIR) / "tests/render/golden" / (name + ".png");
  const char* update = std::getenv("UAVFORM_UPDATE_GOLDENS");
  const bool updating = update && std::string(update) == "1";
  static bool checked = false;
  if (!checked) {
    CheckEnvironment(golden.parent_path(), updating);
    checked = true;
  }
  if (updating) {
    WritePng(golden, img, {6, PngFilter::kAdaptive});
    std::printf("updated golden %s\n", golden.c_str());
    return;
  }
  ASSERT_TRUE(fs::exists(golden)) << "no golden " << golden << "; run with UAVFORM_UPDATE_GOLDENS=1 to create it";
  const RgbImage expected = ReadPng(golden);
  const CompareResult r = CompareImages(img, expected, SnapshotTolerance());
  std::printf("snapshot %s: %s\n", name.c_str(), r.Describe().c_str());
  if (r.match) return;
  const fs::path dir = fs::path(UAVFORM_BINARY_DIR) / "snapshot_failures" / name;
  fs::create_directories(dir);
  WritePng(dir / "actual.png", img);
  WritePng(dir / "expected.png", expected);
  if (r.same_size) WritePng(dir / "diff.png", DiffImage(img, expected, SnapshotTolerance()));
  std::ofstream html(dir / "index.html");
  html << "<!doctype html><meta charset=utf-8><title>" << name << "</title><body style='font-family:sans-serif'>"
       << "<h1>snapshot " << name << "</h1><p>" << r.Describe() << "</p>"
       << "<table><tr><th>actual</th><th>expected</th><th>diff (x10, red: outside tolerance)</th></tr><tr>"
       << "<td><img src=actual.png></td><td><img src=expected.png></td><td><img src=diff.png></td></tr></table>";
  ADD_FAILURE() << "snapshot " << name << " differs from " << golden << ": " << r.Describe() << "\n  see "
                << (dir / "index.html").string() << " (actual.png, expected.png, diff.png)";
}

}  // namespace uavform::render::test
