#pragma once
// Where rendered frames go: PNG files (stb_image_write) and H.264 video through an ffmpeg
// pipe. Both write to a pending file (common/atomic_file.h) that takes the final name only
// when complete and checked, so a killed or failed render never leaves half a file.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/child_process.h"

namespace kart::render {

/// Writes an RGB image (rows top first) as a PNG, atomically. Throws InputError if the
/// folder cannot be written.
void writePng(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb);

/// An H.264 MP4 written by ffmpeg from raw RGB frames on its standard input.
class VideoEncoder {
 public:
  /// Starts ffmpeg writing a pending file that becomes `path` on finish(). Throws InputError
  /// if `path`'s folder cannot be written, std::runtime_error if ffmpeg cannot be started.
  VideoEncoder(const std::string& path, int width, int height, double fps);
  /// Abandons an unfinished video: ffmpeg is killed, nothing is left.
  ~VideoEncoder();
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  /// Appends one frame (width * height * 3 bytes). Throws std::runtime_error if ffmpeg has
  /// stopped (a full disk, a bad option: its message is above).
  void write(const std::vector<std::uint8_t>& rgb);
  /// Ends the stream, waits for ffmpeg, checks its exit status and that the file holds every
  /// frame written (ffprobe), and gives the file its name. Throws std::runtime_error if
  /// ffmpeg failed (not installed: status 127) or the file is short; nothing is left then.
  void finish();
  int frames() const { return frames_; }

 private:
  std::unique_ptr<PendingFile> file_;
  std::unique_ptr<ChildProcess> ffmpeg_;
  std::size_t frame_bytes_;
  int frames_ = 0;
};

/// The number of video frames in the MP4 `path` as its container states it (ffprobe), or -1
/// if ffprobe cannot read one.
int videoFrameCount(const std::string& path);

}  // namespace kart::render
