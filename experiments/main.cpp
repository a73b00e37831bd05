// kart: the command line of the framework. See README.md for the subcommands.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>

#include "common/config.h"
#include "common/input_error.h"
#include "common/interrupt.h"
#include "experiments/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"kart: learning-based NMPC for a racing go-kart (simulation, training, racing)"};
  app.require_subcommand(1);
  kart::cli::registerTrackCommands(app);
  kart::cli::registerCompareCommands(app);
  kart::cli::registerReportCommands(app);
#ifdef KART_HAVE_SIM
  kart::cli::registerSimCommands(app);
  kart::cli::registerRaceCommands(app);
  kart::cli::registerCollectCommands(app);
  kart::cli::registerGpCommands(app);
  kart::cli::registerCampaignCommands(app);
  kart::cli::registerLearnCommands(app);
#endif
#ifdef KART_HAVE_RENDER
  kart::cli::registerRenderCommands(app);
#endif
  kart::installInterruptHandlers();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "kart: error: " << kart::cli::printable(kart::cli::commandLineErrorLine(e))
              << "\n";
    return 2;
  } catch (const kart::cli::ExitCode& e) {
    return e.code;
  } catch (const kart::InputError& e) {
    std::cerr << "kart: error: " << kart::cli::printable(kart::withYamlLine(e).what()) << "\n";
    return 2;
  } catch (const kart::Interrupted& e) {
    // Unwound: temporary outputs are gone, earlier results untouched.
    std::cerr << "kart: " << e.what() << "; nothing of this run was kept\n";
    return 128 + e.signal();
  } catch (const std::exception& e) {
    std::cerr << "kart: failed: " << kart::cli::printable(e.what()) << "\n";
    return 1;
  }
  return 0;
}
