// Fuzz harness: a run folder as render, figures and compare read it. The
// input holds up to three files separated by NUL bytes: trajectory.csv,
// then w.csv, then summary.json (a file whose part is absent or empty is
// not written, so each may be missing). They are written into a folder of
// this process and read with run::LoadRunFolder; a folder that passes is
// handed to what reads it next: the figures' data, the report's comparison
// with the paper, and the renderer's interpolation.
//
// Promised: LoadRunFolder throws RunFolderError ("FILE:LINE: column or key:
// reason", exit 2) and nothing else; what reads a folder that passed may
// throw std::runtime_error for something its contract names (the report
// without summary.json), never a JSON type error or anything else.

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "figures/figure_data.hpp"
#include "figures/report.hpp"
#include "fuzz_util.hpp"
#include "run/run_data.hpp"

namespace {

namespace fs = std::filesystem;
using namespace uavform;

// This process's folder, under the fastest temporary directory there is,
// removed at exit. The path is never destroyed: the exit handler is
// registered while it is being made, so a static path would be destroyed
// before the handler runs, which then would remove nothing.
const fs::path& Folder() {
  static const fs::path& dir = *new fs::path([] {
    std::error_code ec;
    const fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
    const fs::path d = base / ("uavform_fuzz_run_" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::atexit([] {
      std::error_code ignored;
      fs::remove_all(Folder(), ignored);
    });
    return d;
  }());
  return dir;
}

void Put(const fs::path& file, std::string_view part, bool present) {
  std::error_code ec;
  fs::remove(file, ec);
  if (!present) return;
  std::ofstream(file, std::ios::binary).write(part.data(), static_cast<std::streamsize>(part.size()));
}

// What reads a validated folder next.
void Consume(const run::RunData& run) {
  std::vector<figures::Figure> figs = figures::BuildFigures(run);
  figs = figures::OverlayFigures(figs, figs);
  figures::ReadLimits(run);
  if (run.summary) figures::CompareWithPaper(run);
  for (const run::UavTrack& t : run.uavs) {
    for (double f : {0.0, 0.37, 1.0}) run::SampleAt(t, run.t_begin_s + f * (run.t_end_s - run.t_begin_s));
  }
  run::WAt(run, 0.5 * (run.t_begin_s + run.t_end_s));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  std::string_view parts[3];
  size_t start = 0;
  for (int i = 0; i < 3 && start <= in.size(); ++i) {
    const size_t end = i < 2 ? in.find('\0', start) : std::string_view::npos;
    parts[i] = in.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  const fs::path& dir = Folder();
  Put(dir / "trajectory.csv", parts[0], true);
  Put(dir / "w.csv", parts[1], !parts[1].empty());
  Put(dir / "summary.json", parts[2], !parts[2].empty());

  run::RunData run;
  try {
    run = run::LoadRunFolder(dir);
  } catch (const run::RunFolderError&) {
    return 0;  // the promised rejection
  } catch (...) {
    uavform::fuzz::Finding("LoadRunFolder threw something other than RunFolderError: " +
                           uavform::fuzz::CurrentExceptionText());
  }
  try {
    Consume(run);
  } catch (const nlohmann::json::exception& e) {
    uavform::fuzz::Finding(std::string("a validated summary.json failed its reader: ") + e.what());
  } catch (const std::runtime_error&) {
    // e.g. the report of a folder without summary.json: named by the contract
  } catch (...) {
    uavform::fuzz::Finding("a reader of a validated run folder threw: " + uavform::fuzz::CurrentExceptionText());
  }
  return 0;
}
