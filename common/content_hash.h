#pragma once
// The identity of a step's inputs: a 64-bit FNV-1a digest of settings and file contents,
// so that a resumed command recognises a finished step by what it was made from, not by
// the paths it was given. Not a cryptographic hash: it tells inputs apart, it does not
// defend against a forger.

#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace kart {

/// A digest built up from parts; equal parts in equal order give equal digests.
class ContentHash {
 public:
  /// Adds `bytes` (with its length, so that "ab" + "c" differs from "a" + "bc").
  ContentHash& add(std::string_view bytes);
  /// Adds the contents of the file `path`, or nothing but a marker for an empty path.
  /// Throws InputError if the file cannot be read.
  ContentHash& addFile(const std::string& path);
  /// The digest as 16 hexadecimal digits.
  std::string hex() const;

 private:
  void mix(const char* data, std::size_t size);
  std::uint64_t state_ = 14695981039346656037ULL;  // FNV-1a's offset basis
};

/// The digest of one file's contents (ContentHash::addFile), "" for an empty path.
std::string fileContentKey(const std::string& path);

/// fileContentKey with each path read once (a campaign's runs name the same files).
class FileKeyCache {
 public:
  const std::string& operator()(const std::string& path);

 private:
  std::map<std::string, std::string> keys_;
};

}  // namespace kart
