// Rendering speed: frames per second of a race run at 1280x720 (chase camera, 4x MSAA,
// the HUD), and the wall time of a whole 30 s lap at 30 fps, rendered alone and rendered
// and encoded to H.264 by ffmpeg. Goal: faster than real time, i.e. > 30 fps.

#include <benchmark/benchmark.h>

#include <filesystem>

#include "experiments/race.h"
#include "render/frame_output.h"
#include "render/lap_renderer.h"
#include "tracks/track.h"

namespace {

/// One lap of indoor180 raced once per process, in a temporary directory.
const kart::render::RunData& run() {
  static const kart::render::RunData data = [] {
    const std::string dir = (std::filesystem::temp_directory_path() / "kart_render_bench").string();
    const kart::Track track =
        kart::loadTrack(std::string(KART_SOURCE_DIR) + "/tracks/indoor180.csv");
    kart::experiments::runRace(track, kart::KartParams{}, kart::experiments::RaceConfig{}, 1, dir);
    return kart::render::loadRun(dir);
  }();
  return data;
}

kart::render::RenderSettings settings(
    double duration_s, kart::render::CameraView camera = kart::render::CameraView::kChase) {
  kart::render::RenderSettings s;
  s.start_s = 5.0;
  s.duration_s = duration_s;
  s.camera = camera;
  return s;
}

/// Frames of 1280x720 rendered and read back, HUD included (counter: fps).
void renderFrames(benchmark::State& state, kart::render::CameraView camera) {
  const kart::render::RunData& r = run();
  int frames = 0;
  for (auto _ : state) {
    frames += kart::render::renderRun(
        r, settings(2.0, camera),
        [](const std::vector<std::uint8_t>& rgb, int) { benchmark::DoNotOptimize(rgb.data()); });
  }
  state.counters["fps"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
}
void BM_RenderChase1280x720(benchmark::State& state) {
  renderFrames(state, kart::render::CameraView::kChase);
}
void BM_RenderTop1280x720(benchmark::State& state) {
  renderFrames(state, kart::render::CameraView::kTop);
}
BENCHMARK(BM_RenderChase1280x720)->Unit(benchmark::kSecond)->Iterations(2)->UseRealTime();
BENCHMARK(BM_RenderTop1280x720)->Unit(benchmark::kSecond)->Iterations(2)->UseRealTime();

/// A 30 s lap at 30 fps (901 frames), rendered only, and rendered and encoded.
void BM_Render30sLap(benchmark::State& state) {
  const kart::render::RunData& r = run();
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        kart::render::renderRun(r, settings(30.0), [](const std::vector<std::uint8_t>&, int) {}));
  }
  state.counters["real_time_factor"] = benchmark::Counter(30.0, benchmark::Counter::kIsRate);
}
void BM_Render30sLapToMp4(benchmark::State& state) {
  const kart::render::RunData& r = run();
  const std::string out =
      (std::filesystem::temp_directory_path() / "kart_render_bench.mp4").string();
  for (auto _ : state) {
    kart::render::VideoEncoder video(out, 1280, 720, 30.0);
    kart::render::renderRun(r, settings(30.0),
                            [&](const std::vector<std::uint8_t>& rgb, int) { video.write(rgb); });
    video.finish();
  }
  state.counters["real_time_factor"] = benchmark::Counter(30.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Render30sLap)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_Render30sLapToMp4)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
