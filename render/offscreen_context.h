#pragma once
// An off-screen OpenGL context and a multisampled framebuffer of fixed size. OSMesa (Mesa's
// software rasteriser, llvmpipe) sits behind it and this class is the only code that knows;
// EGL surfaceless can replace it when Mesa drops OSMesa (it did in 25.1). Never link libGL
// beside it: glGetString then returns NULL and nothing renders (DEPENDENCIES.md).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace kart::render {

/// One OpenGL 3.3 core context drawing into a `width` x `height` framebuffer with
/// `samples`-fold multisampling (1: none). Current on the creating thread after bind().
class OffscreenContext {
 public:
  /// Throws std::runtime_error if no context or framebuffer of that kind can be made.
  OffscreenContext(int width, int height, int samples = 4);
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  /// Makes the context current and the multisampled framebuffer the draw target.
  void bind();
  /// Resolves the multisampled frame and reads it into `rgb` (3 bytes a pixel, rows top
  /// first, as PNG and video want them).
  void readRgb(std::vector<std::uint8_t>& rgb);

  int width() const { return width_; }
  int height() const { return height_; }
  int samples() const { return samples_; }
  /// GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile)".
  std::string description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_;
  int height_;
  int samples_;
};

}  // namespace kart::render
