// uavform command-line interface. Only wiring: each subcommand lives in its
// own file (app/*_command.cpp); this file registers them, runs the one given
// and turns errors into one line on stderr and an exit code (app/exit_status.hpp).
// SIGINT and SIGTERM stop the command at its next check (io/interrupt.hpp):
// temporary files are removed, finished files stay, and uavform prints
// "uavform: interrupted" and exits with 128 + the signal.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <functional>
#include <vector>

#include "app/cli.hpp"
#include "app/exit_status.hpp"
#include "io/bad_input.hpp"
#include "io/interrupt.hpp"
#include "uavform_version.hpp"

using namespace uavform;

namespace {

// CLI11's parse error as one line of bad input. CLI11 checks required
// arguments before unknown ones: `figures -x` would say "TARGET is
// required". The unknown option is the mistake.
BadInput ParseErrorOf(const CLI::ParseError& e, const CLI::App& app, const std::vector<app::Command>& commands) {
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
  return BadInput(what + " (see uavform --help)");
}

int Finish(const app::ExitStatus& s) {
  if (!s.line.empty()) std::fputs(s.line.c_str(), stderr);
  return s.code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"uavform: leader-follower formation reconfiguration of fixed-wing UAVs under the multiplayer "
               "Stackelberg-Nash game of Zhu & Wu (Drones 2025, 9(6), 439), simulated with SUNDIALS CVODE or ARKODE.",
               "uavform"};  // the name in usage lines, whatever path it was run by
  app::SetCommandLine(argc, argv);
  app.set_version_flag("--version", std::string("uavform ") + kUavformVersion);
  app.require_subcommand(1);

  const std::vector<app::Command> commands = {app::AddSimulateCommand(app), app::AddRenderCommand(app),
                                              app::AddRunCommand(app), app::AddFiguresCommand(app),
                                              app::AddCompareCommand(app), app::AddSnapshotCommand(app),
                                              app::AddStudyCommand(app)};
  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
      throw ParseErrorOf(e, app, commands);
    }
    io::InstallInterruptHandlers();
    for (const app::Command& c : commands) {
      if (c.parser->parsed()) return Finish(app::ExitStatusOfCode(c.run(), io::InterruptSignal()));
    }
  } catch (...) {
    return Finish(app::ExitStatusOf(std::current_exception(), io::InterruptSignal()));
  }
  return 0;
}
