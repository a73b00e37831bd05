#pragma once
// Where rendered frames go: PNG files (stb_image_write) and H.264 video through an ffmpeg
// pipe. Both write to a temporary name and rename when complete, so a killed render never
// leaves half a file under the final name.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace kart::render {

/// Writes an RGB image (rows top first) as a PNG, atomically. Throws InputError if the
/// folder cannot be written.
void writePng(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb);

/// An H.264 MP4 written by ffmpeg from raw RGB frames on its standard input.
class VideoEncoder {
 public:
  /// Starts ffmpeg writing `path` (to a temporary file first). Throws std::runtime_error if
  /// ffmpeg cannot be started.
  VideoEncoder(const std::string& path, int width, int height, double fps);
  /// Abandons an unfinished video (the temporary file is removed).
  ~VideoEncoder();
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  /// Appends one frame (width * height * 3 bytes). Throws if ffmpeg has stopped.
  void write(const std::vector<std::uint8_t>& rgb);
  /// Closes the stream, waits for ffmpeg and renames the file. Throws with ffmpeg's exit
  /// status if it failed (not installed: status 127).
  void finish();
  int frames() const { return frames_; }

 private:
  std::string path_, temporary_;
  std::FILE* pipe_ = nullptr;
  std::size_t frame_bytes_;
  int frames_ = 0;
};

}  // namespace kart::render
