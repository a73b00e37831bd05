// `kart render`: a race run to an MP4 (ffmpeg) or to PNG frames.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "common/config.h"
#include "common/input_error.h"
#include "common/interrupt.h"
#include "common/output_directory.h"
#include "experiments/commands.h"
#include "experiments/progress_bar.h"
#include "render/frame_output.h"
#include "render/lap_renderer.h"

namespace kart::cli {
namespace {

struct RenderOptions {
  std::string run, out, frames;
  render::RenderSettings settings;
};

void runRender(const RenderOptions& options) {
  render::validateRenderSettings(options.settings);
  if (options.out.empty() && options.frames.empty()) {
    throw InputError("--out", 0, "", "give --out FILE.mp4, --frames DIR, or both");
  }
  if (!options.out.empty()) checkOutputFile(options.out, "--out");
  std::optional<OutputDirectory> frames_dir;
  if (!options.frames.empty()) {
    frames_dir.emplace(options.frames, OutputKind::kFrames, OutputClaim{"--frames", {}});
  }
  const render::RunData run = render::loadRun(options.run);
  const auto begin = std::chrono::steady_clock::now();
  std::unique_ptr<render::VideoEncoder> video;
  if (!options.out.empty()) {
    const std::filesystem::path out(options.out);
    if (!out.parent_path().empty()) std::filesystem::create_directories(out.parent_path());
    video = std::make_unique<render::VideoEncoder>(options.out, options.settings.width,
                                                   options.settings.height, options.settings.fps);
  }
  ProgressBar progress;
  const int frames = render::renderRun(
      run, options.settings,
      [&](const std::vector<std::uint8_t>& rgb, int index) {
        throwIfInterrupted();
        if (video) video->write(rgb);
        if (frames_dir) {
          char name[32];
          std::snprintf(name, sizeof name, "frame_%05d.png", index);
          render::writePng((std::filesystem::path(frames_dir->path()) / name).string(),
                           options.settings.width, options.settings.height, rgb);
        }
      },
      [&](int done, int total) {
        if (done != total && done % 5 != 0) return;
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
        const double rate = done / std::max(elapsed, 1e-9);
        char text[96];
        std::snprintf(text, sizeof text, "%d/%d frames, %.1f fps, %.0f s left", done, total, rate,
                      (total - done) / std::max(rate, 1e-9));
        progress.show(total > 0 ? static_cast<double>(done) / total : 1.0, text);
        if (done == total) progress.finish();
      });
  if (video) video->finish();
  if (frames_dir) frames_dir->commit();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  std::cout << "render: " << frames << " frames (" << options.settings.width << 'x'
            << options.settings.height << ", " << enumName(options.settings.camera) << ") in "
            << wall << " s, " << frames / std::max(wall, 1e-9) << " fps";
  if (!options.out.empty()) std::cout << " -> " << options.out;
  if (!options.frames.empty()) std::cout << " -> " << options.frames << "/";
  std::cout << "\n";
}

}  // namespace

void registerRenderCommands(CLI::App& app) {
  auto options = std::make_shared<RenderOptions>();
  CLI::App* command =
      app.add_subcommand("render", "render a race run off-screen to an MP4 or PNG frames");
  command->add_option("--run", options->run, "race run directory (kart race --out)")->required();
  command->add_option("--out", options->out, "video file (H.264 MP4, via ffmpeg)");
  command->add_option("--frames", options->frames, "directory for PNG frames");
  addEnumOption(*command, "--camera", options->settings.camera, "chase (behind the kart) or top");
  using render::RenderSettings;
  addNumberOption(*command, "--width", options->settings.width, "frame width [pixels, even]",
                  declaredRange<RenderSettings>("width"));
  addNumberOption(*command, "--height", options->settings.height, "frame height [pixels, even]",
                  declaredRange<RenderSettings>("height"));
  addNumberOption(*command, "--fps", options->settings.fps, "frames per second",
                  declaredRange<RenderSettings>("fps"));
  addNumberOption(*command, "--samples", options->settings.samples, "multisampling (1: none)",
                  declaredRange<RenderSettings>("samples"));
  addNumberOption(*command, "--start", options->settings.start_s, "first frame's time [s]",
                  declaredRange<RenderSettings>("start_s"));
  addNumberOption(*command, "--duration", options->settings.duration_s,
                  "seconds to render (0, the default: the whole run)",
                  declaredRange<RenderSettings>("duration_s"));
  command->add_option("--font", options->settings.font, "TrueType font of the HUD");
  command->add_flag("!--no-hud", options->settings.hud, "no head-up display");
  command->callback([options]() { runRender(*options); });
}

}  // namespace kart::cli
