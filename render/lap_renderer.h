#pragma once
// Renders a race run frame by frame: the scene from a chase or a top-down camera, the HUD
// over it, each frame handed to a sink (a video encoder, PNG files, a test).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/enum_names.h"
#include "common/range.h"
#include "render/hud.h"
#include "render/run_data.h"
#include "render/scene.h"

namespace kart::render {

/// Where a run is seen from.
enum class CameraView {
  kChase,  ///< behind the kart, its heading smoothed (ChaseCamera)
  kTop,    ///< the whole track from above, north up (topCamera)
};

}  // namespace kart::render

namespace kart {
template <>
struct EnumNames<render::CameraView> {
  static constexpr std::pair<render::CameraView, std::string_view> kValues[] = {
      {render::CameraView::kChase, "chase"}, {render::CameraView::kTop, "top"}};
};
}  // namespace kart

namespace kart::render {

/// How a run is rendered.
struct RenderSettings {
  int width = 1280, height = 720;  ///< [pixels]
  double fps = 30.0;               ///< frames per second of simulated time
  CameraView camera = CameraView::kChase;
  int samples = 4;  ///< multisampling (1: none)
  std::string font = kDefaultFontPath;
  bool hud = true;
  double start_s = 0.0;     ///< first frame's time [s]
  double duration_s = 0.0;  ///< seconds to render (0: to the end of the run)

  template <class Visitor>
  void visit(Visitor& v) {
    v("width", width, "frame width [pixels, even]", Range{16, 7680});
    v("height", height, "frame height [pixels, even]", Range{16, 4320});
    v("fps", fps, "frames per second of simulated time", Range::above(0, 240));
    v("camera", camera, "chase (behind the kart) or top");
    v("samples", samples, "multisampling (1: none)", Range{1, 16});
    v("font", font, "TrueType font of the HUD");
    v("hud", hud, "head-up display");
    v("start_s", start_s, "first frame's time [s]", Range{0, 1e6});
    v("duration_s", duration_s, "seconds to render (0: to the end of the run)", Range{0, 1e6});
  }
};

/// Throws InputError naming the field for settings that render nothing.
void validateRenderSettings(const RenderSettings& settings);

/// A camera that follows the kart from behind and above, its heading smoothed with a time
/// constant so that the view does not jerk with every steering correction.
class ChaseCamera {
 public:
  /// distance behind and height above the kart [m], smoothing time constant [s].
  explicit ChaseCamera(double distance_m = 5.5, double height_m = 2.4,
                       double time_constant_s = 0.35);
  /// The camera for the kart at `pose`, `dt` [s] after the last call (0: jump to it).
  Camera update(const KartPose& pose, double dt);

 private:
  double distance_, height_, time_constant_;
  double heading_ = 0.0;
  bool started_ = false;
};

/// An orthographic camera over the whole track, north up.
Camera topCamera(const Track& track, double aspect);

/// The number of frames `settings` gives for `run`.
int frameCount(const RunData& run, const RenderSettings& settings);

/// Renders every frame of `run` and calls `sink(rgb, index)` with each (3 bytes a pixel,
/// rows top first); `progress(done, total)` after each if set. Makes its own off-screen
/// context. Returns the number of frames.
int renderRun(const RunData& run, const RenderSettings& settings,
              const std::function<void(const std::vector<std::uint8_t>&, int)>& sink,
              const std::function<void(int, int)>& progress = nullptr);

}  // namespace kart::render
