// Frenet projection of a kart driving the minimum-curvature line of indoor180: the
// warm-started local search (the control loop's case) against the global search.

#include <benchmark/benchmark.h>

#include <vector>

#include "tracks/min_curvature.h"
#include "tracks/track.h"

namespace kart {
namespace {

struct Drive {
  Track track = loadTrack(std::string(KART_SOURCE_DIR) + "/tracks/indoor180.csv");
  std::vector<Pose2> poses;  // one pose every 0.5 m (a kart at 10 m/s seen at 20 Hz)
  Drive() {
    const MinCurvatureResult line = computeMinCurvatureLine(track);
    for (double s = 0.0; s < track.length(); s += 0.5) {
      poses.push_back(track.toWorld({s, line.line.lateralOffset(s), 0.05}));
    }
  }
};

const Drive& drive() {
  static const Drive instance;
  return instance;
}

void BM_FrenetWarmStarted(benchmark::State& state) {
  const Drive& d = drive();
  std::size_t i = 0;
  double hint = 0.0;
  for (auto _ : state) {
    const FrenetPose frenet = d.track.toFrenet(d.poses[i], hint);
    hint = frenet.s;
    benchmark::DoNotOptimize(frenet);
    i = (i + 1) % d.poses.size();
  }
}
BENCHMARK(BM_FrenetWarmStarted);

void BM_FrenetGlobal(benchmark::State& state) {
  const Drive& d = drive();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(d.track.toFrenet(d.poses[i]));
    i = (i + 1) % d.poses.size();
  }
}
BENCHMARK(BM_FrenetGlobal);

void BM_CentreLineEvaluate(benchmark::State& state) {
  const Drive& d = drive();
  double s = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(d.track.evaluate(s));
    s += 0.37;
  }
}
BENCHMARK(BM_CentreLineEvaluate);

}  // namespace
}  // namespace kart

BENCHMARK_MAIN();
