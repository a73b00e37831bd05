#include "tracks/track.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "common/input_error.h"
#include "tests/test_util/input_error_assertions.h"
#include "tests/test_util/numeric_assertions.h"
#include "tests/tracks/track_fixtures.h"

namespace kart {
namespace {

constexpr const char* kHeader = "# x_m,y_m,w_tr_right_m,w_tr_left_m\n";
constexpr const char* kSquare = "0,0,1,1\n10,0,1,1\n10,10,1,1\n0,10,1,1\n";

std::vector<TrackPoint> parse(const std::string& text, TrackLoadOptions options = {}) {
  std::istringstream in(text);
  return parseTrackPoints(in, "tiny.csv", options);
}

// Expects the track text to be refused at `line`, with `words` in the message.
void expectRefused(const std::string& text, int line, const std::string& words,
                   const std::string& field = "") {
  test::expectInputError([&] { parse(text); }, {"tiny.csv", line, field, words});
}

TEST(TrackFile, AcceptsAWellFormedSquare) {
  EXPECT_EQ(parse(std::string(kHeader) + kSquare).size(), 4u);
}

TEST(TrackFile, RefusesWrongColumnCount) {
  expectRefused(std::string(kHeader) + "0,0,1,1\n10,0,1\n10,10,1,1\n0,10,1,1\n", 3,
                "expected 4 columns");
}

TEST(TrackFile, RefusesWrongHeader) {
  expectRefused("# x_m,y_m,w_tr_left_m,w_tr_right_m\n" + std::string(kSquare), 1,
                "expected column 'w_tr_right_m'", "w_tr_left_m");
}

TEST(TrackFile, RefusesNonNumericValue) {
  expectRefused(std::string(kHeader) + "0,0,1,1\n10,zero,1,1\n10,10,1,1\n0,10,1,1\n", 3,
                "not a number", "y_m");
}

TEST(TrackFile, RefusesNonFiniteValue) {
  expectRefused(std::string(kHeader) + "0,0,1,1\n10,0,1,1\n10,10,inf,1\n0,10,1,1\n", 4,
                "not a finite number", "w_tr_right_m");
}

TEST(TrackFile, RefusesNegativeWidth) {
  expectRefused(std::string(kHeader) + "0,0,1,1\n10,0,1,-0.5\n10,10,1,1\n0,10,1,1\n", 3,
                "must be in [0.1, 1000], not -0.5", "w_tr_left_m");
  expectRefused(std::string(kHeader) + "0,0,1,1\n10,0,1,1e4\n10,10,1,1\n0,10,1,1\n", 3,
                "must be in [0.1, 1000], not 10000", "w_tr_left_m");
  // A track 10 um across.
  expectRefused(std::string(kHeader) + "0,0,1,1\n10,0,5e-6,5e-6\n10,10,1,1\n0,10,1,1\n", 3,
                "must be in [0.1, 1000], not 5e-06", "w_tr_right_m");
}

TEST(TrackFile, RefusesCoordinatesBeyondAMillionMetres) {
  // Found by track_csv_fuzz: a point at 6.7e46 m made the curve's knots equal in floating
  // point, and the spline's std::invalid_argument ended `kart` with exit 1.
  expectRefused(std::string(kHeader) + "0,0,1,1\n10,0,1,1\n6.7e46,10,1,1\n0,10,1,1\n", 4,
                "coordinate must be within +-1e6 m", "x_m");
}

TEST(TrackFile, RefusesTooFewPoints) {
  expectRefused(std::string(kHeader) + "0,0,1,1\n10,0,1,1\n10,10,1,1\n", 0, "at least 4 points");
}

TEST(TrackFile, RefusesRepeatedPoint) {
  expectRefused(std::string(kHeader) + "0,0,1,1\n10,0,1,1\n10,0,1,1\n10,10,1,1\n0,10,1,1\n", 4,
                "repeats the one on line 3");
}

TEST(TrackFile, RefusesLastPointRepeatingTheFirst) {
  expectRefused(std::string(kHeader) + kSquare + "0,0,1,1\n", 6, "repeats the first");
}

TEST(TrackFile, RefusesSelfCrossingCentreLine) {
  // A bow-tie: the edge from line 2 crosses the edge from line 4.
  const std::string bow_tie = std::string(kHeader) + "0,0,1,1\n10,10,1,1\n10,0,1,1\n0,10,1,1\n";
  expectRefused(bow_tie, 2, "crosses itself");
  TrackLoadOptions allow;
  allow.allow_self_crossing = true;
  EXPECT_EQ(parse(bow_tie, allow).size(), 4u);
}

TEST(TrackFile, RefusesDegenerateCentreLines) {
  // Points on one line: the closing edge runs back over the others.
  expectRefused(std::string(kHeader) + "0,0,1,1\n10,0,1,1\n20,0,1,1\n30,0,1,1\n", 2,
                "turns back on itself");
  // Nearly on one line (a millimetre across): it encloses nothing.
  expectRefused(std::string(kHeader) + "0,0,1,1\n10,0,1,1\n20,0,1,1\n10,0.001,1,1\n", 0,
                "the line is straight: its points span 0.001 m across it");
  // A square 2 m around.
  expectRefused(std::string(kHeader) + "0,0,1,1\n0.5,0,1,1\n0.5,0.5,1,1\n0,0.5,1,1\n", 0,
                "the line is 2 m long; a track needs at least 10 m");
}

TEST(TrackFile, RefusesEdgesThatTouchOrOverlapCollinearCasesIncluded) {
  // A corner of the line touching another edge (a T), exactly.
  expectRefused(std::string(kHeader) + "0,0,1,1\n20,0,1,1\n20,10,1,1\n10,0,1,1\n0,10,1,1\n", 2,
                "crosses itself");
  // Two edges along one line, overlapping over 5 m.
  expectRefused(std::string(kHeader) +
                    "0,0,1,1\n20,0,1,1\n20,10,1,1\n15,10,1,1\n15,0,1,1\n5,0,1,1\n5,-10,1,1\n"
                    "0,-10,1,1\n",
                2, "crosses itself");
}

TEST(TrackFile, RefusesATrackLyingOverItself) {
  // A long thin loop: straights 3 m apart, each 2 m wide to either side.
  std::string text(kHeader);
  const auto add = [&text](double x, double y, double width) {
    text += std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(width) + "," +
            std::to_string(width) + "\n";
  };
  const auto loop = [&](double width) {
    text = kHeader;
    for (int i = 0; i < 26; ++i) add(2.0 * i, 0.0, width);
    for (int i = 1; i < 10; ++i) {
      const double a = -std::numbers::pi / 2 + std::numbers::pi * i / 10;
      add(50.0 + 1.5 * std::cos(a), 1.5 + 1.5 * std::sin(a), width);
    }
    for (int i = 0; i < 26; ++i) add(50.0 - 2.0 * i, 3.0, width);
    for (int i = 1; i < 10; ++i) {
      const double a = std::numbers::pi / 2 + std::numbers::pi * i / 10;
      add(1.5 * std::cos(a), 1.5 + 1.5 * std::sin(a), width);
    }
    std::istringstream in(text);
    return Track("loop", parseTrackPoints(in, "loop.csv"));
  };
  EXPECT_NO_THROW(checkEdgesApart(loop(0.5), "loop.csv"));  // 1 m of track, 3 m apart
  test::expectInputError([&] { checkEdgesApart(loop(2.0), "loop.csv"); },
                         {"loop.csv", 0, "", "the track overlaps itself"});
}

TEST(TrackFile, MissingFileIsAnInputError) {
  EXPECT_THROW(loadTrack("/no/such/track.csv"), InputError);
}

TEST(Track, WidthsFollowTheFile) {
  const Track track("circle", test::circlePoints(20.0, 200, 3.0, 1.5));
  for (double s = 0.0; s < track.length(); s += 1.3) {
    EXPECT_NEAR(track.widthLeft(s), 3.0, 1e-12);
    EXPECT_NEAR(track.widthRight(s), 1.5, 1e-12);
  }
}

TEST(Track, WrapAngle) {
  EXPECT_NEAR(wrapAngle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrapAngle(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrapAngle(-0.5), -0.5, 1e-15);
  EXPECT_NEAR(wrapAngle(7.0), 7.0 - 2 * std::numbers::pi, 1e-12);
}

// Round trip Frenet -> world -> Frenet on a track, by global and by warm-started search.
void expectRoundTrip(const Track& track, double lateral_fraction) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    FrenetPose frenet;
    frenet.s = unit(random) * track.length();
    const double width_left = track.widthLeft(frenet.s);
    const double width_right = track.widthRight(frenet.s);
    frenet.e_y = lateral_fraction * (-width_right + unit(random) * (width_left + width_right));
    frenet.e_psi = (unit(random) - 0.5) * 2.0;
    const Pose2 world = track.toWorld(frenet);
    for (const FrenetPose& back :
         {track.toFrenet(world), track.toFrenet(world, frenet.s + 0.4 * (unit(random) - 0.5))}) {
      const Pose2 again = track.toWorld(back);
      EXPECT_NEAR(std::hypot(again.x - world.x, again.y - world.y), 0.0, 1e-9);
      EXPECT_NEAR(track.centreLine().arcDistance(frenet.s, back.s), 0.0, 1e-9);
      EXPECT_NEAR(back.e_y, frenet.e_y, 1e-9);
      EXPECT_NEAR(wrapAngle(back.e_psi - frenet.e_psi), 0.0, 1e-9);
    }
  }
}

TEST(Track, FrenetRoundTripOnACircle) {
  expectRoundTrip(Track("circle", test::circlePoints(15.0, 360)), 1.0);
}

TEST(Track, FrenetRoundTripInTightUTurns) {
  // Radius 4 m with 2.5 m half-width: the inner edge is 1.5 m from the centre of the turn.
  expectRoundTrip(Track("stadium", test::stadiumPoints(20.0, 4.0)), 0.95);
}

TEST(Track, ProjectionIsContinuousAcrossTheSeam) {
  const Track track("stadium", test::stadiumPoints(20.0, 4.0));
  const double length = track.length();
  double hint = length - 3.0;
  double previous_s = hint - 0.01;
  for (double along = length - 3.0; along < length + 3.0; along += 0.01) {
    const Pose2 pose = track.toWorld({track.centreLine().wrap(along), 0.7, 0.1});
    const FrenetPose frenet = track.toFrenet(pose, hint);
    EXPECT_GE(frenet.s, 0.0);
    EXPECT_LT(frenet.s, length);
    EXPECT_NEAR(track.centreLine().arcDistance(previous_s, frenet.s), 0.01, 1e-8) << "at " << along;
    EXPECT_NEAR(frenet.e_y, 0.7, 1e-9);
    previous_s = hint = frenet.s;
  }
}

TEST(Track, WarmStartFollowsTheLocalBranchNearAHairpin) {
  // Two straights 8 m apart: a point between them projects onto the branch the hint is on.
  const Track track("stadium", test::stadiumPoints(30.0, 4.0));
  const Pose2 middle{15.0, -0.5, 0.0};
  const FrenetPose lower = track.toFrenet(middle, 15.0);  // bottom straight, s ~ 15
  EXPECT_NEAR(lower.s, 15.0, 1e-3);  // the spline fit of the samples is not exactly straight
  EXPECT_NEAR(lower.e_y, 3.5, 1e-6);
  const double top_s = 30.0 + 4.0 * std::numbers::pi + 15.0;
  const FrenetPose upper = track.toFrenet(middle, top_s);
  EXPECT_NEAR(upper.s, top_s, 1e-3);
  EXPECT_NEAR(upper.e_y, 4.5, 1e-6);
}

TEST(TrackFile, AWrittenTrackReadsBackAsTheSameTrack) {
  const Track original("square", parse(kHeader + std::string(kSquare)), 0.5);
  std::ostringstream out;
  writeTrack(out, original);
  std::istringstream in(out.str());
  const Track copy("square", parseTrackPoints(in, "written.csv"), 0.5);
  EXPECT_NEAR(copy.length(), original.length(), 1e-6 * original.length());
  for (double s = 0.0; s < original.length(); s += 1.7) {
    const CurveSample a = original.evaluate(s), b = copy.evaluate(s);
    EXPECT_NEAR(a.x, b.x, 1e-3) << s;
    EXPECT_NEAR(a.y, b.y, 1e-3) << s;
    EXPECT_NEAR(copy.widthLeft(s), original.widthLeft(s), 1e-9) << s;
  }
}

}  // namespace
}  // namespace kart
