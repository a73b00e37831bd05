// The project's own tracks and the racetrack-database tracks of ../shared (skipped when
// ../shared is absent): they load, their lengths are right, and the minimum-curvature line
// compares well with TUM's race lines.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>

#include "common/input_error.h"
#include "tests/test_util/numeric_assertions.h"
#include "tracks/min_curvature.h"
#include "tracks/track.h"

namespace kart {
namespace {

const std::filesystem::path kProject = KART_SOURCE_DIR;
const std::filesystem::path kDatabase =
    std::filesystem::path(KART_SHARED_DIR) / "data" / "racetrack-database";

// Figure-eight circuits whose centre line crosses itself on purpose (a bridge).
bool crossesOnPurpose(const std::string& name) { return name == "Suzuka"; }

Track loadDatabaseTrack(const std::string& name) {
  TrackLoadOptions options;
  options.allow_self_crossing = crossesOnPurpose(name);
  return loadTrack((kDatabase / "tracks" / (name + ".csv")).string(), options);
}

#define SKIP_WITHOUT_SHARED()                                              \
  if (!std::filesystem::exists(kDatabase / "tracks"))                      \
  GTEST_SKIP() << "../shared/data/racetrack-database is absent: skipping " \
               << ::testing::UnitTest::GetInstance()->current_test_info()->name()

double minWidth(const Track& track) {
  double width = INFINITY;
  for (double s = 0.0; s < track.length(); s += 0.25) {
    width = std::min(width, track.widthLeft(s) + track.widthRight(s));
  }
  return width;
}

double minRadius(const Track& track) {
  double kappa = 0.0;
  for (double s = 0.0; s < track.length(); s += 0.1) {
    kappa = std::max(kappa, std::abs(track.curvature(s)));
  }
  return 1.0 / kappa;
}

TEST(ProjectTracks, Indoor180IsTheCircuitOfThePaper) {
  const Track track = loadTrack((kProject / "tracks" / "indoor180.csv").string());
  EXPECT_EQ(track.name(), "indoor180");
  EXPECT_GE(track.length(), 175.0);
  EXPECT_LE(track.length(), 185.0);
  EXPECT_NEAR(minWidth(track), 5.0, 0.5);
  // A kart turns on a radius of ~2.6 m at full lock; the centre line keeps clear of the
  // inner edge in every U-turn.
  EXPECT_GT(minRadius(track), 0.5 * minWidth(track) + 1.0);
}

TEST(ProjectTracks, TechnicalAndFlowingTracksLoad) {
  const Track technical = loadTrack((kProject / "tracks" / "technical.csv").string());
  const Track flowing = loadTrack((kProject / "tracks" / "flowing.csv").string());
  EXPECT_GT(minRadius(flowing), 2.0 * minRadius(technical));
  EXPECT_GT(minRadius(technical), 0.5 * minWidth(technical) + 1.0);
}

TEST(RacetrackDatabase, EveryTrackLoads) {
  SKIP_WITHOUT_SHARED();
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kDatabase / "tracks")) {
    const std::string name = entry.path().stem().string();
    const Track track = loadDatabaseTrack(name);
    EXPECT_GT(track.length(), 2000.0) << name;
    EXPECT_LT(track.length(), 8000.0) << name;
    ++count;
  }
  EXPECT_EQ(count, 25);
}

TEST(RacetrackDatabase, SuzukaCrossesItselfAndIsRefusedByDefault) {
  SKIP_WITHOUT_SHARED();
  EXPECT_THROW(loadTrack((kDatabase / "tracks" / "Suzuka.csv").string()), InputError);
}

TEST(RacetrackDatabase, KnownLengths) {
  SKIP_WITHOUT_SHARED();
  EXPECT_TRUE(test::relativelyNear(loadDatabaseTrack("Spa").length(), 7004.0, 0.003));
  EXPECT_TRUE(test::relativelyNear(loadDatabaseTrack("Monza").length(), 5793.0, 0.003));
  EXPECT_TRUE(test::relativelyNear(loadDatabaseTrack("Silverstone").length(), 5891.0, 0.003));
}

// Mean distance [m] from the points of `path` to the closed curve `other`.
double meanDistance(const std::vector<Point2>& path, const ClosedCurve& other) {
  double distance = 0.0;
  double hint = other.project(path.front()).s;
  for (const Point2& p : path) {
    const CurveProjection projection = other.project(p, hint);
    distance += std::abs(projection.lateral);
    hint = projection.s;
  }
  return distance / static_cast<double>(path.size());
}

// Our minimum-curvature line against TUM's race line on the same track, on points 3 m apart
// (TUM's default step). TUM's lines come as close as 0.3-0.7 m to the edges (measured: the
// 1st percentile of their edge distance is ~0.7 m on Monza, Silverstone and Spa), so we keep
// 0.7 m. A centre line scores 1.4-2.2 times TUM's integral on these tracks, so the bounds
// below fail for an optimiser that does not work.
TEST(RacetrackDatabase, MinCurvatureLineAgreesWithTumRaceLines) {
  SKIP_WITHOUT_SHARED();
  MinCurvatureSettings settings;
  settings.step_m = 3.0;
  settings.margin_m = 0.7;
  for (const std::string name :
       {"Monza", "Silverstone", "Spa", "Hockenheim", "Budapest", "Zandvoort"}) {
    const Track track = loadDatabaseTrack(name);
    const MinCurvatureResult result = computeMinCurvatureLine(track, settings);
    const ClosedCurve tum(loadPath((kDatabase / "racelines" / (name + ".csv")).string()));
    const double distance = meanDistance(result.line.path(), tum);
    const double centre_distance = meanDistance(ReferenceLine::centreLine(track).path(), tum);
    const double ours = result.line.integratedSquaredCurvature();
    const double theirs = tum.integratedSquaredCurvature();
    const double centre = track.centreLine().integratedSquaredCurvature();
    std::cout << name << ": int kappa^2 ds centre " << centre << ", ours " << ours << ", TUM "
              << theirs << ", ours/TUM " << ours / theirs << ", mean distance " << distance
              << " m (centre line " << centre_distance << " m), " << result.iterations
              << " iterations, " << result.seconds << " s\n";
    EXPECT_TRUE(result.converged) << name;
    EXPECT_GT(ours / theirs, 0.9) << name;
    EXPECT_LT(ours / theirs, 1.15) << name;
    EXPECT_LT(distance, 0.5 * centre_distance) << name;
    EXPECT_LE(ours, centre) << name;
    for (std::size_t i = 0; i < result.line.arcLengths().size(); ++i) {
      const double n = result.line.lateralOffset(result.line.arcLengths()[i]);
      EXPECT_GE(n, result.lower[i] - 1e-9) << name;
      EXPECT_LE(n, result.upper[i] + 1e-9) << name;
    }
  }
}

}  // namespace
}  // namespace kart
