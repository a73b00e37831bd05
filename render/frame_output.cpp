#include "render/frame_output.h"

#include <stb_image_write.h>
#include <sys/wait.h>

#include <csignal>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "common/atomic_file.h"

namespace kart::render {

namespace {

void appendBytes(void* context, void* data, int size) {
  auto* out = static_cast<std::string*>(context);
  out->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
}

/// A path as one shell word.
std::string shellWord(const std::string& path) {
  std::string out = "'";
  for (const char c : path) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

void writePng(const std::string& path, int width, int height,
              const std::vector<std::uint8_t>& rgb) {
  std::string png;
  if (stbi_write_png_to_func(appendBytes, &png, width, height, 3, rgb.data(), width * 3) == 0) {
    throw std::runtime_error("PNG encoding failed for " + path);
  }
  writeFileAtomically(path, [&](std::ostream& out) {
    out.write(png.data(), static_cast<std::streamsize>(png.size()));
  });
}

VideoEncoder::VideoEncoder(const std::string& path, int width, int height, double fps)
    : path_(path),
      temporary_(path + ".tmp.mp4"),
      frame_bytes_(static_cast<std::size_t>(width) * height * 3) {
  if (width % 2 != 0 || height % 2 != 0) {
    throw std::invalid_argument("video: width and height must be even (H.264, yuv420p)");
  }
  std::ostringstream command;
  command << "ffmpeg -nostdin -y -loglevel error -f rawvideo -pix_fmt rgb24 -s " << width << 'x'
          << height << " -r " << fps << " -i - -c:v libx264 -preset veryfast -crf 20"
          << " -pix_fmt yuv420p -movflags +faststart -f mp4 " << shellWord(temporary_);
  std::signal(SIGPIPE, SIG_IGN);  // a dead ffmpeg is an error from fwrite, not a signal
  pipe_ = popen(command.str().c_str(), "w");
  if (pipe_ == nullptr) throw std::runtime_error("video: cannot start ffmpeg");
}

VideoEncoder::~VideoEncoder() {
  if (pipe_ == nullptr) return;
  pclose(pipe_);
  std::error_code ignored;
  std::filesystem::remove(temporary_, ignored);
}

void VideoEncoder::write(const std::vector<std::uint8_t>& rgb) {
  if (pipe_ == nullptr) throw std::logic_error("video: write after finish");
  if (rgb.size() != frame_bytes_) throw std::invalid_argument("video: frame of the wrong size");
  if (std::fwrite(rgb.data(), 1, rgb.size(), pipe_) != rgb.size()) {
    throw std::runtime_error("video: ffmpeg stopped reading (is ffmpeg installed? see above)");
  }
  ++frames_;
}

void VideoEncoder::finish() {
  if (pipe_ == nullptr) return;
  const int status = pclose(pipe_);
  pipe_ = nullptr;
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code != 0) {
    std::error_code ignored;
    std::filesystem::remove(temporary_, ignored);
    throw std::runtime_error("video: ffmpeg failed with status " + std::to_string(code) +
                             (code == 127 ? " (not installed: apt-get install ffmpeg)" : ""));
  }
  std::filesystem::rename(temporary_, path_);
}

}  // namespace kart::render
