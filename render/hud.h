#pragma once
// The head-up display, drawn in software over a rendered frame: a panel with the lap, the
// lap time, the speed, the sideslip and the solve time; bars for the three commands; a
// title. Text from a TrueType font (stb_truetype; DejaVu Sans from fonts-dejavu-core).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace kart::render {

/// The font the HUD uses unless told otherwise (Debian's fonts-dejavu-core).
inline constexpr const char* kDefaultFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// An RGB image, 3 bytes a pixel, rows top first.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t>* pixels = nullptr;

  /// Blends `rgb` at `alpha` (0..1) over the rectangle [x0, x1) x [y0, y1), clipped.
  void blend(int x0, int y0, int x1, int y1, const std::uint8_t rgb[3], double alpha);
};

/// A font baked at one pixel height (printable ASCII).
class Font {
 public:
  /// Throws InputError naming the file if it cannot be read or is not a TrueType font.
  Font(const std::string& path, double pixel_height);
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  /// Draws `text` with its baseline at `baseline_y`, starting at `x`; returns the pen's end.
  int draw(RgbImage& image, int x, int baseline_y, const std::string& text,
           const std::uint8_t rgb[3]) const;
  /// The width of `text` in pixels.
  int width(const std::string& text) const;
  double pixelHeight() const { return pixel_height_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double pixel_height_;
};

/// What the HUD shows in one frame.
struct HudState {
  std::string title;  ///< e.g. "indoor180 - gp (nn), rti"
  int lap = 1, laps = 1;
  double lap_time_s = 0.0;
  double last_lap_s = -1.0, best_lap_s = -1.0;  ///< < 0: none yet
  double speed_mps = 0.0;
  double sideslip_rad = 0.0;
  double solve_ms = 0.0;
  double acc_cmd = 0.0, steer_cmd = 0.0, tv_cmd = 0.0;                  ///< the commands
  double acc_min = -4.2, acc_max = 2.0, steer_max = 0.5, tv_max = 1.7;  ///< their ranges
};

/// Draws HudState over frames; sizes scale with the frame's height.
class Hud {
 public:
  /// Text sized for frames `frame_height` pixels high. Throws InputError if the font
  /// cannot be loaded.
  Hud(const std::string& font_path, int frame_height);
  /// Draws `state` over `image` (panels blended, text anti-aliased).
  void draw(RgbImage& image, const HudState& state) const;

 private:
  Font small_, large_;
};

}  // namespace kart::render
