#pragma once
// The subcommands of the `kart` command line, one registration function per group. Each
// adds its subcommands to the app; a subcommand's callback throws kart::InputError on bad
// input, which main() turns into one line on stderr and exit status 2.

#include <CLI/CLI.hpp>
#include <string>

#include "common/enum_names.h"
#include "common/range.h"

namespace kart::cli {

/// Thrown by a subcommand to end `kart` with this exit status (after saying why).
struct ExitCode {
  int code = 1;
};

/// Adds the option `name` that chooses one of E's words (common/enum_names.h) into `value`;
/// any other word is refused with the list. The option's count() says whether it was given.
template <NamedEnum E>
CLI::Option* addEnumOption(CLI::App& command, const std::string& name, E& value,
                           const std::string& doc) {
  const std::string list = enumNameList<E>();
  // The word becomes its value's number, which CLI11 reads into the enum.
  CLI::Validator word(
      [list](std::string& input) -> std::string {
        const std::optional<E> parsed = parseEnum<E>(input);
        if (!parsed) return "must be " + list + ", not '" + input + "'";
        input = std::to_string(static_cast<int>(*parsed));
        return "";
      },
      "{" + list + "}");
  return command.add_option(name, value, doc)->transform(word);
}

/// `--laps` of race and collect: a race ends after laps x max_seconds_per_lap of sim time.
inline constexpr Range kLapsRange{1, 100};
/// `--seed`: a noise generator's seed.
inline constexpr Range kSeedRange{0, 2147483647};

/// Adds the numeric option `name` into `value`, refusing any number outside `range` (NaN
/// included) as "NAME: must be in RANGE, not VALUE"; `--help` shows the range.
template <typename T>
CLI::Option* addNumberOption(CLI::App& command, const std::string& name, T& value,
                             const std::string& doc, const Range& range) {
  static_assert(std::is_arithmetic_v<T>);
  CLI::Validator bounded(
      [range](const std::string& input) -> std::string {
        T number{};
        if (!CLI::detail::lexical_cast(input, number)) {
          return std::string("expected ") + (std::is_integral_v<T> ? "an integer" : "a number") +
                 ", not '" + input + "'";
        }
        return range.contains(static_cast<double>(number)) ? "" : range.refusal(number);
      },
      range.text());
  return command.add_option(name, value, doc)->check(bounded);
}

/// The one line `kart: error: ` is followed by for a command-line error of CLI11: "OPTION:
/// reason" where the option is known.
std::string commandLineErrorLine(const CLI::ParseError& error);

/// `text` with control characters (a NUL byte, a newline) written as \xNN, so that an error
/// stays one whole line.
std::string printable(const std::string& text);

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

/// `kart learn` (built only with the simulator).
void registerLearnCommands(CLI::App& app);

/// `kart train` and `kart gp predict`.
void registerGpCommands(CLI::App& app);

}  // namespace kart::cli
