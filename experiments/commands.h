#pragma once
// The subcommands of the `kart` command line, one registration function per group. Each
// adds its subcommands to the app; a subcommand's callback throws kart::InputError on bad
// input, which main() turns into one line on stderr and exit status 2.

#include <CLI/CLI.hpp>
#include <string>

namespace kart::cli {

/// Thrown by a subcommand to end `kart` with this exit status (after saying why).
struct ExitCode {
  int code = 1;
};

/// `kart track info` and `kart track raceline`.
void registerTrackCommands(CLI::App& app);

/// `kart sim` (built only with the simulator, i.e. when Bullet is found).
void registerSimCommands(CLI::App& app);

/// `kart race` (built only with the simulator).
void registerRaceCommands(CLI::App& app);

/// `kart collect` (built only with the simulator).
void registerCollectCommands(CLI::App& app);

/// `kart compare` (reads race summaries; built always).
void registerCompareCommands(CLI::App& app);

/// `kart render` (built only with the renderer, i.e. when OSMesa is found).
void registerRenderCommands(CLI::App& app);

/// The Python the figure scripts run with: Debian's (which has python3-matplotlib) before
/// whatever `python3` is first on the PATH (e.g. a pyenv's without it).
std::string figurePython();

/// `kart report` (runs experiments/report/report.py; built always).
void registerReportCommands(CLI::App& app);

/// `kart campaign` and `kart experiment` (built only with the simulator).
void registerCampaignCommands(CLI::App& app);

/// `kart train` and `kart gp predict`.
void registerGpCommands(CLI::App& app);

}  // namespace kart::cli
