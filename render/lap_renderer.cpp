#include "render/lap_renderer.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "common/config.h"
#include "common/input_error.h"
#include "render/offscreen_context.h"

namespace kart::render {

void validateRenderSettings(const RenderSettings& s) {
  const std::string source = "render settings";
  checkRanges(s, source);
  if (s.width % 2 != 0) throw InputError(source, 0, "width", "must be even (the video's chroma)");
  if (s.height % 2 != 0) throw InputError(source, 0, "height", "must be even (the video's chroma)");
}

ChaseCamera::ChaseCamera(double distance_m, double height_m, double time_constant_s)
    : distance_(distance_m), height_(height_m), time_constant_(time_constant_s) {}

Camera ChaseCamera::update(const KartPose& pose, double dt) {
  if (!started_ || dt <= 0.0) {
    heading_ = pose.yaw;
    started_ = true;
  } else {
    const double a = 1.0 - std::exp(-dt / time_constant_);
    heading_ += a * (pose.yaw - heading_);  // yaw is unwrapped: no jumps at +-pi
  }
  const Eigen::Vector3d forward(std::cos(heading_), std::sin(heading_), 0.0);
  const Eigen::Vector3d kart(pose.x, pose.y, 0.0);
  Camera camera;
  camera.eye = kart - distance_ * forward + Eigen::Vector3d(0, 0, height_);
  camera.target = kart + 2.0 * forward + Eigen::Vector3d(0, 0, 0.3);
  camera.fov_y_deg = 55.0;
  return camera;
}

Camera topCamera(const Track& track, double aspect) {
  double min_x = 1e300, max_x = -1e300, min_y = 1e300, max_y = -1e300;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    const double s = track.length() * i / n;
    const CurveSample c = track.evaluate(s);
    const double w = std::max(track.widthLeft(s), track.widthRight(s));
    min_x = std::min(min_x, c.x - w), max_x = std::max(max_x, c.x + w);
    min_y = std::min(min_y, c.y - w), max_y = std::max(max_y, c.y + w);
  }
  Camera camera;
  camera.orthographic = true;
  camera.target = Eigen::Vector3d(0.5 * (min_x + max_x), 0.5 * (min_y + max_y), 0.0);
  camera.eye = camera.target + Eigen::Vector3d(0, 0, 100.0);
  camera.up = Eigen::Vector3d::UnitY();
  camera.ortho_half_height_m = 0.54 * std::max(max_y - min_y, (max_x - min_x) / aspect);
  return camera;
}

int frameCount(const RunData& run, const RenderSettings& settings) {
  const double end = settings.duration_s == 0.0
                         ? run.duration()
                         : std::min(run.duration(), settings.start_s + settings.duration_s);
  return std::max(0, static_cast<int>(std::floor((end - settings.start_s) * settings.fps)) + 1);
}

int renderRun(const RunData& run, const RenderSettings& settings,
              const std::function<void(const std::vector<std::uint8_t>&, int)>& sink,
              const std::function<void(int, int)>& progress) {
  validateRenderSettings(settings);
  const int frames = frameCount(run, settings);
  OffscreenContext context(settings.width, settings.height, settings.samples);
  SceneRenderer scene(*run.track, run.reference, run.params);
  std::optional<Hud> hud;
  if (settings.hud) hud.emplace(settings.font, settings.height);
  ChaseCamera chase;
  const double aspect = static_cast<double>(settings.width) / settings.height;
  const Camera top = topCamera(*run.track, aspect);
  std::vector<std::uint8_t> rgb;
  const double dt = 1.0 / settings.fps;
  for (int i = 0; i < frames; ++i) {
    const double t = settings.start_s + i * dt;
    const KartPose pose = kartPoseAt(run, t);
    const Camera camera =
        settings.camera == CameraView::kTop ? top : chase.update(pose, i == 0 ? 0.0 : dt);
    context.bind();
    scene.draw(camera, pose, planAt(run, t), settings.width, settings.height);
    context.readRgb(rgb);
    if (hud) {
      RgbImage image{settings.width, settings.height, &rgb};
      hud->draw(image, hudAt(run, t));
    }
    sink(rgb, i);
    if (progress) progress(i + 1, frames);
  }
  return frames;
}

}  // namespace kart::render
