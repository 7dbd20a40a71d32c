// uavform command-line interface. Only wiring: each subcommand lives in its
// own file (app/*_command.cpp); this file registers them, runs the one given
// and turns errors into one line on stderr and an exit code (app/cli.hpp).
// SIGINT and SIGTERM stop the command at its next check (io/interrupt.hpp):
// temporary files are removed, finished files stay, and uavform prints
// "uavform: interrupted" and exits with 128 + the signal.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <functional>
#include <vector>

#include "app/cli.hpp"
#include "io/interrupt.hpp"
#include "run/run_data.hpp"
#include "study/study_spec.hpp"
#include "sim/scene_file.hpp"
#include "uavform_version.hpp"

using namespace uavform;

namespace {

int ExitInterrupted(int signal) {
  std::fprintf(stderr, "uavform: interrupted\n");
  return 128 + signal;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"uavform: leader-follower formation reconfiguration of fixed-wing UAVs under the multiplayer "
               "Stackelberg-Nash game of Zhu & Wu (Drones 2025, 9(6), 439), simulated with SUNDIALS CVODE."};
  app::SetCommandLine(argc, argv);
  app.set_version_flag("--version", std::string("uavform ") + kUavformVersion);
  app.require_subcommand(1);

  const std::vector<app::Command> commands = {app::AddSimulateCommand(app), app::AddRenderCommand(app),
                                              app::AddRunCommand(app), app::AddFiguresCommand(app),
                                              app::AddCompareCommand(app), app::AddSnapshotCommand(app),
                                              app::AddStudyCommand(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // CLI11 checks required arguments before unknown ones: `figures -x`
    // would say "TARGET is required". The unknown option is the mistake.
    std::string what = e.what();
    if (dynamic_cast<const CLI::RequiredError*>(&e)) {
      std::vector<std::string> unknown;
      const std::function<void(const CLI::App*)> collect = [&](const CLI::App* a) {
        for (const std::string& r : a->remaining()) {
          if (r.size() > 1 && r[0] == '-') unknown.push_back(r);
        }
        for (const CLI::App* sub : a->get_subcommands()) collect(sub);
      };
      collect(&app);
      if (!unknown.empty()) {
        what = "The following argument was not expected: " + unknown.front();
      } else if (!app.remaining().empty() && app.get_subcommands().empty()) {
        // `uavform bogus`: CLI11 says only that a subcommand is required.
        std::string names;
        for (const app::Command& c : commands) names += (names.empty() ? "" : ", ") + c.parser->get_name();
        what = "unknown command \"" + app.remaining().front() + "\" (the commands are " + names + ")";
      }
    }
    // One line, like every other bad input.
    std::fprintf(stderr, "uavform: error: %s (see uavform --help)\n", what.c_str());
    return app::kExitBadInput;
  }

  try {
    io::InstallInterruptHandlers();
    for (const app::Command& c : commands) {
      if (!c.parser->parsed()) continue;
      const int code = c.run();
      // A signal that came after the last check still stops a script.
      if (const int sig = io::InterruptSignal()) return ExitInterrupted(sig);
      return code;
    }
  } catch (const io::Interrupted& e) {
    return ExitInterrupted(e.signal());
  } catch (const SceneError& e) {
    std::fprintf(stderr, "uavform: error: %s\n", e.what());
    return app::kExitBadInput;
  } catch (const study::StudyError& e) {
    std::fprintf(stderr, "uavform: error: %s\n", e.what());
    return app::kExitBadInput;
  } catch (const run::RunFolderError& e) {
    std::fprintf(stderr, "uavform: error: %s\n", e.what());
    return app::kExitBadInput;
  } catch (const app::BadInput& e) {
    std::fprintf(stderr, "uavform: error: %s\n", e.what());
    return app::kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "uavform: error: %s\n", e.what());
    return app::kExitBadInput;
  } catch (const std::exception& e) {
    // A failure caused by the signal (ffmpeg stopped by the terminal's
    // SIGINT, say) is the interruption, not an error of its own.
    if (const int sig = io::InterruptSignal()) return ExitInterrupted(sig);
    std::fprintf(stderr, "uavform: error: %s\n", e.what());
    return app::kExitRunFailure;
  }
  return 0;
}
