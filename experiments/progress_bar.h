#pragma once
// A one-line progress bar on stderr, drawn only when stderr is a terminal, for the commands
// whose work takes longer than a few seconds (render, campaign).

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace kart {

/// Redraws `[#####     ] text` in place; `finish()` ends the line.
class ProgressBar {
 public:
  ProgressBar() : enabled_(isatty(STDERR_FILENO) != 0) {}

  /// Whether anything is drawn.
  bool enabled() const { return enabled_; }

  /// Draws the bar `fraction` (0..1) full, followed by `text`.
  void show(double fraction, const std::string& text) const {
    if (!enabled_) return;
    const int width = 30;
    const int filled = static_cast<int>(width * std::clamp(fraction, 0.0, 1.0));
    std::fprintf(stderr, "\r[%-*s] %s\033[K", width,
                 std::string(static_cast<std::size_t>(filled), '#').c_str(), text.c_str());
    std::fflush(stderr);
  }

  /// Ends the bar's line (after the last show).
  void finish() const {
    if (enabled_) std::fprintf(stderr, "\n");
  }

  /// Clears the line, so that other output can be printed in its place.
  void clear() const {
    if (enabled_) std::fprintf(stderr, "\r\033[K");
  }

 private:
  bool enabled_;
};

}  // namespace kart
