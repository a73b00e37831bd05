// `kart track info` and `kart track raceline`.

#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/config.h"
#include "common/input_error.h"
#include "common/output_directory.h"
#include "experiments/commands.h"
#include "tracks/min_curvature.h"
#include "tracks/track.h"

namespace kart::cli {
namespace {

struct TrackOptions {
  std::string track;
  bool allow_self_crossing = false;
};

void addTrackOptions(CLI::App& command, TrackOptions& options) {
  command.add_option("--track", options.track, "track file (# x_m,y_m,w_tr_right_m,w_tr_left_m)")
      ->required();
  command.add_flag("--allow-self-crossing", options.allow_self_crossing,
                   "accept a centre line that crosses itself (figure-eight circuits)");
}

Track load(const TrackOptions& options) {
  TrackLoadOptions load_options;
  load_options.allow_self_crossing = options.allow_self_crossing;
  return loadTrack(options.track, load_options);
}

nlohmann::json trackStatistics(const Track& track) {
  double min_width = INFINITY, max_width = 0.0, sum_width = 0.0, max_kappa = 0.0;
  double left_turning = 0.0;
  const int samples = std::max(100, static_cast<int>(track.length() / 0.25));
  const double ds = track.length() / samples;
  for (int i = 0; i < samples; ++i) {
    const double s = i * ds;
    const double width = track.widthLeft(s) + track.widthRight(s);
    const double kappa = track.curvature(s);
    min_width = std::min(min_width, width);
    max_width = std::max(max_width, width);
    sum_width += width;
    max_kappa = std::max(max_kappa, std::abs(kappa));
    if (kappa > 0) left_turning += ds;
  }
  return {{"name", track.name()},
          {"length_m", track.length()},
          {"knots", track.centreLine().knotArcLengths().size()},
          {"width_m", {{"min", min_width}, {"mean", sum_width / samples}, {"max", max_width}}},
          {"max_abs_curvature_per_m", max_kappa},
          {"min_radius_m", max_kappa > 0 ? 1.0 / max_kappa : INFINITY},
          {"integrated_squared_curvature_per_m", track.centreLine().integratedSquaredCurvature()},
          {"left_turning_fraction", left_turning / track.length()}};
}

void printInfo(const nlohmann::json& info) {
  std::cout << std::fixed << std::setprecision(3) << "track           "
            << info["name"].get<std::string>() << "\n"
            << "length          " << info["length_m"].get<double>() << " m\n"
            << "width           " << info["width_m"]["min"].get<double>() << " .. "
            << info["width_m"]["max"].get<double>() << " m (mean "
            << info["width_m"]["mean"].get<double>() << ")\n"
            << "min radius      " << info["min_radius_m"].get<double>() << " m\n"
            << "int kappa^2 ds  " << info["integrated_squared_curvature_per_m"].get<double>()
            << " 1/m\n"
            << "left-turning    " << 100.0 * info["left_turning_fraction"].get<double>()
            << " % of the lap\n";
}

}  // namespace

void registerTrackCommands(CLI::App& app) {
  CLI::App* group = app.add_subcommand("track", "track geometry: statistics, reference line");
  group->require_subcommand(1);

  auto info_options = std::make_shared<TrackOptions>();
  auto json = std::make_shared<bool>(false);
  CLI::App* info = group->add_subcommand("info", "length, width and curvature statistics");
  addTrackOptions(*info, *info_options);
  info->add_flag("--json", *json, "print the statistics as JSON");
  info->callback([info_options, json] {
    const nlohmann::json stats = trackStatistics(load(*info_options));
    if (*json) {
      std::cout << stats.dump(2) << "\n";
    } else {
      printInfo(stats);
    }
  });

  struct RacelineOptions {
    TrackOptions track;
    std::string out;
    std::string compare;
    std::string config;
    MinCurvatureSettings flags;  // values given on the command line
  };
  auto options = std::make_shared<RacelineOptions>();
  CLI::App* raceline =
      group->add_subcommand("raceline", "minimum-curvature reference line, written as # x_m,y_m");
  addTrackOptions(*raceline, options->track);
  raceline->add_option("--out", options->out, "output CSV (# x_m,y_m)")->required();
  raceline->add_option("--config", options->config,
                       "YAML file of min-curvature settings (step_m, margin_m, max_iterations, "
                       "tolerance_m); flags given here override it");
  addNumberOption(*raceline, "--margin", options->flags.margin_m,
                  "distance kept from each edge [m]",
                  declaredRange<MinCurvatureSettings>("margin_m"))
      ->capture_default_str();
  addNumberOption(*raceline, "--step", options->flags.step_m, "spacing of the line's points [m]",
                  declaredRange<MinCurvatureSettings>("step_m"))
      ->capture_default_str();
  raceline->add_option("--compare", options->compare,
                       "another race line (# x_m,y_m) to compare with (curvature, distance)");
  raceline->callback([options, raceline] {
    checkOutputFile(options->out, "--out");
    MinCurvatureSettings settings;
    if (!options->config.empty()) loadConfigFile(options->config, settings);
    if (raceline->count("--margin") > 0) settings.margin_m = options->flags.margin_m;
    if (raceline->count("--step") > 0) settings.step_m = options->flags.step_m;
    checkRanges(settings, options->config.empty() ? "raceline options" : options->config);
    const Track track = load(options->track);
    const MinCurvatureResult result = [&] {
      try {
        return computeMinCurvatureLine(track, settings);
      } catch (const InputError& e) {
        // A step too fine for this track: name the option that set it.
        if (e.field() != "step_m" || raceline->count("--step") == 0) throw;
        throw InputError("--step", 0, "", e.reason());
      }
    }();
    writeFileAtomically(options->out, [&](std::ostream& out) {
      out << "# x_m,y_m\n" << std::setprecision(10);
      for (const Point2& p : result.line.path()) out << p.x << "," << p.y << "\n";
    });
    const double centre = track.centreLine().integratedSquaredCurvature();
    const double line = result.line.integratedSquaredCurvature();
    std::cout << std::fixed << std::setprecision(4) << "track              " << track.name() << " ("
              << track.length() << " m)\n"
              << "iterations         " << result.iterations
              << (result.converged ? " (converged)" : " (iteration cap)") << ", " << result.seconds
              << " s\n"
              << "int kappa^2 ds     centre line " << centre << ", min-curvature line " << line
              << " (ratio " << line / centre << ")\n";
    if (!options->compare.empty()) {
      const ClosedCurve other(loadPath(options->compare));
      double distance = 0.0;
      double hint = other.project(result.line.path().front()).s;
      for (const Point2& p : result.line.path()) {
        const CurveProjection projection = other.project(p, hint);
        distance += std::abs(projection.lateral);
        hint = projection.s;
      }
      const double other_kappa = other.integratedSquaredCurvature();
      std::cout << "compared with      " << options->compare << ": int kappa^2 ds " << other_kappa
                << " (ours / theirs " << line / other_kappa << "), mean lateral distance "
                << distance / static_cast<double>(result.line.path().size()) << " m\n";
    }
    std::cout << "wrote              " << options->out << "\n";
  });
}

}  // namespace kart::cli
