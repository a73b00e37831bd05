#include "render/hud.h"

#include <stb_truetype.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "common/input_error.h"

namespace kart::render {

void RgbImage::blend(int x0, int y0, int x1, int y1, const std::uint8_t rgb[3], double alpha) {
  x0 = std::max(0, x0), y0 = std::max(0, y0), x1 = std::min(width, x1), y1 = std::min(height, y1);
  const auto a = static_cast<int>(std::lround(std::clamp(alpha, 0.0, 1.0) * 256.0));
  for (int y = y0; y < y1; ++y) {
    std::uint8_t* p = pixels->data() + (static_cast<std::size_t>(y) * width + x0) * 3;
    for (int x = x0; x < x1; ++x, p += 3) {
      for (int c = 0; c < 3; ++c) {
        p[c] = static_cast<std::uint8_t>((p[c] * (256 - a) + rgb[c] * a) >> 8);
      }
    }
  }
}

struct Font::Impl {
  static constexpr int kFirst = 32, kCount = 95, kAtlas = 1024;
  std::vector<unsigned char> atlas =
      std::vector<unsigned char>(static_cast<std::size_t>(kAtlas) * kAtlas);
  stbtt_bakedchar glyphs[kCount];
};

Font::Font(const std::string& path, double pixel_height)
    : impl_(std::make_unique<Impl>()), pixel_height_(pixel_height) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path, 0, "",
                     "cannot open the HUD font (install fonts-dejavu-core or pass --font)");
  }
  const std::vector<unsigned char> file((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  if (file.size() < 12 || stbtt_GetNumberOfFonts(file.data()) < 1 ||
      stbtt_BakeFontBitmap(file.data(), 0, static_cast<float>(pixel_height), impl_->atlas.data(),
                           Impl::kAtlas, Impl::kAtlas, Impl::kFirst, Impl::kCount,
                           impl_->glyphs) <= 0) {
    throw InputError(path, 0, "", "not a TrueType font, or too large a size for the glyph atlas");
  }
}

Font::~Font() = default;

int Font::draw(RgbImage& image, int x, int baseline_y, const std::string& text,
               const std::uint8_t rgb[3]) const {
  float pen_x = static_cast<float>(x), pen_y = static_cast<float>(baseline_y);
  for (const char ch : text) {
    const int code = static_cast<unsigned char>(ch);
    if (code < Impl::kFirst || code >= Impl::kFirst + Impl::kCount) continue;
    const stbtt_bakedchar& g = impl_->glyphs[code - Impl::kFirst];
    const int x0 = static_cast<int>(std::lround(pen_x + g.xoff));
    const int y0 = static_cast<int>(std::lround(pen_y + g.yoff));
    for (int v = g.y0; v < g.y1; ++v) {
      const int y = y0 + v - g.y0;
      if (y < 0 || y >= image.height) continue;
      for (int u = g.x0; u < g.x1; ++u) {
        const int px = x0 + u - g.x0;
        if (px < 0 || px >= image.width) continue;
        const int coverage = impl_->atlas[static_cast<std::size_t>(v) * Impl::kAtlas + u];
        if (coverage == 0) continue;
        std::uint8_t* p =
            image.pixels->data() + (static_cast<std::size_t>(y) * image.width + px) * 3;
        for (int c = 0; c < 3; ++c) {
          p[c] = static_cast<std::uint8_t>((p[c] * (255 - coverage) + rgb[c] * coverage) / 255);
        }
      }
    }
    pen_x += g.xadvance;
  }
  return static_cast<int>(std::lround(pen_x));
}

int Font::width(const std::string& text) const {
  float w = 0.0f;
  for (const char ch : text) {
    const int code = static_cast<unsigned char>(ch);
    if (code >= Impl::kFirst && code < Impl::kFirst + Impl::kCount) {
      w += impl_->glyphs[code - Impl::kFirst].xadvance;
    }
  }
  return static_cast<int>(std::lround(w));
}

namespace {

std::string format(const char* pattern, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, value);
  return buffer;
}

std::string lapTime(double seconds) { return seconds < 0.0 ? "-" : format("%.2f s", seconds); }

}  // namespace

Hud::Hud(const std::string& font_path, int frame_height)
    : small_(font_path, std::max(10.0, frame_height / 34.0)),
      large_(font_path, std::max(16.0, frame_height / 16.0)) {}

