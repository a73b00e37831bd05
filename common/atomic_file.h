#pragma once
// Writing results so that nothing is lost: the content goes to a temporary file beside the
// target, which is renamed over the target only once it is complete. A killed process leaves
// either the old file or the new one, never half of one.

#include <functional>
#include <ostream>
#include <string>

namespace kart {

/// Writes `path` atomically: `write` fills a stream on a temporary file in the same folder,
/// which is flushed, closed and renamed to `path`. Throws InputError if the folder cannot
/// be written (the temporary file is removed).
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// Copies the file `from` to `to` atomically (as writeFileAtomically). Throws InputError
/// if `from` cannot be read.
void copyFileAtomically(const std::string& from, const std::string& to);

}  // namespace kart
