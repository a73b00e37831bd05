#include "common/content_hash.h"

#include <array>
#include <cstdio>
#include <fstream>

#include "common/input_error.h"

namespace kart {

void ContentHash::mix(const char* data, std::size_t size) {
  constexpr std::uint64_t kPrime = 1099511628211ULL;  // FNV-1a's 64-bit prime
  for (std::size_t i = 0; i < size; ++i) {
    state_ ^= static_cast<unsigned char>(data[i]);
    state_ *= kPrime;
  }
}

ContentHash& ContentHash::add(std::string_view bytes) {
  const std::string length = std::to_string(bytes.size()) + ":";
  mix(length.data(), length.size());
  mix(bytes.data(), bytes.size());
  return *this;
}

ContentHash& ContentHash::addFile(const std::string& path) {
  if (path.empty()) return add("<no file>");
  requireReadableFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open file");
  add("<file>");
  std::array<char, 1 << 16> buffer{};
  while (in.read(buffer.data(), buffer.size()) || in.gcount() > 0) {
    mix(buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  return *this;
}

std::string ContentHash::hex() const {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(state_));
  return text;
}

std::string fileContentKey(const std::string& path) {
  if (path.empty()) return "";
  return ContentHash().addFile(path).hex();
}

const std::string& FileKeyCache::operator()(const std::string& path) {
  const auto found = keys_.find(path);
  if (found != keys_.end()) return found->second;
  return keys_.emplace(path, fileContentKey(path)).first->second;
}

}  // namespace kart