void Hud::draw(RgbImage& image, const HudState& s) const {
  static constexpr std::uint8_t kPanel[3] = {10, 12, 16}, kWhite[3] = {245, 245, 245},
                                kGrey[3] = {170, 175, 185}, kGreen[3] = {60, 200, 90},
                                kRed[3] = {230, 70, 60}, kBlue[3] = {80, 160, 255};
  const double line = small_.pixelHeight() * 1.35;
  const int pad = static_cast<int>(small_.pixelHeight() * 0.6);
  // The panel, top left.
  const int panel_w = static_cast<int>(small_.pixelHeight() * 13);
  const int panel_h = static_cast<int>(line * 4.2 + large_.pixelHeight() * 1.2 + 2 * pad);
  image.blend(pad, pad, pad + panel_w, pad + panel_h, kPanel, 0.55);
  int x = 2 * pad;
  double y = pad + pad + small_.pixelHeight();
  char lap[64];
  std::snprintf(lap, sizeof lap, "LAP %d/%d", s.lap, s.laps);
  small_.draw(image, x, static_cast<int>(y), lap, kGrey);
  small_.draw(image, x + small_.width("LAP 00/00   "), static_cast<int>(y), lapTime(s.lap_time_s),
              kWhite);
  y += line;
  small_.draw(image, x, static_cast<int>(y),
              "last " + lapTime(s.last_lap_s) + "   best " + lapTime(s.best_lap_s), kGrey);
  y += large_.pixelHeight() * 1.15;
  const int end =
      large_.draw(image, x, static_cast<int>(y), format("%.1f", s.speed_mps * 3.6), kWhite);
  small_.draw(image, end + pad / 2, static_cast<int>(y), "km/h", kGrey);
  y += line;
  small_.draw(image, x, static_cast<int>(y),
              "sideslip " + format("%+.1f deg", s.sideslip_rad * 180.0 / M_PI), kWhite);
  y += line;
  small_.draw(image, x, static_cast<int>(y), "solve " + format("%.1f ms", s.solve_ms), kWhite);

  // The commands, bottom left: a bar each, centred on zero.
  const int bar_w = static_cast<int>(small_.pixelHeight() * 9);
  const int bar_h = std::max(4, static_cast<int>(small_.pixelHeight() * 0.55));
  const int label_w = small_.width("steer  ");
  const int rows = 3;
  const int box_h = static_cast<int>(rows * line + 2 * pad);
  const int box_y = image.height - pad - box_h;
  image.blend(pad, box_y, pad + label_w + bar_w + 3 * pad, box_y + box_h, kPanel, 0.55);
  const struct {
    const char* label;
    double value, low, high;
  } bars[rows] = {{"acc", s.acc_cmd, s.acc_min, s.acc_max},
                  {"steer", s.steer_cmd, -s.steer_max, s.steer_max},
                  {"tv", s.tv_cmd, -s.tv_max, s.tv_max}};
  for (int r = 0; r < rows; ++r) {
    const int base = static_cast<int>(box_y + pad + (r + 0.8) * line);
    small_.draw(image, 2 * pad, base, bars[r].label, kGrey);
    const int x0 = 2 * pad + label_w, top = base - bar_h - 1;
    image.blend(x0, top, x0 + bar_w, top + bar_h, kGrey, 0.35);
    const double span = std::max(bars[r].high, -bars[r].low);
    const int zero = x0 + bar_w / 2;
    const int tip =
        zero +
        static_cast<int>(std::lround(std::clamp(bars[r].value / span, -1.0, 1.0) * (0.5 * bar_w)));
    const std::uint8_t* colour = r == 0 ? (bars[r].value >= 0 ? kGreen : kRed) : kBlue;
    image.blend(std::min(zero, tip), top, std::max(zero, tip) + 1, top + bar_h, colour, 0.95);
    image.blend(zero, top - 2, zero + 1, top + bar_h + 2, kWhite, 0.9);
  }

  // The title, top right.
  if (!s.title.empty()) {
    const int w = small_.width(s.title);
    image.blend(image.width - w - 3 * pad, pad, image.width - pad,
                pad + static_cast<int>(line + pad), kPanel, 0.55);
    small_.draw(image, image.width - w - 2 * pad,
                static_cast<int>(1.5 * pad + small_.pixelHeight()), s.title, kWhite);
  }
}

}  // namespace kart::render
