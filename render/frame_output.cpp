#include "render/frame_output.h"

#include <stb_image_write.h>
#include <unistd.h>

#include <cerrno>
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
    : frame_bytes_(static_cast<std::size_t>(width) * height * 3) {
  if (width % 2 != 0 || height % 2 != 0) {
    throw std::invalid_argument("video: width and height must be even (H.264, yuv420p)");
  }
  file_ = std::make_unique<PendingFile>(path);
  std::ostringstream size, rate;
  size << width << 'x' << height;
  rate << fps;
  const std::vector<std::string> argv = {
      "ffmpeg",     "-nostdin", "-y",       "-loglevel",
      "error",      "-f",       "rawvideo", "-pix_fmt",
      "rgb24",      "-s",       size.str(), "-r",
      rate.str(),   "-i",       "-",        "-c:v",
      "libx264",    "-preset",  "veryfast", "-crf",
      "20",         "-pix_fmt", "yuv420p",  "-movflags",
      "+faststart", "-f",       "mp4",      "file:" + file_->pathForChild()};
  std::signal(SIGPIPE, SIG_IGN);  // a dead ffmpeg is an error from write, not a signal
  ffmpeg_ = std::make_unique<ChildProcess>(argv, ChildOptions{"", true, {file_->descriptor()}});
}

VideoEncoder::~VideoEncoder() = default;  // kills an unfinished ffmpeg; the file vanishes

void VideoEncoder::write(const std::vector<std::uint8_t>& rgb) {
  if (!ffmpeg_ || ffmpeg_->input() < 0) throw std::logic_error("video: write after finish");
  if (rgb.size() != frame_bytes_) throw std::invalid_argument("video: frame of the wrong size");
  std::size_t done = 0;
  while (done < rgb.size()) {
    const ssize_t n = ::write(ffmpeg_->input(), rgb.data() + done, rgb.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      throw std::runtime_error(
          "video: ffmpeg stopped reading (is ffmpeg installed? is the disk full? see above)");
    }
    done += static_cast<std::size_t>(n);
  }
  ++frames_;
}

void VideoEncoder::finish() {
  if (!ffmpeg_) return;
  ffmpeg_->closeInput();
  const ExitStatus status = ffmpeg_->waitInterruptibly();
  ffmpeg_.reset();
  if (!status.success()) {
    throw std::runtime_error("video: ffmpeg failed (" + status.describe() + ")" +
                             (status.code == 127 ? ": not installed (apt-get install ffmpeg)"
                                                 : "; nothing was written"));
  }
  const std::string self =
      "/proc/" + std::to_string(::getpid()) + "/fd/" + std::to_string(file_->descriptor());
  const int found = videoFrameCount(
      file_->pathForChild().rfind("/proc/self/", 0) == 0 ? self : file_->pathForChild());
  if (found != frames_) {
    throw std::runtime_error("video: the file holds " + std::to_string(found) + " of the " +
                             std::to_string(frames_) + " frames written (truncated: disk full?)");
  }
  file_->commit();
}

int videoFrameCount(const std::string& path) {
  std::string output;
  const ExitStatus status =
      runCommand({"ffprobe", "-v", "error", "-select_streams", "v:0", "-show_entries",
                  "stream=nb_frames", "-of", "default=noprint_wrappers=1:nokey=1", path},
                 &output);
  if (!status.success()) return -1;
  try {
    return std::stoi(output);
  } catch (const std::exception&) {
    return -1;
  }
}

}  // namespace kart::render
