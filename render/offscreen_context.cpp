#include "render/offscreen_context.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <cstring>
#include <stdexcept>

namespace kart::render {

struct OffscreenContext::Impl {
  OSMesaContext context = nullptr;
  std::vector<std::uint8_t> osmesa_buffer;  // OSMesa's own (unused) RGBA buffer
  GLuint multisampled = 0, resolved = 0;    // framebuffers
  GLuint colour = 0, depth = 0, resolved_colour = 0;
  std::vector<std::uint8_t> bottom_up;
};

OffscreenContext::OffscreenContext(int width, int height, int samples)
    : impl_(std::make_unique<Impl>()), width_(width), height_(height), samples_(samples) {
  if (width < 1 || height < 1 || width > 8192 || height > 8192) {
    throw std::invalid_argument("offscreen context: size must be 1..8192 pixels a side");
  }
  if (samples < 1) throw std::invalid_argument("offscreen context: samples must be >= 1");
  const int attributes[] = {OSMESA_FORMAT,
                            OSMESA_RGBA,
                            OSMESA_DEPTH_BITS,
                            24,
                            OSMESA_PROFILE,
                            OSMESA_CORE_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION,
                            3,
                            OSMESA_CONTEXT_MINOR_VERSION,
                            3,
                            0};
  impl_->context = OSMesaCreateContextAttribs(attributes, nullptr);
  if (impl_->context == nullptr) {
    throw std::runtime_error("offscreen context: OSMesa gave no OpenGL 3.3 core context");
  }
  impl_->osmesa_buffer.resize(static_cast<std::size_t>(width) * height * 4);
  if (!OSMesaMakeCurrent(impl_->context, impl_->osmesa_buffer.data(), GL_UNSIGNED_BYTE, width,
                         height)) {
    OSMesaDestroyContext(impl_->context);
    throw std::runtime_error("offscreen context: OSMesaMakeCurrent failed");
  }
  GLint max_samples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples_ = std::min(samples, static_cast<int>(max_samples));

  glGenFramebuffers(1, &impl_->multisampled);
  glGenRenderbuffers(1, &impl_->colour);
  glGenRenderbuffers(1, &impl_->depth);
  glBindFramebuffer(GL_FRAMEBUFFER, impl_->multisampled);
  glBindRenderbuffer(GL_RENDERBUFFER, impl_->colour);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, impl_->colour);
  glBindRenderbuffer(GL_RENDERBUFFER, impl_->depth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, impl_->depth);
  const bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;

  glGenFramebuffers(1, &impl_->resolved);
  glGenRenderbuffers(1, &impl_->resolved_colour);
  glBindFramebuffer(GL_FRAMEBUFFER, impl_->resolved);
  glBindRenderbuffer(GL_RENDERBUFFER, impl_->resolved_colour);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                            impl_->resolved_colour);
  if (!complete || glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    OSMesaDestroyContext(impl_->context);
    throw std::runtime_error("offscreen context: the multisampled framebuffer is incomplete");
  }
  bind();
}

OffscreenContext::~OffscreenContext() {
  if (impl_->context == nullptr) return;
  OSMesaMakeCurrent(impl_->context, impl_->osmesa_buffer.data(), GL_UNSIGNED_BYTE, width_, height_);
  glDeleteFramebuffers(1, &impl_->multisampled);
  glDeleteFramebuffers(1, &impl_->resolved);
  const GLuint renderbuffers[] = {impl_->colour, impl_->depth, impl_->resolved_colour};
  glDeleteRenderbuffers(3, renderbuffers);
  OSMesaDestroyContext(impl_->context);
}

void OffscreenContext::bind() {
  if (OSMesaGetCurrentContext() != impl_->context) {
    OSMesaMakeCurrent(impl_->context, impl_->osmesa_buffer.data(), GL_UNSIGNED_BYTE, width_,
                      height_);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, impl_->multisampled);
  glViewport(0, 0, width_, height_);
}

void OffscreenContext::readRgb(std::vector<std::uint8_t>& rgb) {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, impl_->multisampled);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, impl_->resolved);
  glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, impl_->resolved);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  const std::size_t row = static_cast<std::size_t>(width_) * 3;
  impl_->bottom_up.resize(row * height_);
  glReadPixels(0, 0, width_, height_, GL_RGB, GL_UNSIGNED_BYTE, impl_->bottom_up.data());
  rgb.resize(row * height_);
  for (int y = 0; y < height_; ++y) {  // GL's rows come bottom-up
    std::memcpy(rgb.data() + row * y, impl_->bottom_up.data() + row * (height_ - 1 - y), row);
  }
  bind();
}

std::string OffscreenContext::description() const {
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(renderer ? renderer : "?") + ", " + (version ? version : "?");
}

}  // namespace kart::render
